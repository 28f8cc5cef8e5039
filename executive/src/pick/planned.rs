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
    /// The good grasps collide with the clutter: the objects in the way, why the target
    /// counts as blocked, and the weak pick found instead (a pinch of its top or edge, as
    /// [`Planned::Pick`]), taken when no removal is left.
    Blocked(Vec<Blocker>, String, Option<(f64, f64, Motion, Grasp)>),
}
