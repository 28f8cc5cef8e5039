//! The adapter's 1 kHz loop: the robot's side of the contract, which owns the cycle and
//! feeds the driver from its own copy of the trajectory it accepted, so nothing crosses
//! processes inside a cycle. At each deadline it publishes the robot state with the motion's
//! progress, answers adapter requests (a stop brakes in this very cycle), checks a share of a
//! trajectory that arrived and takes or refuses it once checked (`validate`), hands the driver
//! the cycle's setpoint (`player`) and answers gripper requests. Runs in `clutch-hw`.

mod player;
mod ports;
pub mod validate;

use std::time::Duration;

use iceoryx2::active_request::ActiveRequest;
use iceoryx2::prelude::*;

use crate::clock::{make_realtime, now_ns, sleep_until, tighten_timer_slack};
use kinematics::JointVector;

use crate::driver::Driver;
use crate::error::{HwError, ipc};
use crate::messages::{
    AdapterAction, AdapterRequest, AdapterResponse, GripperRequest, GripperResponse, Refusal,
    RobotMode, RobotState, TrajectoryAck, TrajectoryHeader, TrajectoryPoint, errors,
};
use player::Player;
use ports::AdapterPorts;
use validate::Validation;

/// Settings of the adapter loop.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AdapterConfig {
    /// Stop after this many cycles (tests and benchmarks); run until terminated if `None`.
    pub max_cycles: Option<u64>,
    /// Run the loop's thread under SCHED_FIFO at this priority (the driver's own threads,
    /// started before, keep theirs).
    pub realtime_priority: Option<i32>,
}

/// What the loop did, reported when it ends.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AdapterReport {
    /// Cycles run.
    pub cycles: u64,
    /// Cycles that started a whole period or more after their deadline.
    pub overruns: u64,
    /// Stale resources of dead nodes removed at start.
    pub stale_nodes_removed: u64,
}

/// The 1 kHz period (ns).
const PERIOD_NS: u64 = 1_000_000;

/// A velocity below this counts as at rest (rad/s).
const AT_REST: f64 = 1e-9;

type GripperCall = ActiveRequest<ipc::Service, GripperRequest, (), GripperResponse, ()>;

/// The loop's bookkeeping beyond the driver's own state.
#[derive(Default)]
struct Counters {
    sequence: u64,
    extrapolated: u64,
    overruns: u64,
    work_ns: u64,
}

impl Counters {
    /// The driver's state with the adapter's fields and the motion's progress filled in.
    fn stamp(&mut self, mut state: RobotState, player: &Player) -> RobotState {
        self.sequence += 1;
        state.sequence = self.sequence;
        state.timestamp_ns = now_ns();
        state.extrapolated = self.extrapolated;
        state.overruns = self.overruns;
        state.work_ns = self.work_ns;
        player.stamp(&mut state);
        state
    }
}

/// Runs the adapter around `driver` until terminated (SIGINT/SIGTERM) or `max_cycles`;
/// `ready` is called once the contract's services are open, before the first cycle.
pub fn run<D: Driver>(
    mut driver: D,
    config: &AdapterConfig,
    ready: impl FnOnce(),
) -> Result<AdapterReport, HwError> {
    let node = crate::service::node("create node")?;
    let cleaned = node.try_cleanup_dead_nodes();
    if crate::service::adapter_running(&node)? {
        return Err(HwError::AdapterRunning);
    }
    tighten_timer_slack();
    if let Some(priority) = config.realtime_priority {
        make_realtime(priority)?;
    }
    let ports = AdapterPorts::open(&node)?;
    ready();
    let mut report = AdapterReport {
        stale_nodes_removed: cleaned.cleanups,
        ..AdapterReport::default()
    };
    let mut player = Player::default();
    let mut counters = Counters::default();
    let mut gripper_call: Option<GripperCall> = None;
    let mut pending: Option<Pending> = None;
    let mut measured = Some(driver.state());
    let mut deadline = now_ns();
    let paced = driver.paced();
    loop {
        if node.wait(Duration::ZERO).is_err() {
            break; // Termination requested.
        }
        // A paced driver's robot keeps the time (its cycle waits for the robot's next
        // state, and says how many of the robot's cycles went by); else the timer does.
        if !paced {
            sleep_until(deadline);
        }
        let started = now_ns();
        if !paced && started >= deadline + PERIOD_NS {
            // Too late for this cycle: count it and start again from now, as a robot's
            // clock would not wait for a late controller.
            counters.overruns += 1;
            deadline = started;
        }
        // The state measured at the end of the last cycle; a frozen driver sends none.
        if let Some(state) = measured {
            let state = counters.stamp(state, &player);
            ports
                .states
                .send_copy(state)
                .map_err(ipc("publish state"))?;
            ports.state_events.notify().map_err(ipc("notify state"))?;
        }
        serve_adapter(&ports, &mut driver, &mut player)?;
        serve_trajectories(&ports, &driver, &mut player, &mut pending)?;
        let setpoint = player.next();
        let before = driver.state();
        if setpoint.is_none()
            && RobotMode::from_wire(before.mode) == Some(RobotMode::Moving)
            && before.dq.iter().any(|v| v.abs() > AT_REST)
        {
            counters.extrapolated += 1;
        }
        measured = driver.cycle(setpoint.as_ref());
        let missed = driver.elapsed_cycles().saturating_sub(1);
        if missed > 0 {
            counters.overruns += missed;
            counters.extrapolated += missed;
            player.skip(missed);
        }
        player.settle(RobotMode::from_wire(driver.state().mode));
        serve_gripper(&ports, &mut driver, &mut gripper_call)?;
        counters.work_ns = now_ns() - started;

        report.cycles += 1;
        if config.max_cycles.is_some_and(|m| report.cycles >= m) {
            break;
        }
        deadline += PERIOD_NS;
    }
    report.overruns = counters.overruns;
    Ok(report)
}

