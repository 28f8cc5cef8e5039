//! Grasp planning for the target: samplers that propose grasps on the target's cloud,
//! scorers of grasp quality and of collision with the clutter, and the ranking that combines
//! them, and the ranking of the objects that block the target. Each stage has the Ruckig shape: a plain input, one main call, a plain output.

pub mod blockers;
pub mod collision;
pub mod learned;
pub mod normals;
pub mod pipeline;
pub mod quality;
pub mod ranking;
pub mod sampler;
pub mod standoff;

pub use kinematics::gripper::{CONTROL_POINTS, Grasp, Gripper};
