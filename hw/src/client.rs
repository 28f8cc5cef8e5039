//! The executive's side of the contract: one node with a port on every service, trajectories
//! handed over whole (answered before they start), the robot's states as they come, and
//! blocking adapter, gripper and camera requests with timeouts.

use std::time::{Duration, Instant};

use iceoryx2::port::client::Client as RequestClient;
use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

use crate::error::{HwError, ipc};
use crate::messages::{
    AdapterAction, AdapterRequest, AdapterResponse, CameraFrame, GripperRequest, GripperResponse,
    RobotState, TrajectoryAck, TrajectoryHeader, TrajectoryPoint, services,
};
use crate::service::{self, STATE_BUFFER};

/// A connection to a running `clutch-hw`.
pub struct Client {
    _node: Node<ipc::Service>,
    trajectories:
        RequestClient<ipc::Service, [TrajectoryPoint], TrajectoryHeader, TrajectoryAck, ()>,
    states: Subscriber<ipc::Service, RobotState, ()>,
    state_events: Listener<ipc::Service>,
    adapter: RequestClient<ipc::Service, AdapterRequest, (), AdapterResponse, ()>,
    gripper: RequestClient<ipc::Service, GripperRequest, (), GripperResponse, ()>,
    frames: Subscriber<ipc::Service, CameraFrame, ()>,
}

/// Setpoints a trajectory request is first given room for (a 10 s motion); longer ones
/// grow the sender's shared memory.
const INITIAL_TRAJECTORY_POINTS: usize = 10_000;

impl Client {
    /// True when a `clutch-hw` drives the robot now (before starting one).
    pub fn adapter_running() -> Result<bool, HwError> {
        service::adapter_running(&Self::node()?)
    }

    fn node() -> Result<Node<ipc::Service>, HwError> {
        service::node("create node")
    }

    /// Opens every service of the contract (creating those the adapter has not yet).
    pub fn connect() -> Result<Self, HwError> {
        let node = Self::node()?;
        let trajectories = service::trajectories(&node)?
            .client_builder()
            .initial_max_slice_len(INITIAL_TRAJECTORY_POINTS)
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .create()
            .map_err(ipc("trajectory client"))?;
        let states = service::states(&node)?
            .subscriber_builder()
            .buffer_size(STATE_BUFFER)
            .create()
            .map_err(ipc("robot state subscriber"))?;
        let state_events = service::events(&node, services::ROBOT_STATE_EVENT)?
            .listener_builder()
            .create()
            .map_err(ipc("robot state listener"))?;
        let adapter = service::adapter(&node)?
            .client_builder()
            .create()
            .map_err(ipc("adapter client"))?;
        let gripper = service::gripper(&node)?
            .client_builder()
            .create()
            .map_err(ipc("gripper client"))?;
        let frames = service::camera(&node)?
            .subscriber_builder()
            .create()
            .map_err(ipc("camera frame subscriber"))?;
        Ok(Self {
            _node: node,
            trajectories,
            states,
            state_events,
            adapter,
            gripper,
            frames,
        })
    }

    /// Hands every state received since the last call to `each`, oldest first; how many.
    pub fn receive_states(&self, mut each: impl FnMut(RobotState)) -> Result<usize, HwError> {
        let mut n = 0;
        while let Some(s) = self.states.receive().map_err(ipc("receive state"))? {
            each(*s);
            n += 1;
        }
        Ok(n)
    }

    /// Waits up to `timeout` for new states and hands each to `each`, oldest first; the
    /// newest, or a timeout error (the adapter is not running, or its driver froze).
    pub fn wait_states(
        &self,
        timeout: Duration,
        mut each: impl FnMut(RobotState),
    ) -> Result<RobotState, HwError> {
        let deadline = Instant::now() + timeout;
        loop {
            let mut newest = None;
            self.receive_states(|s| {
                each(s);
                newest = Some(s);
            })?;
            if let Some(s) = newest {
                return Ok(s);
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Err(HwError::Timeout(format!(
                    "no robot state within {} ms: is clutch-hw running?",
                    timeout.as_millis()
                )));
            }
            match self.state_events.timed_wait(|_| {}, left) {
                Ok(_) | Err(ListenerWaitError::InterruptSignal) => {}
                Err(e) => return Err(ipc("wait for a state")(e)),
            }
        }
    }

    /// Waits up to `timeout` for a new state; the newest.
    pub fn wait_state(&self, timeout: Duration) -> Result<RobotState, HwError> {
        self.wait_states(timeout, |_| {})
    }