/// Setpoints of a trajectory checked and copied per cycle (about 0.1 ms of the loop's time).
const CHECKED_PER_CYCLE: usize = 2_000;

/// A trajectory request being checked, with its check so far.
type Pending = (TrajectoryRequest, Validation);

type TrajectoryRequest =
    ActiveRequest<ipc::Service, [TrajectoryPoint], TrajectoryHeader, TrajectoryAck, ()>;

/// Takes or refuses the trajectories that arrived: each is checked and copied
/// [`CHECKED_PER_CYCLE`] setpoints a cycle (so that no cycle runs long on a long one), and
/// answered before its first setpoint is applied; one that arrives while another is checked
/// or played is refused as busy.
fn serve_trajectories<D: Driver>(
    ports: &AdapterPorts,
    driver: &D,
    player: &mut Player,
    pending: &mut Option<Pending>,
) -> Result<(), HwError> {
    let state = driver.state();
    let limits = driver.limits();
    while let Some(request) = ports
        .trajectories
        .receive()
        .map_err(ipc("trajectory request"))?
    {
        let busy = player.running() || pending.is_some();
        let header = request.user_header();
        let len = request.payload().len();
        let tolerance = driver.start_tolerance();
        match Validation::start(header, len, &state, &limits, tolerance, busy) {
            Ok(validation) => *pending = Some((request, validation)),
            Err(refusal) => request
                .send_copy(refusal)
                .map_err(ipc("trajectory answer"))?,
        }
    }
    let Some((request, validation)) = pending.as_mut() else {
        return Ok(());
    };
    let points = request.payload();
    let from = validation.checked();
    let envelope = |q: &JointVector| driver.velocity_limits(q);
    let answer = validation.advance(points, CHECKED_PER_CYCLE, &state, &envelope);
    player.stage(&points[from..validation.checked()], from == 0);
    if let Some(ack) = answer {
        if ack.refusal == Refusal::Accepted as u32 {
            player.start(ack.id);
        }
        if let Some((request, _)) = pending.take() {
            request.send_copy(ack).map_err(ipc("trajectory answer"))?;
        }
    }
    Ok(())
}

/// Answers the adapter requests that arrived.
fn serve_adapter<D: Driver>(
    ports: &AdapterPorts,
    driver: &mut D,
    player: &mut Player,
) -> Result<(), HwError> {
    while let Some(request) = ports.adapter.receive().map_err(ipc("adapter request"))? {
        let AdapterRequest { action } = *request;
        let mut frame_sequence = 0;
        let ok = match AdapterAction::from_wire(action) {
            Some(AdapterAction::Stop) => {
                driver.stop();
                player.stop();
                true
            }
            Some(AdapterAction::Recover) => driver.recover(),
            Some(AdapterAction::Status) => true,
            Some(AdapterAction::CaptureFrame) => match driver.capture_frame() {
                Ok(sequence) => {
                    frame_sequence = sequence;
                    true
                }
                // Refused (no camera): `invalid_command` in the response says so.
                Err(_) => false,
            },
            None => false,
        };
        let s = driver.state();
        let response = AdapterResponse {
            mode: s.mode,
            errors: s.errors | if ok { 0 } else { errors::INVALID_COMMAND },
            frame_sequence,
        };
        request
            .send_copy(response)
            .map_err(ipc("adapter response"))?;
    }
    Ok(())
}

/// Starts gripper requests, one at a time, and answers each when the driver has done it.
fn serve_gripper<D: Driver>(
    ports: &AdapterPorts,
    driver: &mut D,
    call: &mut Option<GripperCall>,
) -> Result<(), HwError> {
    if call.is_some()
        && let Some(response) = driver.gripper_done()
        && let Some(done) = call.take()
    {
        done.send_copy(response).map_err(ipc("gripper response"))?;
    }
    while let Some(request) = ports.gripper.receive().map_err(ipc("gripper request"))? {
        // Busy with an earlier request, or invalid (`GripperRequest::validate` says why).
        let refused = call.is_some() || driver.gripper_start(&request).is_err();
        if refused {
            request
                .send_copy(GripperResponse {
                    accepted: 0,
                    grasped: 0,
                    width: driver.gripper_width(),
                })
                .map_err(ipc("gripper response"))?;
        } else {
            *call = Some(request);
        }
    }
    Ok(())
}
