//! From ranked grasps to a pick the arm can run: IK and the pick motion (transit, approach,
//! lift, carry to the drop zone, return to look) for the best-scored candidates in turn, each
//! swept through the observed scene with the held object swept along while carried; the
//! first that passes is the one. The lift raises the held object over the tallest object
//! seen, so that the carry to the drop zone passes above the clutter. The one choice of a grasp:
//! the executive, `clutch plan`, `clutch eval`'s first choice and `clutch bench plan` all
//! choose by [`first_pick`].

use kinematics::camera::LabelImage;
use kinematics::cell::{Cell, MotionCell};
use kinematics::collision::mesh::DecompositionParams;
use kinematics::gripper::{Grasp, Gripper};
use kinematics::{ArmCollision, IkConfig, IkSolver, JointVector, PandaModel};
use nalgebra::{Isometry3, Point3};
use perception::observation::TargetClouds;
use perception::visibility::View;
use planner::PlannerError;
use planner::grasp::blockers::{Blocker, most_blocking_first, other_objects};
use planner::grasp::pipeline::GraspPlan;
use planner::grasp::quality::{BetweenFingers, GatePoints};
use planner::grasp::ranking::ScoredGrasp;
use planner::motion::carry::{CarryRequest, plan_carries};
use planner::motion::path_check::{PathChecker, SceneObstacles};
use planner::motion::pick::{PickMotion, PickRequest, plan_pick};
use planner::motion::{LineSampling, Motion, MotionLimits, SegmentKind};

/// How many of the best-scored grasps get a motion planned before giving up.
pub const CANDIDATES: usize = 30;
/// Lowest score of a grasp worth trying (quality × (1 − collision)).
pub const MIN_SCORE: f64 = 0.1;
/// How far into a finger from its pad's face the places [`fingers_seen`] tests lie (m).
const FINGER_OFFSET: f64 = 0.005;
/// How far behind the surface the camera saw a point must lie to count as hidden (m): more
/// than the depth noise.
const HIDDEN_MARGIN: f64 = 0.005;
/// Voxel of the observed scene for the path check (m): at 1 cm the target's voxels grew into
/// the palm of rim pinches (a mug's, a bowl's), which were refused; at 5 mm the first choice
/// rose from 0.317 to 0.383 and from 0.375 to 0.417 of the targets on two sets of held-out
/// scenes, none of them blocked.
const PATH_VOXEL: f64 = 0.005;
/// The lift that raises the held object (resting on the table) `reach.carry_clearance` above
/// the tallest other object seen, within [`reach.min_lift`, `reach.max_lift`].
pub fn lift_height(clouds: &TargetClouds, target: u16, reach: &MotionCell) -> f64 {
    let tallest = clouds
        .cloud
        .points
        .iter()
        .zip(&clouds.cloud.labels)
        .filter(|(_, l)| **l > LabelImage::TABLE && **l != target)
        .map(|(p, _)| f64::from(clouds.plane.height(p)))
        .fold(0.0, f64::max);
    (tallest + reach.carry_clearance).clamp(reach.min_lift, reach.max_lift)
}

/// The arm's models for planning picks in a cell, built once: IK, the collision model, the
/// hand, the cell's motion limits, reach and drop zone, and the Cartesian sampling.
pub struct ArmModels {
    /// Inverse kinematics.
    pub ik: IkSolver,
    /// The arm's collision model.
    pub arm: ArmCollision,
    /// The hand's collision geometry.
    pub gripper: Gripper,
    /// The executive's motion limits.
    pub limits: MotionLimits,
    /// Sampling of the Cartesian segments.
    pub sampling: LineSampling,
    /// The approach and lift.
    pub reach: MotionCell,
    /// Where picked objects are let go of (grasp frame).
    pub drop: Isometry3<f64>,
    /// Opening of the hand on its way back from the drop zone (m).
    pub open_width: f64,
}

