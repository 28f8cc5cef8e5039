//! The hardware contract: every message between the executive and the adapter, as
//! self-contained `#[repr(C)]` types that travel through iceoryx2 shared memory without
//! copies or serialisation. The wire layout of each type is its field order with C
//! alignment; docs/messages.md lists them with their services.
//!
//! Service names carry the contract's version ([`CONTRACT_VERSION`]): an executive and an
//! adapter of different versions never open each other's services.

use iceoryx2::prelude::ZeroCopySend;
use kinematics::franka_rules::ViolationKind;

/// Version of this contract, part of every service name.
pub const CONTRACT_VERSION: u32 = 2;

/// Number of arm joints in the messages.
pub const JOINTS: usize = 7;

/// Camera frames are this wide (pixels).
pub const FRAME_WIDTH: usize = 640;
/// Camera frames are this tall (pixels).
pub const FRAME_HEIGHT: usize = 480;

/// The service names of the contract.
pub mod services {
    /// Trajectories to execute, executive → adapter, request–response (one
    /// [`super::TrajectoryAck`] per trajectory).
    pub const TRAJECTORY: &str = "clutch/v2/arm/trajectory";
    /// Robot state with the motion's progress, adapter → executive, 1 kHz.
    pub const ROBOT_STATE: &str = "clutch/v2/arm/robot_state";
    /// Camera frames, adapter → executive, on request.
    pub const CAMERA_FRAME: &str = "clutch/v2/camera/frame";
    /// Gripper commands, request–response.
    pub const GRIPPER: &str = "clutch/v2/gripper";
    /// Adapter control, request–response.
    pub const ADAPTER: &str = "clutch/v2/adapter";
    /// Event, adapter → executive: a new robot state was published (same name as the state's
    /// publish–subscribe service; iceoryx2 keeps the two patterns apart).
    pub const ROBOT_STATE_EVENT: &str = ROBOT_STATE;
}

/// One 1 kHz setpoint of a trajectory: joint positions with the velocities and
/// accelerations the plan has there.
///
/// Layout: `q, dq, ddq: [f64; 7]` — 168 bytes.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct TrajectoryPoint {
    /// Joint positions (rad).
    pub q: [f64; JOINTS],
    /// Joint velocities (rad/s).
    pub dq: [f64; JOINTS],
    /// Joint accelerations (rad/s²).
    pub ddq: [f64; JOINTS],
}

/// The header of an `ExecuteTrajectory` request, whose payload is the trajectory's
/// setpoints, one per 1 kHz cycle.
///
/// Layout: `id: u64`, `start: [f64; 7]`, `velocity_scale, acceleration_scale, jerk_scale,
/// position_margin: f64` — 96 bytes.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
pub struct TrajectoryHeader {
    /// The motion's id, chosen by the sender (non-zero); progress reports carry it.
    pub id: u64,
    /// Where the sender expects the arm to be when the motion starts (rad): within
    /// Franka's start tolerance of the measured configuration, and of the first setpoint.
    pub start: [f64; JOINTS],
    /// The fraction of Franka's velocity limits the motion keeps to, in (0, 1].
    pub velocity_scale: f64,
    /// The fraction of Franka's acceleration limits, in (0, 1].
    pub acceleration_scale: f64,
    /// The fraction of Franka's jerk limits, in (0, 1].
    pub jerk_scale: f64,
    /// The margin kept inside each position limit (rad), in [0, 0.1).
    pub position_margin: f64,
}

