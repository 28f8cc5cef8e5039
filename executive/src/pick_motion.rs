//! From ranked grasps to a pick the arm can run: IK and the pick motion (transit, approach,
//! lift) for the best-scored candidates in turn, each swept through the observed scene, the
//! first that passes is the one. Shared by the executive and `clutch bench plan`.

use kinematics::gripper::Grasp;
use kinematics::{ArmCollision, IkSolver, JointVector};
use planner::grasp::pipeline::GraspPlan;
use planner::grasp::quality::BetweenFingers;
use planner::motion::path_check::{PathChecker, SceneObstacles};
use planner::motion::pick::{PickRequest, plan_pick};
use planner::motion::{LineSampling, Motion, MotionLimits};

/// How many of the best-scored grasps get a motion planned before giving up.
pub const CANDIDATES: usize = 30;
/// Lowest score of a grasp worth trying (quality × (1 − collision)).
pub const MIN_SCORE: f64 = 0.1;
/// Voxel of the observed scene for the path check (m).
const PATH_VOXEL: f64 = 0.01;

/// What planning a pick motion needs of the arm.
#[derive(Debug, Clone, Copy)]
pub struct ArmPlanning<'a> {
    /// Inverse kinematics.
    pub ik: &'a IkSolver,
    /// The arm's collision model.
    pub arm: &'a ArmCollision,
    /// Motion limits.
    pub limits: &'a MotionLimits,
    /// Sampling of the Cartesian segments.
    pub sampling: &'a LineSampling,
    /// Where the motion starts (the observation pose).
    pub start: JointVector,
    /// Where the fingers should stop, from the target's points.
    pub quality: &'a BetweenFingers,
}

/// The outcome of the search.
#[derive(Debug)]
pub enum Candidate {
    /// The best grasp the arm reaches: its score, the object's width between the fingers
    /// (where they should stop), the pick motion and the grasp.
    Found(f64, f64, Motion, Grasp),
    /// Reachable grasps exist and each runs the arm into the scene: why, per grasp.
    Colliding(Vec<String>),
    /// No candidate has a pick motion.
    Unreachable,
    /// The observed scene could not be built for the path check.
    NoScene(String),
}

/// The first of `plan`'s candidates (score ≥ [`MIN_SCORE`], best first, at most
/// [`CANDIDATES`]) with a pick motion that stays clear of the observed scene.
pub fn first_pick(plan: &GraspPlan, target: u16, arm: &ArmPlanning<'_>) -> Candidate {
    let scene = match SceneObstacles::observed(
        &plan.clouds.cloud,
        &plan.clouds.plane,
        target,
        PATH_VOXEL,
    ) {
        Ok(scene) => scene,
        Err(e) => return Candidate::NoScene(e.to_string()),
    };
    let checker = PathChecker::new(arm.ik.model(), arm.arm);
    let mut colliding = Vec::new();
    for s in plan
        .ranked
        .iter()
        .filter(|s| s.score >= MIN_SCORE)
        .take(CANDIDATES)
    {
        let request = PickRequest {
            opening: s.grasp.width,
            ..PickRequest::new(arm.start, s.grasp.pose)
        };
        if let Ok(pick) = plan_pick(arm.ik, arm.limits, arm.sampling, &request) {
            match checker.check(&pick.motion, &scene) {
                Ok(()) => {
                    let width = arm
                        .quality
                        .object_width(&s.grasp, &plan.clouds.object)
                        .unwrap_or(s.grasp.width);
                    return Candidate::Found(s.score, width, pick.motion, s.grasp);
                }
                Err(e) => colliding.push(e.to_string()),
            }
        }
    }
    if colliding.is_empty() {
        Candidate::Unreachable
    } else {
        Candidate::Colliding(colliding)
    }
}
