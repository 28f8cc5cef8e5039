//! The driver trait: what the adapter needs from a robot, one 1 kHz cycle at a time, and the
//! numbered setpoint it hands the robot each cycle. The sim and mock drivers implement it, and
//! the Franka driver drives a real arm over FCI.

pub mod arm;
#[cfg(feature = "sim")]
pub mod camera;
pub mod faults;
pub mod franka;
pub mod mock;
#[cfg(feature = "sim")]
pub mod scene_camera;
#[cfg(feature = "sim")]
pub mod sim;
pub mod wrist_camera;

use kinematics::franka_rules::START_POSE_TOLERANCE;
use kinematics::{FRANKA_LIMITS, JointLimits, JointVector};

use crate::messages::{GripperRequest, GripperResponse, JOINTS, RobotState, TrajectoryPoint};

/// A setpoint as the adapter hands it to the robot in one cycle, numbered as Franka numbers
/// its packets (0 starts a motion), so that a driver whose link delays or loses packets can
/// tell a stale one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointCommand {
    /// Index of the setpoint in its trajectory.
    pub sequence: u64,
    /// Joint positions (rad).
    pub q: [f64; JOINTS],
    /// Joint velocities (rad/s).
    pub dq: [f64; JOINTS],
    /// Joint accelerations (rad/s²).
    pub ddq: [f64; JOINTS],
}

impl JointCommand {
    /// Setpoint `sequence` of a trajectory.
    pub fn of(sequence: u64, point: &TrajectoryPoint) -> Self {
        Self {
            sequence,
            q: point.q,
            dq: point.dq,
            ddq: point.ddq,
        }
    }

    /// Checks that every number is finite; the name of the first bad field otherwise.
    pub fn validate(&self) -> Result<(), &'static str> {
        let fields: [(&'static str, &[f64; JOINTS]); 3] =
            [("q", &self.q), ("dq", &self.dq), ("ddq", &self.ddq)];
        for (name, v) in fields {
            if !v.iter().all(|x| x.is_finite()) {
                return Err(name);
            }
        }
        Ok(())
    }
}

/// A robot the adapter drives.
pub trait Driver {
    /// Advances one control cycle with the command that arrived in it (`None`: none did),
    /// and returns the state measured at its end; `None` when the robot sent no state (a
    /// frozen driver).
    fn cycle(&mut self, command: Option<&JointCommand>) -> Option<RobotState>;

    /// True when [`Driver::cycle`] itself waits for the robot's next cycle (a real robot's
    /// clock paces the loop); false when the adapter's timer must.
    fn paced(&self) -> bool {
        false
    }

    /// The robot's cycles the last [`Driver::cycle`] spanned: one, or more when a paced
    /// driver's robot went on without the loop (it extrapolated the cycles it missed, and the
    /// next setpoint must be the one for its time).
    fn elapsed_cycles(&self) -> u64 {
        1
    }

    /// The joint limits of the robot driven, which bound every trajectory beside the limits
    /// it was planned within: the Panda's published ones unless the robot says otherwise.
    fn limits(&self) -> JointLimits {
        FRANKA_LIMITS
    }

    /// How far a trajectory's start may lie from the measured configuration (rad): Franka's
    /// 1e-4 for an arm that ends each motion on its last setpoint; more for a real arm, whose
    /// measured position settles and sags under its joint impedance (the driver then starts
    /// the motion from the position the robot holds).
    fn start_tolerance(&self) -> f64 {
        START_POSE_TOLERANCE
    }

    /// The robot's velocity range (lower, upper) at `q` where it depends on the position (an
    /// FR3's narrows towards the ends of its joints' ranges); None where [`Driver::limits`]
    /// alone bound it.
    fn velocity_limits(&self, _q: &JointVector) -> Option<(JointVector, JointVector)> {
        None
    }

    /// Starts a gripper request; the reason when it is rejected (nothing moves then).
    fn gripper_start(&mut self, request: &GripperRequest) -> Result<(), String>;

    /// The answer to the gripper request being carried out, once it is done.
    fn gripper_done(&mut self) -> Option<GripperResponse>;

    /// The fingers' opening now (m).
    fn gripper_width(&self) -> f64;

    /// Starts capturing a camera frame from the current pose; the sequence number it will be
    /// published with on the camera service, or why there is none.
    fn capture_frame(&mut self) -> Result<u64, String>;

    /// Brakes any motion within the joint limits and holds.
    fn stop(&mut self);

    /// Clears a reflex or stop; false when the robot cannot be recovered.
    fn recover(&mut self) -> bool;

    /// The state at the end of the last cycle.
    fn state(&self) -> RobotState;
}