impl ArmModels {
    /// The models of `model` in `cell`.
    pub fn new(model: &PandaModel, cell: &Cell) -> Result<Self, Box<dyn std::error::Error>> {
        // IK within the motions' limits: a solution in Franka's last millimetre of a joint
        // would be refused by the motion planner after all.
        let limits = MotionLimits::new(cell.safety_scale(), cell.robot.cartesian_speed)?;
        let ik = IkSolver::new(model.clone(), limits.joint, IkConfig::default())?;
        let arm = ArmCollision::load(model, &DecompositionParams::default())?;
        let gripper = Gripper::new(model, &arm);
        Ok(Self {
            ik,
            arm,
            gripper,
            limits,
            sampling: LineSampling::default(),
            reach: cell.motion,
            drop: cell.drop_pose(),
            open_width: cell.hand.open_width,
        })
    }

    /// What [`first_pick`] needs, the motion starting at `start`.
    pub fn planning<'a>(
        &'a self,
        start: JointVector,
        quality: &'a BetweenFingers,
    ) -> ArmPlanning<'a> {
        ArmPlanning {
            models: self,
            start,
            quality,
        }
    }
}

/// What planning a pick motion needs of the arm.
#[derive(Clone, Copy)]
pub struct ArmPlanning<'a> {
    /// The arm's models in the cell.
    pub models: &'a ArmModels,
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
    /// Reachable grasps exist and each runs the arm into the scene: each grasp's refusal.
    Colliding(Vec<Refusal>),
    /// No candidate has a pick motion.
    Unreachable,
    /// The observed scene could not be built for the path check.
    NoScene(String),
}

/// A reachable grasp whose pick motions all run the arm into the observed scene.
#[derive(Debug, Clone)]
pub struct Refusal {
    /// The grasp's score.
    pub score: f64,
    /// Why the last motion tried was refused (the path check's collision).
    pub why: String,
    /// The motions tried (direct, and hovering when the direct transit collided).
    pub motions: Vec<Motion>,
}

/// What the refusals of [`Candidate::Colliding`] say, in one line.
pub fn refused_summary(refused: &[Refusal]) -> String {
    match refused.first() {
        Some(first) => format!(
            "{} reachable grasps run the arm into the scene (first: {})",
            refused.len(),
            first.why
        ),
        None => "no reachable grasp was refused".into(),
    }
}

/// The first of `plan`'s candidates (score ≥ [`MIN_SCORE`], the [`CANDIDATES`] best, tried
/// by the evaluator's quality: [`candidates`]) that holds the target across rather than by a
/// corner ([`BetweenFingers::holds_across`]), with a pick motion that stays clear of the observed
/// scene, the firm grasps tried before the weak ([`tried_in_turn`]); a candidate whose
/// transit meets the scene is tried once more with the transit coming down onto the
/// pre-grasp from the carry height. With no other object in view, the candidates are the
/// grasps by their quality alone: the collision scorer judges the hand against the clutter,
/// and where there is none the path check, which sees the table as it is, decides.
pub fn first_pick(plan: &GraspPlan, target: u16, arm: &ArmPlanning<'_>) -> Candidate {
    let scene = match observed(plan, target) {
        Ok(scene) => scene,
        Err(e) => return Candidate::NoScene(e.to_string()),
    };
    let checker = PathChecker::new(arm.models.ik.model(), &arm.models.arm);
    let lift = lift_height(&plan.clouds, target, &arm.models.reach);
    let mut colliding = Vec::new();
    for s in tried_in_turn(plan, target, arm.quality) {
        let direct = PickRequest {
            opening: s.grasp.width,
            lift_height: lift,
            approach_distance: arm.models.reach.approach_distance,
            ..PickRequest::new(arm.start, s.grasp.pose)
        };
        // A transit that sweeps the hand through the clutter is tried again coming down
        // onto the pre-grasp from the carry height.
        let hovering = PickRequest {
            hover: Some(lift),
            ..direct
        };
        let mut refused = None;
        let mut motions = Vec::new();
        for request in [direct, hovering] {
            let Ok(pick) = plan_pick(
                &arm.models.ik,
                &arm.models.limits,
                &arm.models.sampling,
                &request,
            ) else {
                break;
            };
            let e = match checker.check(&pick.motion, &scene) {
                Ok(()) => {
                    let width = arm
                        .quality
                        .object_width(&s.grasp, &GatePoints::new(&plan.clouds.object))
                        .unwrap_or(s.grasp.width);
                    match carried(&pick, width, arm, &checker, &scene) {
                        Ok(motion) => return Candidate::Found(s.score, width, motion, s.grasp),
                        Err((e, tried)) => {
                            motions.extend(tried);
                            e
                        }
                    }
                }
                Err(e) => {
                    motions.push(pick.motion);
                    e
                }
            };
            let in_transit = matches!(
                &e,
                PlannerError::Collision { segment, .. }
                    if segment == SegmentKind::Transit.name()
            );
            refused = Some(e.to_string());
            if !in_transit {
                break;
            }
        }
        colliding.extend(refused.map(|why| Refusal {
            score: s.score,
            why,
            motions,
        }));
    }
    if colliding.is_empty() {
        Candidate::Unreachable
    } else {
        Candidate::Colliding(colliding)
    }
}