/// Why the adapter refused a trajectory (`TrajectoryAck::refusal`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Refusal {
    /// Not refused: the motion starts in this cycle.
    Accepted = 0,
    /// Another motion is running (trajectories are not queued: each is planned from where
    /// the previous one ended).
    Busy = 1,
    /// The arm is stopped or in a reflex: recover first.
    NotReady = 2,
    /// No setpoints, or an id of 0.
    Empty = 3,
    /// More setpoints than [`MAX_TRAJECTORY_POINTS`].
    TooLong = 4,
    /// A limit scale outside (0, 1] or a margin outside [0, 0.1).
    BadScale = 5,
    /// The header's start is not where the arm is.
    StartMismatch = 6,
    /// A setpoint holds NaN or infinity.
    NotFinite = 7,
    /// The first setpoint is not the start (Franka's start-pose rule).
    StartPoseInvalid = 8,
    /// A setpoint outside the (margined) position limits.
    PositionLimits = 9,
    /// The velocity between two setpoints passes the scaled limit.
    VelocityLimits = 10,
    /// The acceleration passes the scaled limit (the velocity jumps).
    VelocityDiscontinuity = 11,
    /// The jerk passes the scaled limit (the acceleration jumps).
    AccelerationDiscontinuity = 12,
    /// The last setpoint still moves: the arm would run on without setpoints.
    NotAtRest = 13,
}

impl Refusal {
    /// The refusal's name (Franka's error name for the rules it shares with the robot).
    pub fn name(self) -> &'static str {
        match self {
            Refusal::Accepted => "accepted",
            Refusal::Busy => "busy_with_another_motion",
            Refusal::NotReady => "robot_not_ready",
            Refusal::Empty => "empty_trajectory",
            Refusal::TooLong => "trajectory_too_long",
            Refusal::BadScale => "limit_scale_out_of_range",
            Refusal::StartMismatch => "start_not_the_measured_configuration",
            Refusal::NotFinite => "setpoint_not_finite",
            Refusal::StartPoseInvalid => ViolationKind::StartPoseInvalid.franka_name(),
            Refusal::PositionLimits => ViolationKind::PositionLimits.franka_name(),
            Refusal::VelocityLimits => ViolationKind::VelocityLimits.franka_name(),
            Refusal::VelocityDiscontinuity => ViolationKind::VelocityDiscontinuity.franka_name(),
            Refusal::AccelerationDiscontinuity => {
                ViolationKind::AccelerationDiscontinuity.franka_name()
            }
            Refusal::NotAtRest => "trajectory_does_not_end_at_rest",
        }
    }
}

/// Most setpoints in one trajectory (5 minutes at 1 kHz).
pub const MAX_TRAJECTORY_POINTS: usize = 300_000;

/// The adapter's answer to a trajectory, sent before its first setpoint is applied.
///
/// Layout: `id: u64`, `refusal: u32`, `joint: u32`, `index: u64`, `value, limit: f64` —
/// 40 bytes.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct TrajectoryAck {
    /// The trajectory's id.
    pub id: u64,
    /// A [`Refusal`] as u32: 0 when accepted.
    pub refusal: u32,
    /// The 1-based joint that broke a rule (0: none).
    pub joint: u32,
    /// The setpoint that broke a rule.
    pub index: u64,
    /// The offending value (rad, rad/s, rad/s², rad/s³).
    pub value: f64,
    /// The limit it broke.
    pub limit: f64,
}

impl TrajectoryAck {
    /// The refusal as words: its name, and where and by how much when a rule was broken.
    pub fn reason(&self) -> String {
        let name = Refusal::from_wire(self.refusal).map_or("unknown_refusal", Refusal::name);
        if self.joint == 0 {
            name.to_string()
        } else {
            format!(
                "{name} at setpoint {}: joint {} at {:.6} (limit {:.6})",
                self.index, self.joint, self.value, self.limit
            )
        }
    }
}

/// Where the motion of [`RobotState::motion_id`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum MotionState {
    /// No motion has run since the adapter started.
    None = 0,
    /// Setpoints are being applied.
    Running = 1,
    /// Every setpoint was applied.
    Finished = 2,
    /// Ended early by a stop request or the emergency stop; the arm braked.
    Stopped = 3,
    /// Ended by a fault (see the error flags); the arm braked.
    Failed = 4,
}

/// What the arm is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum RobotMode {
    /// Holding still, ready for a motion.
    Idle = 0,
    /// Following setpoints.
    Moving = 1,
    /// Stopped by a fault: see the error flags; needs a recover request.
    Reflex = 2,
    /// Stopped by a stop request or the emergency stop.
    Stopped = 3,
}

/// Franka's errors as bits of [`RobotState::errors`].
pub mod errors;

