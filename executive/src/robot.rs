//! The robot as the executive sees it: motions streamed over the iceoryx2 contract to
//! `clutch-hw`, gripper requests, and camera frames turned into images with their camera.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use hw::HwError;
use hw::client::Client;
use hw::messages::{
    AdapterAction, FRAME_HEIGHT, FRAME_WIDTH, GripperAction, GripperRequest, GripperResponse,
    JointCommand, RobotMode, RobotState, errors,
};
use kinematics::camera::{DepthImage, Intrinsics, LabelImage};
use kinematics::franka_rules::CONTROL_PERIOD;
use kinematics::{DOF, JointVector};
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
    /// The link to the robot failed part-way (setpoints stopped, or came late and the robot
    /// reflexed on the next), `at` seconds into the motion: the arm stopped and was
    /// recovered at rest, ready to go on.
    #[error("the link to the robot failed {at:.3} s into the motion ({faults}); recovered")]
    LinkLost {
        /// The faults' names.
        faults: String,
        /// Time into the motion of the last setpoint the robot applied (s).
        at: f64,
    },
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

/// A planned setpoint as a joint command (the client numbers and stamps it).
pub fn command_of(s: &Setpoint) -> JointCommand {
    JointCommand {
        sequence: 0,
        answers: 0,
        timestamp_ns: 0,
        q: s.q,
        dq: s.dq,
        ddq: s.ddq,
    }
}

/// Cycles each stream holds the start pose before its motion.
const HOLD_CYCLES: usize = 30;

/// The robot behind `clutch-hw`.
pub struct Robot {
    client: Client,
    abort: Arc<AtomicBool>,
}

/// How far from the expected width the fingers may stop for a grasp to count (m): the
/// observed width is off by the depth noise and by the squeeze.
pub const GRASP_EPSILON: f64 = 0.015;

/// How long a stopped arm may take to come to rest before it is recovered.
const REST_TIMEOUT: Duration = Duration::from_secs(3);

/// True when no joint of `state` moves.
fn at_rest(state: &RobotState) -> bool {
    state.dq.iter().all(|v| v.abs() < 1e-9)
}

/// How many cycles before a discontinuity reflex a late setpoint counts as its cause.
const LATE_WINDOW: usize = 8;

/// True when the faults `faults` of a stream that reported `states` come from the link, not
/// from the motion: only link faults, or a discontinuity reflex within [`LATE_WINDOW`]
/// cycles of a setpoint that came late (the robot extrapolated the cycle and the next
/// setpoint no longer matched, as libfranka's rate limiter would have smoothed).
fn link_caused(states: &[RobotState], faults: u64) -> bool {
    if faults == 0 || faults & !(errors::LINK | errors::DISCONTINUITY) != 0 {
        return false;
    }
    if faults & errors::DISCONTINUITY == 0 {
        return true;
    }
    let Some(first) = states.iter().position(|s| s.errors != 0) else {
        return false;
    };
    let before = &states[first.saturating_sub(LATE_WINDOW)];
    states[first].extrapolated > before.extrapolated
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
        })
    }

    /// The abort flag: set from any thread, it ends the motion being streamed within a cycle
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

    /// Streams `motion` at 1 kHz and checks that the robot followed it to its goal; the
    /// robot's states while it did, one per cycle.
    pub fn execute(&self, motion: &Motion) -> Result<Vec<RobotState>, RobotError> {
        self.check_abort()?;
        let mut setpoints = motion.stream().map(|s| command_of(&s)).peekable();
        // The stream first holds the start pose: a setpoint late in its first cycles (the
        // executive just woke from planning) then meets an arm at rest, not one already
        // accelerating, whose extrapolation would read as a jerk fault.
        let hold = setpoints.peek().map(|first| JointCommand {
            dq: [0.0; DOF],
            ddq: [0.0; DOF],
            ..*first
        });
        let commands: Vec<JointCommand> = std::iter::repeat_n(hold, HOLD_CYCLES)
            .flatten()
            .chain(setpoints)
            .collect();
        // The stream ends at the first state with a fault: the arm ignores what follows.
        let report = self.client.stream(&commands, |s| {
            s.errors == 0 && !self.abort.load(Ordering::SeqCst)
        })?;
        if self.abort.load(Ordering::SeqCst) {
            self.stop()?;
            return Err(RobotError::Aborted);
        }
        let last = *report
            .states
            .last()
            .ok_or_else(|| RobotError::Unfinished("no state came back".into()))?;
        let faults = report.states.iter().fold(0, |e, s| e | s.errors) | last.errors;
        if link_caused(&report.states, faults) {
            // Setpoints did not reach the robot in time: nothing wrong with the motion itself.
            let applied = last
                .last_command
                .min(report.sent.saturating_sub(1))
                .saturating_sub(HOLD_CYCLES as u64);
            self.recover()?;
            return Err(RobotError::LinkLost {
                faults: errors::names(faults).join(", "),
                at: applied as f64 * CONTROL_PERIOD,
            });
        }
        if faults != 0 || RobotMode::from_wire(last.mode) == Some(RobotMode::Reflex) {
            return Err(RobotError::Fault(errors::names(faults).join(", ")));
        }
        let goal = motion.goal();
        let off = last
            .q
            .iter()
            .zip(goal)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if off > 1e-6 {
            return Err(RobotError::Unfinished(format!(
                "ended {off:.2e} rad from the goal"
            )));
        }
        Ok(report.states)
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

    /// Closes on an object expected `width` wide with `force` newtons; grasped (Franka's
    /// rule) when the fingers stop within [`GRASP_EPSILON`] of that width.
    pub fn grasp(&self, width: f64, force: f64) -> Result<GripperResponse, RobotError> {
        self.gripper(GripperRequest {
            action: GripperAction::Grasp as u32,
            width,
            speed: 0.05,
            force,
            epsilon_inner: GRASP_EPSILON.min(width),
            epsilon_outer: GRASP_EPSILON,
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

    /// Takes one frame from the wrist camera.
    pub fn observe(&self) -> Result<CameraView, RobotError> {
        self.check_abort()?;
        Ok(self.client.capture(Duration::from_secs(10), |f| {
            let mut intrinsics = Intrinsics::d415();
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

#[cfg(test)]
mod tests {
    use super::*;

    fn state(errors: u64, extrapolated: u64) -> RobotState {
        RobotState {
            errors,
            extrapolated,
            ..RobotState::zeroed()
        }
    }

    #[test]
    fn reflexes_count_as_the_links_only_after_late_setpoints() {
        let stream = |late_at: Option<usize>, fault: u64| -> Vec<RobotState> {
            (0..40)
                .map(|k| {
                    let late = late_at.map_or(0, |l| u64::from(k >= l));
                    state(if k >= 30 { fault } else { 0 }, late)
                })
                .collect()
        };
        let acc = errors::ACCELERATION_DISCONTINUITY;
        // Setpoints stopped: always the link's.
        let stopped = stream(None, errors::WATCHDOG);
        assert!(link_caused(&stopped, errors::WATCHDOG));
        // A discontinuity two cycles after a late setpoint: the link's.
        assert!(link_caused(&stream(Some(28), acc), acc));
        // With no late setpoint, or one long before: the motion's.
        assert!(!link_caused(&stream(None, acc), acc));
        assert!(!link_caused(&stream(Some(5), acc), acc));
        // Other reflexes are never the link's.
        let v = errors::VELOCITY_LIMITS;
        assert!(!link_caused(&stream(Some(28), v), v));
        assert!(!link_caused(&stream(None, 0), 0));
    }
}