/// The grasps [`first_pick`] tries: the [`CANDIDATES`] best by score, or with no other object
/// in view by quality (the score then is the quality), in the order of the evaluator's
/// quality. The score, quality × (1 − collision), decides which grasps are worth a motion;
/// the path check then sweeps each through the observed scene, so the collision scorer's
/// factor in the order would only put first, for standing a little further from the
/// clutter, grasps less likely to hold (100 development scenes, `clutch eval --seed 1
/// --first-choice-only`: first choice by score 0.882, by quality 0.890; packed 0.819,
/// 0.841).
fn candidates(plan: &GraspPlan, target: u16) -> Vec<ScoredGrasp> {
    let alone = other_objects(&plan.clouds.cloud.labels, target).is_empty();
    let mut out: Vec<ScoredGrasp> = plan
        .ranked
        .iter()
        .map(|s| ScoredGrasp {
            score: if alone { s.quality } else { s.score },
            ..*s
        })
        .filter(|s| s.score >= MIN_SCORE)
        .collect();
    if alone {
        out.sort_by(|a, b| b.score.total_cmp(&a.score));
    }
    out.truncate(CANDIDATES);
    out.sort_by(|a, b| b.quality.total_cmp(&a.quality));
    out
}

/// The candidates that hold the target across, in the order [`first_pick`] tries them: the
/// firm ones ([`firm`]) first, then the weak, each by quality ([`candidates`]). A weak grasp
/// scored above a firm one is tried only when no firm grasp has a clear pick motion: on 60
/// held-out scenes (`clutch eval --seed 1`) the firm candidates held in 91 % of their
/// trials, the weak ones in 55 %. Within each tier the grasps whose fingers come down where
/// the camera saw ([`fingers_seen`]) go first: in physics, 25 % of the candidates whose
/// fingers would go behind a surface it saw put the open hand into the target, against 5 %
/// of the others (4,745 candidates on 45 packed development scenes, seed 1); first choice
/// 0.841 → 0.853 packed, 0.890 → 0.895 scattered (seed 1), 0.795 → 0.806 packed (seed 2).
fn tried_in_turn(plan: &GraspPlan, target: u16, quality: &BetweenFingers) -> Vec<ScoredGrasp> {
    let points = &plan.clouds.object;
    let object = GatePoints::new(points);
    let (firm, weak): (Vec<ScoredGrasp>, Vec<ScoredGrasp>) = candidates(plan, target)
        .into_iter()
        .filter(|s| quality.holds_across(&s.grasp, points))
        .partition(|s| firm(quality, &s.grasp, &object, points));
    let seen_first = |tier: Vec<ScoredGrasp>| {
        let (seen, hidden): (Vec<ScoredGrasp>, Vec<ScoredGrasp>) =
            tier.into_iter().partition(|s| {
                plan.view
                    .as_ref()
                    .is_none_or(|v| fingers_seen(quality, &s.grasp, v))
            });
        seen.into_iter().chain(hidden)
    };
    seen_first(firm).chain(seen_first(weak)).collect()
}

/// True when no place of either finger of `grasp` at the open width ([`FINGER_OFFSET`] into
/// the finger from its pad's face, over the pad's width and depth) lies hidden from `view`
/// behind a surface the camera saw ([`HIDDEN_MARGIN`]): a finger that comes down where the
/// camera could not see may meet the target's unseen side.
fn fingers_seen(quality: &BetweenFingers, grasp: &Grasp, view: &View) -> bool {
    let x = 0.5 * grasp.width + FINGER_OFFSET;
    let [near, far] = quality.pad_depth;
    let y = 0.8 * quality.pad_half_width;
    [-x, x].iter().all(|&x| {
        [-y, 0.0, y].iter().all(|&y| {
            [0.125, 0.5, 0.875].iter().all(|t| {
                let p = grasp.pose * Point3::new(x, y, near + t * (far - near));
                !view.hidden(&p, HIDDEN_MARGIN)
            })
        })
    })
}