/// The robot's state with the motion's progress, published every cycle.
///
/// Layout: `sequence: u64`, `timestamp_ns: u64`, `q, dq, tau: [f64; 7]`, `errors: u64`,
/// `motion_id: u64`, `motion_index: u64`, `applied: u64`, `extrapolated: u64`,
/// `overruns: u64`, `work_ns: u64`, `mode: u32`, `motion_state: u32` — 248 bytes.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct RobotState {
    /// Increases by one per published state.
    pub sequence: u64,
    /// Adapter's monotonic clock (`CLOCK_MONOTONIC`, ns) when the state was published.
    pub timestamp_ns: u64,
    /// Measured joint positions (rad).
    pub q: [f64; JOINTS],
    /// Measured joint velocities (rad/s).
    pub dq: [f64; JOINTS],
    /// Measured joint torques (Nm).
    pub tau: [f64; JOINTS],
    /// Franka error flags ([`errors`]).
    pub errors: u64,
    /// The id of the trajectory running or last run (0: none yet).
    pub motion_id: u64,
    /// Setpoints of that trajectory applied so far.
    pub motion_index: u64,
    /// Setpoints applied since the adapter started, over every trajectory.
    pub applied: u64,
    /// Cycles since the adapter started in which the arm moved without a setpoint
    /// (extrapolated, as Franka extrapolates a lost packet).
    pub extrapolated: u64,
    /// Cycles since the adapter started that began a whole period or more after their
    /// deadline (missed 1 ms deadlines of the loop); with a real robot, the robot's cycles
    /// the loop missed.
    pub overruns: u64,
    /// How long the loop worked in the previous cycle, from waking to going back to sleep
    /// (ns): a late cycle after a short one was not late for its own work.
    pub work_ns: u64,
    /// What the arm is doing: a [`RobotMode`] as u32.
    pub mode: u32,
    /// Where the motion of `motion_id` is: a [`MotionState`] as u32.
    pub motion_state: u32,
}

impl RobotState {
    /// A state with every field zero (mode idle, no motion).
    pub fn zeroed() -> Self {
        Self {
            sequence: 0,
            timestamp_ns: 0,
            q: [0.0; JOINTS],
            dq: [0.0; JOINTS],
            tau: [0.0; JOINTS],
            errors: 0,
            motion_id: 0,
            motion_index: 0,
            applied: 0,
            extrapolated: 0,
            overruns: 0,
            work_ns: 0,
            mode: RobotMode::Idle as u32,
            motion_state: MotionState::None as u32,
        }
    }
}

/// What a gripper request asks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum GripperAction {
    /// Move the fingers to `width` at `speed`.
    Move = 0,
    /// Close to `width` with `force`, succeeding within `epsilon` of it.
    Grasp = 1,
    /// Stop the fingers.
    Stop = 2,
}

/// A gripper command (Franka's `move`, `grasp`, `stop`).
///
/// Layout: `action: u32`, 4 bytes padding, `width, speed, force, epsilon_inner,
/// epsilon_outer: f64` — 48 bytes.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct GripperRequest {
    /// What to do: a [`GripperAction`] as u32.
    pub action: u32,
    /// Target opening (m), 0–0.08.
    pub width: f64,
    /// Finger speed (m/s), up to 0.1.
    pub speed: f64,
    /// Grasp force (N), 5–70.
    pub force: f64,
    /// Tolerance below the width that still counts as grasped (m).
    pub epsilon_inner: f64,
    /// Tolerance above the width that still counts as grasped (m).
    pub epsilon_outer: f64,
}

/// The gripper's answer.
///
/// Layout: `accepted: u32`, `grasped: u32`, `width: f64` — 16 bytes.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
pub struct GripperResponse {
    /// 1 when the request was valid and carried out.
    pub accepted: u32,
    /// 1 when an object is held.
    pub grasped: u32,
    /// Opening after the command (m).
    pub width: f64,
}

/// What an adapter request asks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum AdapterAction {
    /// Report the state.
    Status = 0,
    /// Stop any motion in a controlled way.
    Stop = 1,
    /// Clear a reflex or stop and go back to idle.
    Recover = 2,
    /// Render and publish one camera frame from the current pose.
    CaptureFrame = 3,
}

