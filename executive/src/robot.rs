//! The robot as the executive sees it: motions handed whole to `clutch-hw` over the iceoryx2
//! contract and watched to their end, gripper requests, and camera frames turned into images
//! with their camera.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use hw::HwError;
use hw::client::Client;
use hw::messages::{
    AdapterAction, FRAME_HEIGHT, FRAME_WIDTH, GripperAction, GripperRequest, GripperResponse,
    MotionState, Refusal, RobotMode, RobotState, TrajectoryHeader, TrajectoryPoint, errors,
};
use kinematics::camera::{DepthImage, Intrinsics, LabelImage};
use kinematics::cell::HandCell;
use kinematics::franka_rules::CONTROL_PERIOD;
use kinematics::{JointVector, SafetyScale};
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use planner::motion::{Motion, Setpoint};

/// What can go wrong talking to the robot.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    /// The contract's transport (or the adapter is gone).
    #[error(transparent)]
    Hw(#[from] HwError),
    /// The robot stopped with a fault.
    #[error("the robot stopped: {0}")]
    Fault(String),
    /// The link between the adapter and the robot failed part-way (Franka's
    /// `communication_constraints_violation`), `at` seconds into the motion: the arm stopped
    /// and was recovered at rest, ready to go on.
    #[error("the link to the robot failed {at:.3} s into the motion ({faults}); recovered")]
    LinkLost {
        /// The faults' names.
        faults: String,
        /// Time into the motion of the last setpoint the robot applied (s).
        at: f64,
    },
    /// The adapter refused the motion before it started: the rule it broke.
    #[error("the robot refused the motion: {0}")]
    Refused(String),
    /// The motion did not end where it should.
    #[error("the motion did not finish: {0}")]
    Unfinished(String),
    /// The operator aborted: the arm was braked to a stop.
    #[error("aborted by the operator")]
    Aborted,
    /// A frame without masks could not be segmented (no table in view).
    #[error("the camera frame has no instance masks and could not be segmented: {0}")]
    Segmentation(#[from] perception::PerceptionError),
}

/// One camera frame as images with the camera's intrinsics and pose.
#[derive(Debug, Clone)]
pub struct CameraView {
    /// Depth (m).
    pub depth: DepthImage,
    /// Instance labels.
    pub labels: LabelImage,
    /// The camera's intrinsics.
    pub intrinsics: Intrinsics,
    /// World ← optical frame.
    pub camera: Isometry3<f64>,
}

/// A planned setpoint as the contract carries it.
pub fn point_of(s: &Setpoint) -> TrajectoryPoint {
    TrajectoryPoint {
        q: s.q,
        dq: s.dq,
        ddq: s.ddq,
    }
}

/// The robot behind `clutch-hw`.
pub struct Robot {
    client: Client,
    abort: Arc<AtomicBool>,
    next_id: AtomicU64,
}

/// How far from its goal a joint may end a finished motion (rad): the simulated arms end on
/// it; a real one's joint impedance ends within about a milliradian, after settling.
pub const GOAL_TOLERANCE: f64 = 0.01;

/// How long a finished motion may take to settle within [`GOAL_TOLERANCE`] and
/// [`SETTLED_VELOCITY`].
const SETTLE_TIME: Duration = Duration::from_millis(500);

/// A joint slower than this has settled after a motion (rad/s).
const SETTLED_VELOCITY: f64 = 2e-3;

/// How long a stopped arm may take to come to rest before it is recovered.
const REST_TIMEOUT: Duration = Duration::from_secs(3);

/// True when every joint of `state` has settled after a motion.
fn settled(state: &RobotState) -> bool {
    state.dq.iter().all(|v| v.abs() < SETTLED_VELOCITY)
}

/// True when no joint of `state` moves.
fn at_rest(state: &RobotState) -> bool {
    state.dq.iter().all(|v| v.abs() < 1e-9)
}

/// How long a gripper action may take.
const GRIPPER_TIMEOUT: Duration = Duration::from_secs(10);

impl Robot {
    /// Connects and waits up to `timeout` for the adapter's first state.
    pub fn connect(timeout: Duration) -> Result<Self, RobotError> {
        let client = Client::connect()?;
        client.wait_state(timeout)?;
        Ok(Self {
            client,
            abort: Arc::new(AtomicBool::new(false)),
            next_id: AtomicU64::new(1),
        })
    }

    /// The abort flag: set from any thread, it ends the motion being executed within a cycle
    /// (the arm is then braked by a stop request) and refuses further actions until cleared
    /// by [`Robot::resume`].
    pub fn abort_flag(&self) -> Arc<AtomicBool> {
        Arc::clone(&self.abort)
    }

    /// Before a new order: clears an abort, and recovers a stopped or reflexed arm.
    pub fn resume(&self) -> Result<(), RobotError> {
        self.abort.store(false, Ordering::SeqCst);
        self.recover()
    }

    /// Recovers a stopped or reflexed arm once it has come to rest (as Franka's error
    /// recovery does).
    fn recover(&self) -> Result<(), RobotError> {
        let deadline = Instant::now() + REST_TIMEOUT;
        let mut state = self.state()?;
        while !at_rest(&state) && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(5));
            state = self.state()?;
        }
        if matches!(
            RobotMode::from_wire(state.mode),
            Some(RobotMode::Stopped | RobotMode::Reflex)
        ) {
            let r = self
                .client
                .request(AdapterAction::Recover, Duration::from_secs(1))?;
            if RobotMode::from_wire(r.mode) != Some(RobotMode::Idle) {
                return Err(RobotError::Fault(format!(
                    "recovery refused (the arm still moves, or the driver cannot): {}",
                    errors::names(r.errors).join(", ")
                )));
            }
            // States published before the recovery still carry its faults and may arrive
            // after it: wait for one without, so that the next motion does not stop at once
            // on the old fault.
            let deadline = Instant::now() + REST_TIMEOUT;
            let mut state = self.state()?;
            while state.errors != 0 {
                if Instant::now() >= deadline {
                    return Err(RobotError::Fault(format!(
                        "recovered, yet the robot still reports {}",
                        errors::names(state.errors).join(", ")
                    )));
                }
                state = self.state()?;
            }
        }
        Ok(())
    }

    fn check_abort(&self) -> Result<(), RobotError> {
        if self.abort.load(Ordering::SeqCst) {
            Err(RobotError::Aborted)
        } else {
            Ok(())
        }
    }

    /// The newest state.
    pub fn state(&self) -> Result<RobotState, RobotError> {
        Ok(self.client.wait_state(Duration::from_secs(1))?)
    }

    /// Where the arm is.
    pub fn q(&self) -> Result<JointVector, RobotError> {
        Ok(self.state()?.q)
    }

    /// Hands `motion`, planned within Franka's limits under `scale`, to the adapter, which
    /// plays it at 1 kHz from its own copy, and watches it to its end: the robot's states of
    /// the motion (one per cycle unless this process was descheduled for over a second),
    /// once it finished at its goal.
    pub fn execute(
        &self,
        motion: &Motion,
        scale: &SafetyScale,
    ) -> Result<Vec<RobotState>, RobotError> {
        self.check_abort()?;
        let points: Vec<TrajectoryPoint> = motion.stream().map(|s| point_of(&s)).collect();
        let id = self.next_id.fetch_add(1, Ordering::SeqCst);
        let header = TrajectoryHeader {
            id,
            start: *motion.start(),
            velocity_scale: scale.velocity,
            acceleration_scale: scale.acceleration,
            jerk_scale: scale.jerk,
            position_margin: scale.position_margin,
        };
        let mut states = Vec::with_capacity(points.len() + 16);
        let end = std::cell::Cell::new(None);
        let mut watch = |s: RobotState| {
            if s.motion_id != id || end.get().is_some() {
                return;
            }
            states.push(s);
            if MotionState::from_wire(s.motion_state) != Some(MotionState::Running) {
                end.set(Some(s));
            }
        };
        let ack = self
            .client
            .execute(&header, &points, Duration::from_secs(1), &mut watch)?;
        if ack.refusal == Refusal::NotReady as u32 {
            let errors = errors::names(self.state()?.errors).join(", ");
            return Err(RobotError::Refused(format!("{} ({errors})", ack.reason())));
        }
        if ack.refusal != Refusal::Accepted as u32 {
            return Err(RobotError::Refused(ack.reason()));
        }
        let last = loop {
            self.client
                .wait_states(Duration::from_secs(1), &mut watch)?;
            if self.abort.load(Ordering::SeqCst) {
                self.stop()?;
                return Err(RobotError::Aborted);
            }
            if let Some(s) = end.get() {
                break s;
            }
        };
        let faults = last.errors;
        match MotionState::from_wire(last.motion_state) {
            Some(MotionState::Finished) if faults == 0 => {}
            Some(MotionState::Failed) if faults != 0 && faults & !errors::LINK == 0 => {
                // The setpoints did not reach the robot: nothing wrong with the motion itself.
                self.recover()?;
                return Err(RobotError::LinkLost {
                    faults: errors::names(faults).join(", "),
                    at: last.motion_index.saturating_sub(1) as f64 * CONTROL_PERIOD,
                });
            }
            Some(MotionState::Stopped) if faults == 0 => {
                return Err(RobotError::Fault("stopped by a stop request".into()));
            }
            other => {
                let state = other.map_or("in an unknown state".into(), |m| {
                    format!("{m:?}").to_lowercase()
                });
                return Err(RobotError::Fault(format!(
                    "{} ({state} after {} of {} setpoints)",
                    errors::names(faults).join(", "),
                    last.motion_index,
                    points.len()
                )));
            }
        }
        // Every setpoint was applied; a real arm's joint impedance ends a little off the
        // goal and settles.
        let off = |s: &RobotState| {
            s.q.iter()
                .zip(motion.goal())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        };
        // The next motion starts where this one ended: once the arm has stopped.
        let mut now = last;
        let settling = Instant::now();
        while (off(&now) > GOAL_TOLERANCE || !settled(&now)) && settling.elapsed() < SETTLE_TIME {
            now = self.client.wait_state(Duration::from_secs(1))?;
        }
        if off(&now) > GOAL_TOLERANCE {
            return Err(RobotError::Unfinished(format!(
                "ended {:.2e} rad from the goal",
                off(&now)
            )));
        }
        Ok(states)
    }

    /// Opens (or closes) the fingers to `width` at 5 cm/s.
    pub fn move_fingers(&self, width: f64) -> Result<GripperResponse, RobotError> {
        self.gripper(GripperRequest {
            action: GripperAction::Move as u32,
            width,
            speed: 0.05,
            force: 0.0,
            epsilon_inner: 0.0,
            epsilon_outer: 0.0,
        })
    }

    /// Closes on an object expected `width` wide with the `hand`'s force; grasped (Franka's
    /// rule) when the fingers stop within the hand's ε of that width.
    pub fn grasp(&self, width: f64, hand: &HandCell) -> Result<GripperResponse, RobotError> {
        self.gripper(GripperRequest {
            action: GripperAction::Grasp as u32,
            width,
            speed: 0.05,
            force: hand.grasp_force,
            epsilon_inner: hand.grasp_epsilon.min(width),
            epsilon_outer: hand.grasp_epsilon,
        })
    }

    fn gripper(&self, request: GripperRequest) -> Result<GripperResponse, RobotError> {
        self.check_abort()?;
        let r = self.client.gripper(&request, GRIPPER_TIMEOUT)?;
        if r.accepted == 0 {
            return Err(RobotError::Fault(format!(
                "gripper refused {request:?}: {}",
                request.validate().err().unwrap_or_else(|| "busy".into())
            )));
        }
        Ok(r)
    }

    /// Stops any motion in a controlled way.
    pub fn stop(&self) -> Result<(), RobotError> {
        self.client
            .request(AdapterAction::Stop, Duration::from_secs(1))?;
        Ok(())
    }

    /// Takes one frame from the wrist camera, whose depth range is `camera`'s; the focal
    /// lengths and the principal point are the frame's own.
    pub fn observe(&self, camera: &Intrinsics) -> Result<CameraView, RobotError> {
        self.check_abort()?;
        Ok(self.client.capture(Duration::from_secs(10), |f| {
            let mut intrinsics = *camera;
            (intrinsics.fx, intrinsics.fy, intrinsics.cx, intrinsics.cy) = (f.fx, f.fy, f.cx, f.cy);
            let p = f.pose;
            CameraView {
                depth: DepthImage {
                    width: FRAME_WIDTH as u32,
                    height: FRAME_HEIGHT as u32,
                    data: f.depth.to_vec(),
                },
                labels: LabelImage {
                    width: FRAME_WIDTH as u32,
                    height: FRAME_HEIGHT as u32,
                    data: f.labels.to_vec(),
                },
                intrinsics,
                camera: Isometry3::from_parts(
                    Translation3::new(p[0], p[1], p[2]),
                    UnitQuaternion::from_quaternion(Quaternion::new(p[6], p[3], p[4], p[5])),
                ),
            }
        })?)
    }
}