/// `pick` followed by the first carry to the drop zone (object in hand, `holding` m between
/// the fingers) and return to look that clears `scene`; or the last refusal and the whole
/// motions refused.
fn carried(
    pick: &PickMotion,
    holding: f64,
    arm: &ArmPlanning<'_>,
    checker: &PathChecker<'_>,
    scene: &SceneObstacles,
) -> Result<Motion, (PlannerError, Vec<Motion>)> {
    let request = CarryRequest {
        lifted: pick.lifted,
        drop: arm.models.drop,
        look: arm.start,
        holding,
        opening: arm.models.open_width,
    };
    let carries = plan_carries(
        &arm.models.ik,
        &arm.models.limits,
        &arm.models.sampling,
        &request,
    )
    .map_err(|e| (e, Vec::new()))?;
    let mut tried = Vec::new();
    let mut last = None;
    for carry in carries {
        let mut motion = pick.motion.clone();
        for segment in carry {
            motion.push(segment).map_err(|e| (e, Vec::new()))?;
        }
        match checker.check_from(&motion, scene, pick.motion.duration()) {
            Ok(()) => return Ok(motion),
            Err(e) => {
                last = Some(e);
                tried.push(motion);
            }
        }
    }
    Err((
        last.unwrap_or_else(|| PlannerError::InvalidInput {
            what: "carry".into(),
            reason: "no carry to the drop zone planned".into(),
        }),
        tried,
    ))
}

/// The observed scene of `plan` for the path check, without `target` among the clutter.
fn observed(plan: &GraspPlan, target: u16) -> planner::Result<SceneObstacles> {
    let clouds = &plan.clouds;
    SceneObstacles::observed(&clouds.cloud, &clouds.plane, target, PATH_VOXEL)
}

/// Where [`first_pick`] found only `chosen` (scored `score`), a weak grasp ([`firm`] false:
/// it pinches the target's top or meets its edge with one fingertip): the objects in the way
/// of the better-scored firm grasps, most blocking first, when the path check refused those
/// grasps' motions and removing one of the objects lets one through; None otherwise. A
/// target that stands a little above its neighbours, with the gaps between them too narrow
/// for the fingers, is blocked though its top can be pinched, or its edge reached over a
/// neighbour.
pub fn deeper_blockers(
    plan: &GraspPlan,
    target: u16,
    chosen: &Grasp,
    score: f64,
    arm: &ArmPlanning<'_>,
) -> planner::Result<Option<Vec<Blocker>>> {
    let object = GatePoints::new(&plan.clouds.object);
    let firm = |g: &Grasp| firm(arm.quality, g, &object, &plan.clouds.object);
    if firm(chosen) {
        return Ok(None);
    }
    let deeper = GraspPlan {
        ranked: plan
            .ranked
            .iter()
            .filter(|s| s.score > score && firm(&s.grasp))
            .copied()
            .collect(),
        ..plan.clone()
    };
    let Candidate::Colliding(refused) = first_pick(&deeper, target, arm) else {
        return Ok(None);
    };
    let blockers = path_blockers(&deeper, target, &refused, arm)?;
    Ok(blockers
        .first()
        .is_some_and(|b| b.alpha > 0.0)
        .then_some(blockers))
}

/// True when `grasp` holds the target (`points`, and the same as `object`) firmly: its
/// fingertips reach the middle of what they hold ([`BetweenFingers::reaches_middle`]) and
/// both pads face the target over a centimetre or more
/// ([`BetweenFingers::grips_with_both_pads`]). As a filter of the first choice the second
/// passes over as many grasps that would have held as ones that would not (on 60 held-out
/// scenes, `clutch eval --seed 1`: targets with no grasp chosen 7.5 % → 15.3 %, dropped
/// 6.1 % → 1.9 %), so it orders the candidates ([`tried_in_turn`]) and decides whether to
/// clear the way for a better grasp, and rules none out.
fn firm(
    quality: &BetweenFingers,
    grasp: &Grasp,
    object: &GatePoints,
    points: &[Point3<f32>],
) -> bool {
    quality.reaches_middle(grasp, object) && quality.grips_with_both_pads(grasp, points)
}