/// An adapter control request. Layout: `action: u32` — 4 bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
pub struct AdapterRequest {
    /// What to do: an [`AdapterAction`] as u32.
    pub action: u32,
}

/// The adapter's answer. Layout: `mode: u32`, 4 bytes padding, `errors: u64`,
/// `frame_sequence: u64` — 24 bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
pub struct AdapterResponse {
    /// The arm's mode after the request: a [`RobotMode`] as u32.
    pub mode: u32,
    /// Error flags after the request.
    pub errors: u64,
    /// Sequence number of the last frame published (for `CaptureFrame`).
    pub frame_sequence: u64,
}

/// One wrist-camera frame: depth and instance labels, with the camera's intrinsics and pose.
///
/// Layout: `sequence, timestamp_ns: u64`, `fx, fy, cx, cy: f64`, `pose: [f64; 7]` (x y z qx
/// qy qz qw), `depth: [f32; 640·480]` (m, 0 invalid), `labels: [u16; 640·480]` — about 1.8 MB,
/// sent zero-copy.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[repr(C)]
pub struct CameraFrame {
    /// Increases by one per frame.
    pub sequence: u64,
    /// Adapter's monotonic clock at capture (ns).
    pub timestamp_ns: u64,
    /// Focal length x (pixels).
    pub fx: f64,
    /// Focal length y (pixels).
    pub fy: f64,
    /// Principal point x (pixels).
    pub cx: f64,
    /// Principal point y (pixels).
    pub cy: f64,
    /// World ← optical frame: x y z qx qy qz qw.
    pub pose: [f64; 7],
    /// Depth per pixel, row-major (m, 0 = no return).
    pub depth: [f32; FRAME_WIDTH * FRAME_HEIGHT],
    /// Instance label per pixel, row-major (0 none, 1 table, 2 + i object i).
    pub labels: [u16; FRAME_WIDTH * FRAME_HEIGHT],
}

impl GripperRequest {
    /// Checks the numbers against the Franka Hand's range; the reason otherwise.
    pub fn validate(&self) -> Result<(), String> {
        let finite = [
            self.width,
            self.speed,
            self.force,
            self.epsilon_inner,
            self.epsilon_outer,
        ];
        if !finite.iter().all(|v| v.is_finite()) {
            return Err("non-finite value".into());
        }
        let action = GripperAction::from_wire(self.action)
            .ok_or_else(|| format!("unknown action {}", self.action))?;
        if action != GripperAction::Stop {
            if !(0.0..=0.08).contains(&self.width) {
                return Err(format!("width {} m outside [0, 0.08]", self.width));
            }
            if !(self.speed > 0.0 && self.speed <= 0.1) {
                return Err(format!("speed {} m/s outside (0, 0.1]", self.speed));
            }
        }
        if action == GripperAction::Grasp && !(5.0..=70.0).contains(&self.force) {
            return Err(format!("force {} N outside [5, 70]", self.force));
        }
        Ok(())
    }
}

/// Enums that travel as u32.
macro_rules! wire_enum {
    ($name:ident { $($variant:ident),* }) => {
        impl $name {
            /// The variant with wire value `v`, if any.
            pub fn from_wire(v: u32) -> Option<Self> {
                [$($name::$variant),*].into_iter().find(|x| *x as u32 == v)
            }
        }
    };
}

wire_enum!(RobotMode {
    Idle,
    Moving,
    Reflex,
    Stopped
});
wire_enum!(GripperAction { Move, Grasp, Stop });
wire_enum!(MotionState {
    None,
    Running,
    Finished,
    Stopped,
    Failed
});
wire_enum!(Refusal {
    Accepted,
    Busy,
    NotReady,
    Empty,
    TooLong,
    BadScale,
    StartMismatch,
    NotFinite,
    StartPoseInvalid,
    PositionLimits,
    VelocityLimits,
    VelocityDiscontinuity,
    AccelerationDiscontinuity,
    NotAtRest
});
wire_enum!(AdapterAction {
    Status,
    Stop,
    Recover,
    CaptureFrame
});

#[cfg(test)]
mod tests;
