//! The driver trait: what the adapter needs from a robot, one 1 kHz cycle at a time. The sim
//! and mock drivers implement it; a real Franka driver (libfranka's joint-position interface)
//! would too.

pub mod mock;

use crate::messages::{GripperRequest, GripperResponse, JointCommand, RobotState};

/// A robot the adapter drives.
pub trait Driver {
    /// Advances one control cycle with the command that arrived in it (`None`: none did),
    /// and returns the state measured at its end.
    fn cycle(&mut self, command: Option<&JointCommand>) -> RobotState;

    /// Carries out a gripper request.
    fn gripper(&mut self, request: &GripperRequest) -> GripperResponse;

    /// Brakes any motion within the joint limits and holds.
    fn stop(&mut self);

    /// Clears a reflex or stop; false when the robot cannot be recovered.
    fn recover(&mut self) -> bool;

    /// The state at the end of the last cycle.
    fn state(&self) -> RobotState;
}