/// The objects in the way of the pick motions the path check `refused` (from [`first_pick`]
/// on `plan`), most blocking first (ties by label): the paper's α with the path check as the
/// collision judgement, α_j = Σ_g s(g) · [a motion of g clears the scene without j] / Σ_g s(g)
/// over the refused grasps g and their scores s; `freed` counts those grasps.
pub fn path_blockers(
    plan: &GraspPlan,
    target: u16,
    refused: &[Refusal],
    arm: &ArmPlanning<'_>,
) -> planner::Result<Vec<Blocker>> {
    let checker = PathChecker::new(arm.models.ik.model(), &arm.models.arm);
    let total: f64 = refused.iter().map(|r| r.score).sum();
    let labels = other_objects(&plan.clouds.cloud.labels, target);
    let observed = observed(plan, target)?;
    let mut out = Vec::with_capacity(labels.len());
    for label in labels {
        let scene = observed.without(&plan.clouds.cloud, target, label, PATH_VOXEL)?;
        let (mut freed, mut weight) = (0, 0.0);
        for r in refused {
            if r.motions.iter().any(|m| checker.check(m, &scene).is_ok()) {
                freed += 1;
                weight += r.score;
            }
        }
        out.push(Blocker {
            label,
            alpha: if total > 0.0 { weight / total } else { 0.0 },
            freed,
        });
    }
    most_blocking_first(&mut out);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Point3, Vector3};
    use perception::{LabeledCloud, Plane};

    /// Clouds over a table at z = 0.05 with the points at `heights` above it, labelled.
    fn clouds(points: &[(f32, u16)]) -> TargetClouds {
        let cloud = LabeledCloud {
            points: points
                .iter()
                .map(|(h, _)| Point3::new(0.5, 0.0, 0.05 + h))
                .collect(),
            labels: points.iter().map(|p| p.1).collect(),
        };
        TargetClouds {
            plane: Plane {
                normal: Vector3::z(),
                d: 0.05,
            },
            cloud: cloud.clone(),
            object: Vec::new(),
            scene: cloud,
            centroid: Point3::origin(),
        }
    }

    #[test]
    fn alone_on_the_table_the_grasps_are_tried_by_quality() {
        let target = LabelImage::object_label(0);
        let other = LabelImage::object_label(1);
        let grasp = |x: f64| Grasp {
            pose: Isometry3::translation(x, 0.0, 0.2),
            width: 0.08,
        };
        // The collision scorer vetoed the better grasp (score 0).
        let ranked = vec![
            ScoredGrasp {
                grasp: grasp(0.1),
                quality: 0.6,
                collision: 0.3,
                score: 0.42,
            },
            ScoredGrasp {
                grasp: grasp(0.2),
                quality: 0.9,
                collision: 0.8,
                score: 0.0,
            },
        ];
        let plan = |points: &[(f32, u16)]| GraspPlan {
            clouds: clouds(points),
            ranked: ranked.clone(),
            timing: Default::default(),
            view: None,
        };
        let alone = candidates(&plan(&[(0.05, target)]), target);
        let scores: Vec<f64> = alone.iter().map(|s| s.score).collect();
        assert_eq!(scores, [0.9, 0.6]);
        assert_eq!(alone[0].grasp, grasp(0.2));
        let crowded = candidates(&plan(&[(0.05, target), (0.05, other)]), target);
        assert_eq!(crowded.len(), 1);
        assert_eq!(crowded[0].grasp, grasp(0.1));
    }

    /// The surface points of a box with corners `lo` and `hi`, on a 3 mm grid.
    fn box_surface(lo: [f32; 3], hi: [f32; 3]) -> Vec<Point3<f32>> {
        let steps = |a: f32, b: f32| ((b - a) / 0.003).ceil() as usize;
        let at = |a: f32, b: f32, i: usize, n: usize| a + (b - a) * i as f32 / n as f32;
        let mut out = Vec::new();
        let n: Vec<usize> = (0..3).map(|k| steps(lo[k], hi[k])).collect();
        for i in 0..=n[0] {
            for j in 0..=n[1] {
                for k in 0..=n[2] {
                    let on_face = i == 0 || i == n[0] || j == 0 || j == n[1] || k == n[2];
                    if on_face {
                        out.push(Point3::new(
                            at(lo[0], hi[0], i, n[0]),
                            at(lo[1], hi[1], j, n[1]),
                            at(lo[2], hi[2], k, n[2]),
                        ));
                    }
                }
            }
        }
        out
    }

    /// The plan of `ranked` for a 4 × 4 cm box 7 cm tall at (0.5, 0) (object 0) among the
    /// boxes `neighbours` (`(label, lo, hi)`), on a table at z = 0.
    fn box_plan(neighbours: &[(u16, [f32; 3], [f32; 3])], ranked: Vec<ScoredGrasp>) -> GraspPlan {
        let target = LabelImage::object_label(0);
        let mut cloud = LabeledCloud::default();
        let the_box = (target, [0.48, -0.02, 0.0], [0.52, 0.02, 0.07]);
        for (label, lo, hi) in std::iter::once(&the_box).chain(neighbours) {
            let points = box_surface(*lo, *hi);
            cloud
                .labels
                .extend(std::iter::repeat_n(*label, points.len()));
            cloud.points.extend(points);
        }
        let object = cloud.with_label(target);
        let clouds = TargetClouds {
            plane: Plane {
                normal: Vector3::z(),
                d: 0.0,
            },
            cloud: cloud.clone(),
            object,
            scene: cloud,
            centroid: Point3::new(0.5, 0.0, 0.03),
        };
        GraspPlan {
            clouds,
            ranked,
            timing: Default::default(),
            view: None,
        }
    }

    /// From above a 7 cm target's top at (0.5, 0), closing along x, the fingertips `depth`
    /// into the target.
    fn from_above(depth: f64) -> Grasp {
        Grasp {
            pose: Isometry3::from_parts(
                nalgebra::Translation3::new(0.5, 0.0, 0.07 - depth + 0.112),
                nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
            ),
            width: 0.08,
        }
    }

    /// `grasp` (from above, closing along x) turned a quarter about its approach.
    fn closing_along_y(grasp: Grasp) -> Grasp {
        let turn = nalgebra::UnitQuaternion::from_axis_angle(
            &Vector3::z_axis(),
            std::f64::consts::FRAC_PI_2,
        );
        Grasp {
            pose: grasp.pose * turn,
            ..grasp
        }
    }

    /// `grasp` scored `score`, clear of the clutter.
    fn scored(grasp: Grasp, score: f64) -> ScoredGrasp {
        ScoredGrasp {
            grasp,
            quality: score,
            collision: 0.0,
            score,
        }
    }

    /// A 4 × 4 cm neighbour 5 cm tall, 20 cm beside the box of [`box_plan`].
    fn far_neighbour() -> (u16, [f32; 3], [f32; 3]) {
        (
            LabelImage::object_label(1),
            [0.48, 0.2, 0.0],
            [0.52, 0.24, 0.05],
        )
    }

    /// The simulated cell's arm models and its observation pose.
    fn sim_arms() -> (ArmModels, JointVector) {
        let model = PandaModel::load_default().unwrap();
        let cell = Cell::sim();
        let arms = ArmModels::new(&model, &cell).unwrap();
        let (start, _) = kinematics::observation::cell_observation(
            &model,
            &cell,
            &cell.table().unwrap_or_default(),
        )
        .unwrap();
        (arms, start)
    }

    #[test]
    fn a_firm_grasp_is_tried_before_a_better_scored_pinch_of_the_top() {
        // A 4 × 4 cm box 7 cm tall, a neighbour 20 cm away: both grasps are reachable and
        // clear; the deep one is taken though the pinch scored more, and the pinch when it
        // is the only one.
        let target = LabelImage::object_label(0);
        let neighbour = far_neighbour();
        let (deep, pinch) = (from_above(0.035), from_above(0.012));
        let plan = box_plan(&[neighbour], vec![scored(pinch, 0.8), scored(deep, 0.5)]);
        let (arms, start) = sim_arms();
        let quality = BetweenFingers::default();
        let arm = arms.planning(start, &quality);
        let found = |plan: &GraspPlan| match first_pick(plan, target, &arm) {
            Candidate::Found(score, _, _, grasp) => (score, grasp),
            other => panic!("both grasps are reachable and clear: {other:?}"),
        };
        assert_eq!(found(&plan), (0.5, deep));
        let pinch_only = GraspPlan {
            ranked: vec![scored(pinch, 0.8)],
            ..plan
        };
        assert_eq!(found(&pinch_only), (0.8, pinch));
    }

    #[test]
    fn of_two_clear_firm_grasps_the_likelier_to_hold_is_tried_first() {
        // Both reach the box's middle from above, one closing along x, one along y: the
        // first scores more for standing further from the clutter, the second is likelier
        // to hold, and is taken; with its quality under the first's, the first is.
        let target = LabelImage::object_label(0);
        let neighbour = far_neighbour();
        let along_x = from_above(0.035);
        let along_y = closing_along_y(along_x);
        let graded = |grasp: Grasp, quality: f64, collision: f64| ScoredGrasp {
            grasp,
            quality,
            collision,
            score: quality * (1.0 - collision),
        };
        let (arms, start) = sim_arms();
        let quality = BetweenFingers::default();
        let arm = arms.planning(start, &quality);
        let found = |ranked: Vec<ScoredGrasp>| match first_pick(
            &box_plan(&[neighbour], ranked),
            target,
            &arm,
        ) {
            Candidate::Found(_, _, _, grasp) => grasp,
            other => panic!("both grasps are reachable and clear: {other:?}"),
        };
        let far = graded(along_x, 0.65, 0.08);
        assert_eq!(found(vec![far, graded(along_y, 0.9, 0.45)]), along_y);
        assert_eq!(found(vec![far, graded(along_y, 0.6, 0.0)]), along_x);
    }

    #[test]
    fn a_grasp_whose_fingers_come_down_where_the_camera_could_not_see_is_tried_after_one_seen() {
        // The box's two grasps from above as in the test before, the one closing along y
        // the likelier to hold. A camera 1 m above the box saw a surface at the box's top
        // height beside it on ±y (|y| > 3 cm) and nothing else: the along-y fingers would
        // come down behind that surface, the along-x ones where it saw nothing in the way.
        let target = LabelImage::object_label(0);
        let along_x = from_above(0.035);
        let along_y = closing_along_y(along_x);
        let k = Cell::sim().intrinsics();
        let camera = Isometry3::from_parts(
            nalgebra::Translation3::new(0.5, 0.0, 1.0),
            nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
        );
        let top_depth = 1.0 - 0.07;
        let mut depth = kinematics::camera::DepthImage::empty(k.width, k.height);
        for v in 0..k.height {
            let y = (f64::from(v) + 0.5 - k.cy) / k.fy * top_depth;
            if y.abs() > 0.03 {
                for u in 0..k.width {
                    depth.data[(v * k.width + u) as usize] = top_depth as f32;
                }
            }
        }
        let (arms, start) = sim_arms();
        let quality = BetweenFingers::default();
        let arm = arms.planning(start, &quality);
        let found = |view: Option<View>| {
            let plan = GraspPlan {
                view,
                ..box_plan(
                    &[far_neighbour()],
                    vec![scored(along_y, 0.9), scored(along_x, 0.65)],
                )
            };
            match first_pick(&plan, target, &arm) {
                Candidate::Found(_, _, _, grasp) => grasp,
                other => panic!("both grasps are reachable and clear: {other:?}"),
            }
        };
        assert_eq!(found(None), along_y);
        assert_eq!(found(Some(View::new(&depth, &k, &camera))), along_x);
    }

    #[test]
    fn a_pinch_of_the_top_or_edge_is_put_off_for_the_deeper_grasps_a_removal_frees() {
        // As in the operator drill: a 4 × 4 cm box 7 cm tall between three 5 cm boxes 5 mm
        // away, on −x and ±y; nothing on +x.
        let target = LabelImage::object_label(0);
        let neighbours = [
            (
                LabelImage::object_label(1),
                [0.435, -0.03, 0.0],
                [0.475, 0.03, 0.05],
            ),
            (
                LabelImage::object_label(2),
                [0.485, -0.055, 0.0],
                [0.515, -0.025, 0.05],
            ),
            (
                LabelImage::object_label(3),
                [0.485, 0.025, 0.0],
                [0.515, 0.055, 0.05],
            ),
        ];
        let (deep, pinch) = (from_above(0.035), from_above(0.012));
        let plan = box_plan(&neighbours, vec![scored(deep, 0.8), scored(pinch, 0.5)]);
        let (arms, start) = sim_arms();
        let quality = BetweenFingers::default();
        let arm = arms.planning(start, &quality);
        // `weak` (scored `score`) is the grasp found, and put off for the −x box, which
        // blocks the deep grasp: the blockers.
        let put_off = |plan: &GraspPlan, weak: Grasp, score: f64| {
            let found = first_pick(plan, target, &arm);
            let Candidate::Found(s, _, _, chosen) = found else {
                panic!("the weak grasp is reachable and clear: {found:?}");
            };
            assert_eq!((s, chosen), (score, weak));
            let blockers = deeper_blockers(plan, target, &chosen, score, &arm)
                .unwrap()
                .expect("the −x box blocks the deep grasp");
            assert_eq!(blockers[0].label, LabelImage::object_label(1));
            blockers
        };
        // The deep grasp's fingers run into the −x box; the pinch of the top clears it.
        let blockers = put_off(&plan, pinch, 0.5);
        assert!(blockers[0].alpha > 0.0 && blockers[1..].iter().all(|b| b.alpha == 0.0));
        // A grasp that reaches the target's middle is taken as it is.
        assert!(
            deeper_blockers(&plan, target, &deep, 0.8, &arm)
                .unwrap()
                .is_none()
        );
        // Tilted 27° from over the target's open +x side, as the drill's cascade chose after
        // a look: its fingertips reach the middle, but the −x pad reaches over the −x box
        // to meet the target's top edge with its tip alone. The −x box is removed first.
        let r = nalgebra::Matrix3::new(
            -0.860, -0.275, -0.429, //
            -0.378, 0.910, 0.174, //
            0.342, 0.311, -0.886,
        );
        let tilted = Grasp {
            pose: Isometry3::from_parts(
                nalgebra::Translation3::new(0.5497, 0.0075, 0.1555),
                nalgebra::UnitQuaternion::from_matrix(&r),
            ),
            width: 0.08,
        };
        let points = &plan.clouds.object;
        assert!(quality.reaches_middle(&tilted, &GatePoints::new(points)));
        assert!(!quality.grips_with_both_pads(&tilted, points));
        let plan = GraspPlan {
            ranked: vec![scored(deep, 0.8), scored(tilted, 0.55)],
            ..plan
        };
        put_off(&plan, tilted, 0.55);
    }

    #[test]
    fn the_ik_solves_within_the_motions_limits() {
        // With Franka's raw limits the IK offered configurations in a joint's last
        // millimetre (q7 = 2.8973 rad) that the motion planner, 1 mrad inside, then refused.
        let model = PandaModel::load_default().unwrap();
        let arms = ArmModels::new(&model, &Cell::sim()).unwrap();
        assert_eq!(arms.ik.limits(), &arms.limits.joint);
        assert_ne!(arms.limits.joint, model.limits);
    }

    #[test]
    fn the_lift_clears_the_tallest_other_object_within_its_bounds() {
        let target = LabelImage::object_label(0);
        let other = LabelImage::object_label(1);
        let table = LabelImage::TABLE;
        // A 12 cm neighbour: the held object's bottom rises 5 cm above it; the target's own
        // height and the table's points do not count.
        let reach = Cell::sim().motion;
        let lift = lift_height(
            &clouds(&[(0.12, other), (0.25, target), (0.6, table)]),
            target,
            &reach,
        );
        assert!((lift - 0.17).abs() < 1e-6, "{lift}");
        // Nothing else on the table, or only low things: the shortest lift.
        assert_eq!(
            lift_height(&clouds(&[(0.2, target)]), target, &reach),
            reach.min_lift
        );
        assert_eq!(
            lift_height(&clouds(&[(0.02, other)]), target, &reach),
            reach.min_lift
        );
        // A tall bottle: no higher than the drop zone.
        assert_eq!(
            lift_height(&clouds(&[(0.4, other)]), target, &reach),
            reach.max_lift
        );
    }
}
