//! What planning the target found.

use kinematics::gripper::Grasp;
use planner::grasp::blockers::Blocker;
use planner::motion::Motion;

/// What planning found for the target.
pub(super) enum Planned {
    /// The best grasp the arm reaches: its score, the object's width between the fingers
    /// (where they should stop), the pick motion and the grasp.
    Pick(f64, f64, Motion, Grasp),
    /// No grasp, and why.
    NoGrasp(String),
    /// The good grasps collide with the clutter: the objects in the way, and why the target
    /// counts as blocked.
    Blocked(Vec<Blocker>, String),
}