    /// Hands trajectory `header` with its `points` to the adapter (written straight into
    /// shared memory) and waits up to `timeout` for its answer: accepted, or refused with the
    /// rule it broke. The states that arrive meanwhile go to `each`, oldest first.
    pub fn execute(
        &self,
        header: &TrajectoryHeader,
        points: &[TrajectoryPoint],
        timeout: Duration,
        each: impl FnMut(RobotState),
    ) -> Result<TrajectoryAck, HwError> {
        let mut request = self
            .trajectories
            .loan_slice_uninit(points.len())
            .map_err(ipc("loan a trajectory"))?;
        *request.user_header_mut() = *header;
        let request = request.write_from_slice(points);
        let pending = request.send().map_err(ipc("send a trajectory"))?;
        self.poll_until_each(timeout, "no answer to the trajectory", each, || {
            Ok(pending
                .receive()
                .map_err(ipc("trajectory answer"))?
                .map(|r| *r))
        })
    }

    /// Sends an adapter request and waits up to `timeout` for the answer.
    pub fn request(
        &self,
        action: AdapterAction,
        timeout: Duration,
    ) -> Result<AdapterResponse, HwError> {
        let pending = self
            .adapter
            .send_copy(AdapterRequest {
                action: action as u32,
            })
            .map_err(ipc("adapter request"))?;
        self.poll_until(timeout, &format!("no answer to {action:?}"), || {
            Ok(pending
                .receive()
                .map_err(ipc("adapter response"))?
                .map(|r| *r))
        })
    }

    /// Sends a gripper request and waits up to `timeout` for it to be done.
    pub fn gripper(
        &self,
        request: &GripperRequest,
        timeout: Duration,
    ) -> Result<GripperResponse, HwError> {
        let pending = self
            .gripper
            .send_copy(*request)
            .map_err(ipc("gripper request"))?;
        self.poll_until(timeout, "the gripper did not finish", || {
            Ok(pending
                .receive()
                .map_err(ipc("gripper response"))?
                .map(|r| *r))
        })
    }

    /// Asks for a camera frame and reads it in place (zero-copy) with `read` once it arrives.
    pub fn capture<T>(
        &self,
        timeout: Duration,
        read: impl FnOnce(&CameraFrame) -> T,
    ) -> Result<T, HwError> {
        let response = self.request(AdapterAction::CaptureFrame, timeout)?;
        if response.errors & crate::messages::errors::INVALID_COMMAND != 0 {
            return Err(HwError::Config(
                "the adapter's driver has no camera (clutch-hw --driver sim has one; --driver mock with --camera sim:SCENE)".into(),
            ));
        }
        let mut read = Some(read);
        self.poll_until(
            timeout,
            &format!("frame {} did not arrive", response.frame_sequence),
            || {
                while let Some(frame) = self.frames.receive().map_err(ipc("receive frame"))? {
                    if frame.sequence == response.frame_sequence
                        && let Some(read) = read.take()
                    {
                        return Ok(Some(read(&frame)));
                    }
                }
                Ok(None)
            },
        )
    }
}

/// How long the robot may send no state while the client waits for an answer before the
/// adapter counts as gone.
const STATE_SILENCE: Duration = Duration::from_secs(1);

impl Client {
    /// Calls `poll` every millisecond until it yields or `timeout` passes (then a timeout
    /// error saying `what`); while waiting, the robot's states must keep coming, or the
    /// adapter is taken for dead after [`STATE_SILENCE`].
    fn poll_until<T>(
        &self,
        timeout: Duration,
        what: &str,
        poll: impl FnMut() -> Result<Option<T>, HwError>,
    ) -> Result<T, HwError> {
        self.poll_until_each(timeout, what, |_| {}, poll)
    }

    /// [`Client::poll_until`], handing the states that arrive meanwhile to `each`.
    fn poll_until_each<T>(
        &self,
        timeout: Duration,
        what: &str,
        mut each: impl FnMut(RobotState),
        mut poll: impl FnMut() -> Result<Option<T>, HwError>,
    ) -> Result<T, HwError> {
        let deadline = Instant::now() + timeout;
        let mut last_state = Instant::now();
        loop {
            if let Some(v) = poll()? {
                return Ok(v);
            }
            let now = Instant::now();
            if self.receive_states(&mut each)? > 0 {
                last_state = now;
            } else if now.duration_since(last_state) >= STATE_SILENCE {
                return Err(HwError::Timeout(format!(
                    "no robot state within {} ms: is clutch-hw running?",
                    STATE_SILENCE.as_millis()
                )));
            }
            if now >= deadline {
                return Err(HwError::Timeout(format!(
                    "{what} within {} ms",
                    timeout.as_millis()
                )));
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }
}
