//! Grasp planning and motion for the Panda. `grasp` proposes, scores and ranks grasps for
//! the target from one observation (the geometric baselines now, the learned cascade next);
//! `motion` turns IK solutions into motions a real Panda accepts: jerk-limited joint
//! trajectories, straight Cartesian approach and lift segments, 1 kHz setpoint streams, and
//! path collision checks.

pub mod error;
pub mod grasp;
pub mod motion;
mod threads;

pub use error::{PlannerError, Result};
