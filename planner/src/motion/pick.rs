//! The motions of a pick: transit to the pre-grasp, straight approach along the gripper's
//! +z, straight lift along world +z; and the straight retreat along the gripper's −z.

use kinematics::{IkSolver, JointVector};
use nalgebra::{Isometry3, Translation3, Vector3};

use super::cartesian::{CartesianPath, LineSampling};
use super::joint::JointTrajectory;
use super::limits::MotionLimits;
use super::{Motion, Segment, SegmentKind, SegmentPath};
use crate::error::{PlannerError, Result};

/// What a pick motion must do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PickRequest {
    /// Where the arm is now, at rest.
    pub start: JointVector,
    /// The grasp-frame pose to close the hand at.
    pub grasp: Isometry3<f64>,
    /// Gripper opening on the way in (m).
    pub opening: f64,
    /// Length of the approach along the gripper's +z (m); the pre-grasp is this far back.
    pub approach_distance: f64,
    /// Height of the lift along world +z (m).
    pub lift_height: f64,
    /// When set, the transit passes through the pre-grasp raised this far along world +z
    /// (m) without stopping: the hand comes down onto the pre-grasp from above instead of
    /// sweeping across the clutter beside it.
    pub hover: Option<f64>,
}

impl PickRequest {
    /// The defaults: fully open hand, 10 cm approach, 10 cm lift.
    pub fn new(start: JointVector, grasp: Isometry3<f64>) -> Self {
        Self {
            start,
            grasp,
            opening: 0.08,
            approach_distance: 0.10,
            lift_height: 0.10,
            hover: None,
        }
    }

    /// The pre-grasp pose: the grasp moved back along its own −z.
    pub fn pregrasp(&self) -> Isometry3<f64> {
        self.grasp * Translation3::new(0.0, 0.0, -self.approach_distance)
    }

    /// The pose after the lift: the grasp moved up along world +z.
    pub fn lifted(&self) -> Isometry3<f64> {
        Translation3::from(Vector3::z() * self.lift_height) * self.grasp
    }

    /// The pose the transit passes through on its way down to the pre-grasp, if any.
    pub fn hovering(&self) -> Option<Isometry3<f64>> {
        self.hover
            .map(|h| Translation3::from(Vector3::z() * h) * self.pregrasp())
    }
}

/// A planned pick and its key configurations.
#[derive(Debug, Clone)]
pub struct PickMotion {
    /// Transit, approach and lift, in that order.
    pub motion: Motion,
    /// Configuration at the pre-grasp.
    pub pregrasp: JointVector,
    /// Configuration at the grasp.
    pub grasp: JointVector,
    /// Configuration after the lift.
    pub lifted: JointVector,
}

/// How many pre-grasp IK solutions are tried, nearest to the start first.
const PREGRASP_CANDIDATES: usize = 8;

/// How many feasible candidates are compared before the fastest is taken.
const FEASIBLE_COMPARED: usize = 3;

/// Plans transit → approach → lift. Pre-grasp IK solutions are tried nearest to the start
/// first; of the first few from which the straight segments can be followed, the one with
/// the shortest motion wins (a pre-grasp near a singularity makes the lines slow).
pub fn plan_pick(
    ik: &IkSolver,
    limits: &MotionLimits,
    sampling: &LineSampling,
    request: &PickRequest,
) -> Result<PickMotion> {
    let lengths = [
        ("approach distance", Some(request.approach_distance)),
        ("lift height", Some(request.lift_height)),
        ("hover height", request.hover),
    ];
    for (what, v) in lengths.iter().filter_map(|(w, v)| Some((*w, (*v)?))) {
        if !(v.is_finite() && (0.005..=0.5).contains(&v)) {
            return Err(PlannerError::InvalidInput {
                what: what.into(),
                reason: format!("{v} m must lie in [0.005, 0.5]"),
            });
        }
    }
    ik.model().check_opening(request.opening)?;
    let candidates = ik.solve(&request.pregrasp(), &request.start)?;
    let mut last_error = None;
    let mut best: Option<PickMotion> = None;
    let mut feasible = 0;
    for candidate in candidates.iter().take(PREGRASP_CANDIDATES) {
        match plan_from_pregrasp(ik, limits, sampling, request, &candidate.q) {
            Ok(pick) => {
                feasible += 1;
                if best
                    .as_ref()
                    .is_none_or(|b| pick.motion.duration() < b.motion.duration())
                {
                    best = Some(pick);
                }
                if feasible == FEASIBLE_COMPARED {
                    break;
                }
            }
            Err(e) => last_error = Some(e),
        }
    }
    best.ok_or_else(|| last_error.expect("solve returns at least one candidate"))
}

fn plan_from_pregrasp(
    ik: &IkSolver,
    limits: &MotionLimits,
    sampling: &LineSampling,
    request: &PickRequest,
    pregrasp: &JointVector,
) -> Result<PickMotion> {
    let transit = match request.hovering() {
        Some(pose) => {
            let above = ik
                .solve(&pose, pregrasp)?
                .first()
                .map(|s| s.q)
                .ok_or_else(|| PlannerError::InvalidInput {
                    what: "hover".into(),
                    reason: "no configuration reaches the pose above the pre-grasp".into(),
                })?;
            JointTrajectory::plan_through(&[request.start, above, *pregrasp], limits)?
        }
        None => JointTrajectory::plan(&request.start, pregrasp, limits)?,
    };
    let approach =
        CartesianPath::knots(ik, pregrasp, &request.grasp, limits, sampling, "approach")?;
    let grasp = *approach.goal();
    // The lift starts where the approach's IK ends: its IK and timing on a second thread
    // beside the approach's timing. The approach's error comes first, as planned in turn.
    let (approach, lift) = std::thread::scope(|scope| {
        let lift = scope.spawn(|| {
            CartesianPath::knots(ik, &grasp, &request.lifted(), limits, sampling, "lift")?.timed()
        });
        (approach.timed(), lift.join())
    });
    let lift = lift.map_err(|_| PlannerError::CartesianPath {
        segment: "lift".into(),
        percent: 0.0,
        reason: "its planning thread panicked".into(),
    });
    let approach = approach?;
    let lift = lift??;
    let lifted = *lift.goal();
    let mut motion = Motion::new(request.start);
    motion.push(Segment {
        kind: SegmentKind::Transit,
        opening: request.opening,
        path: SegmentPath::Joint(transit),
    })?;
    motion.push(Segment {
        kind: SegmentKind::Approach,
        opening: request.opening,
        path: SegmentPath::Cartesian(approach),
    })?;
    motion.push(Segment {
        kind: SegmentKind::Lift,
        opening: request.opening,
        path: SegmentPath::Cartesian(lift),
    })?;
    Ok(PickMotion {
        motion,
        pregrasp: *pregrasp,
        grasp,
        lifted,
    })
}

/// A straight retreat of `distance` (m) along the gripper's −z from configuration `from`.
pub fn plan_retreat(
    ik: &IkSolver,
    limits: &MotionLimits,
    sampling: &LineSampling,
    from: &JointVector,
    distance: f64,
    opening: f64,
) -> Result<Segment> {
    let start = ik.model().grasp_pose(from);
    let end = start * Translation3::new(0.0, 0.0, -distance);
    let path = CartesianPath::plan(ik, from, &end, limits, sampling, "retreat")?;
    Ok(Segment {
        kind: SegmentKind::Retreat,
        opening,
        path: SegmentPath::Cartesian(path),
    })
}
