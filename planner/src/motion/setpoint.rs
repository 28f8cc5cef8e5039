//! One commanded state of the arm.

use kinematics::{DOF, JointVector};

/// One commanded state: position, velocity and acceleration of the seven joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint {
    /// Joint positions (rad).
    pub q: JointVector,
    /// Joint velocities (rad/s).
    pub dq: JointVector,
    /// Joint accelerations (rad/s²).
    pub ddq: JointVector,
}

impl Setpoint {
    /// At rest at `q`.
    pub fn at_rest(q: JointVector) -> Self {
        Self {
            q,
            dq: [0.0; DOF],
            ddq: [0.0; DOF],
        }
    }
}
