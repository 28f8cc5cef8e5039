//! Grasp planning and motion for the Panda. `motion` turns IK solutions into motions a real
//! Panda accepts: jerk-limited joint trajectories, straight Cartesian approach and lift
//! segments, 1 kHz setpoint streams, and path collision checks. Grasp planning (`grasp`)
//! arrives with its issues.

pub mod error;
pub mod grasp;
pub mod motion;

pub use error::{PlannerError, Result};
