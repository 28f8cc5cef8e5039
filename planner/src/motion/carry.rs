//! The carry: from the lift's end to the drop zone with the object in hand, and the return
//! to the observation pose with the hand empty. Each candidate is a list of segments to
//! append to a pick motion; the path check sweeps them, the held object with them, through
//! the observed scene, and the first that clears it is the one.

use std::f64::consts::FRAC_PI_2;

use kinematics::{IkSolution, IkSolver, JointVector};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

use super::cartesian::{CartesianPath, LineSampling};
use super::joint::JointTrajectory;
use super::limits::MotionLimits;
use super::{Segment, SegmentKind, SegmentPath};
use crate::error::{PlannerError, Result};

/// Where a carry starts and ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CarryRequest {
    /// The configuration at the lift's end, object in hand.
    pub lifted: JointVector,
    /// The grasp-frame pose to open the hand at; any turn about world z of it will do.
    pub drop: Isometry3<f64>,
    /// Where the arm returns to, hand empty (the observation pose).
    pub look: JointVector,
    /// Opening of the hand while it holds the object (m).
    pub holding: f64,
    /// Opening of the hand on the way back (m).
    pub opening: f64,
}

/// The carries to try, in order: straight to the drop zone in joint space; and, when the
/// lift ended below the drop zone, first straight up to its height, then across. Each ends
/// with the return to look. A candidate whose IK or straight line fails is left out; none at
/// all is the last candidate's error.
pub fn plan_carries(
    ik: &IkSolver,
    limits: &MotionLimits,
    sampling: &LineSampling,
    request: &CarryRequest,
) -> Result<Vec<Vec<Segment>>> {
    let mut out = Vec::new();
    let mut last_error = None;
    let mut keep = |candidate: Result<Vec<Segment>>| match candidate {
        Ok(c) => out.push(c),
        Err(e) => last_error = Some(e),
    };
    keep(carry_across(
        ik,
        limits,
        request,
        &request.lifted,
        Vec::new(),
    ));
    let lifted = ik.model().grasp_pose(&request.lifted);
    let rise = request.drop.translation.z - lifted.translation.z;
    if rise > 0.01 {
        let up = Translation3::from(Vector3::z() * rise) * lifted;
        keep(
            CartesianPath::plan(ik, &request.lifted, &up, limits, sampling, "carry").and_then(
                |path| {
                    let raised = *path.goal();
                    let segment = Segment {
                        kind: SegmentKind::Carry,
                        opening: request.holding,
                        path: SegmentPath::Cartesian(path),
                    };
                    carry_across(ik, limits, request, &raised, vec![segment])
                },
            ),
        );
    }
    match (out.is_empty(), last_error) {
        (true, Some(e)) => Err(e),
        _ => Ok(out),
    }
}

/// `before`, then a joint move from `from` to the drop zone (the turn about z nearest
/// `from`) and the return to look.
fn carry_across(
    ik: &IkSolver,
    limits: &MotionLimits,
    request: &CarryRequest,
    from: &JointVector,
    mut before: Vec<Segment>,
) -> Result<Vec<Segment>> {
    let drop = nearest_drop(ik, &request.drop, from)?;
    before.push(Segment {
        kind: SegmentKind::Carry,
        opening: request.holding,
        path: SegmentPath::Joint(JointTrajectory::plan(from, &drop, limits)?),
    });
    before.push(Segment {
        kind: SegmentKind::Return,
        opening: request.opening,
        path: SegmentPath::Joint(JointTrajectory::plan(&drop, &request.look, limits)?),
    });
    Ok(before)
}

/// The configuration at `drop` turned about world z by a quarter turn k = 0…3, whichever is
/// nearest `from` in joint space: the hand need not face one way to let go of an object.
fn nearest_drop(ik: &IkSolver, drop: &Isometry3<f64>, from: &JointVector) -> Result<JointVector> {
    let mut best: Result<IkSolution> = Err(PlannerError::InvalidInput {
        what: "drop zone".into(),
        reason: "no turn of it tried".into(),
    });
    for k in 0..4 {
        let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), f64::from(k) * FRAC_PI_2);
        let pose = Isometry3::from_parts(drop.translation, turn * drop.rotation);
        match (ik.solve_nearest(&pose, from), &best) {
            (Ok(s), Ok(b)) if s.distance_to_seed >= b.distance_to_seed => {}
            (Ok(s), _) => best = Ok(s),
            (Err(e), Err(_)) => best = Err(e.into()),
            (Err(_), Ok(_)) => {}
        }
    }
    best.map(|s| s.q)
}
