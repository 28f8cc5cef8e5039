//! Straight Cartesian segments and the pick motion: on the line, inside Franka's rules.

use kinematics::franka_rules::StreamChecker;
use kinematics::pose::pose_error;
use kinematics::{IkConfig, IkSolver, JointVector, PandaModel};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use planner::PlannerError;
use planner::motion::pick::{PickRequest, plan_pick, plan_retreat};
use planner::motion::{CartesianPath, LineSampling, Motion, MotionLimits, SegmentKind};

const READY: JointVector = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

fn solver() -> IkSolver {
    let model = PandaModel::load_default().unwrap();
    let limits = MotionLimits::default().joint;
    IkSolver::new(model, limits, IkConfig::default()).unwrap()
}

/// A grasp from above, 0.5 m in front of the robot's base and 0.2 m over it.
fn top_down_grasp() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(0.5, 0.0, 0.2),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    )
}

fn assert_passes_checker(motion: &Motion, limits: &MotionLimits) {
    let samples: Vec<JointVector> = motion.stream().map(|s| s.q).collect();
    if let Err(v) = StreamChecker::check_stream(limits.joint, *motion.start(), &samples) {
        panic!("breaks Franka's rules: {v}");
    }
}

/// Largest distance (m) and rotation (rad) of the grasp frame from the segment's line over
/// the 1 kHz samples of segment `index` of `motion`.
fn deviation_from_line(
    ik: &IkSolver,
    motion: &Motion,
    index: usize,
    a: &Isometry3<f64>,
    b: &Isometry3<f64>,
) -> (f64, f64) {
    let t0 = motion.segment_starts()[index];
    let t1 = t0 + motion.segments()[index].duration();
    let dir = (b.translation.vector - a.translation.vector).normalize();
    let (mut worst_d, mut worst_r) = (0.0f64, 0.0f64);
    let mut t = t0;
    while t <= t1 {
        let pose = ik.model().grasp_pose(&motion.sample(t).q);
        let rel = pose.translation.vector - a.translation.vector;
        let off_line = (rel - dir * rel.dot(&dir)).norm();
        worst_d = worst_d.max(off_line);
        // Orientation is constant along these lines.
        worst_r = worst_r.max(pose.rotation.angle_to(&a.rotation));
        t += 1e-3;
    }
    (worst_d, worst_r)
}

#[test]
fn pick_segments_stay_on_their_lines_and_pass_the_checker() {
    let ik = solver();
    let limits = MotionLimits::default();
    let sampling = LineSampling::default();
    // A top-down grasp in front of the robot, and a tilted one to the side.
    let grasps = [
        top_down_grasp(),
        Isometry3::from_parts(
            Translation3::new(0.45, -0.25, 0.25),
            UnitQuaternion::from_euler_angles(2.6, 0.3, -0.8),
        ),
    ];
    for grasp in grasps {
        let request = PickRequest::new(READY, grasp);
        let pick = plan_pick(&ik, &limits, &sampling, &request).unwrap();
        let m = &pick.motion;
        assert_eq!(m.segments().len(), 3);
        assert_eq!(m.segments()[1].kind, SegmentKind::Approach);
        assert_passes_checker(m, &limits);
        let (d, r) = deviation_from_line(&ik, m, 1, &request.pregrasp(), &grasp);
        assert!(
            d <= 1e-3 && r <= 0.5f64.to_radians(),
            "approach off the line by {d} m, {r} rad"
        );
        let (d, r) = deviation_from_line(&ik, m, 2, &grasp, &request.lifted());
        assert!(
            d <= 1e-3 && r <= 0.5f64.to_radians(),
            "lift off the line by {d} m, {r} rad"
        );
        eprintln!("approach+lift deviation ≤ {d:.2e} m");
        // The motion ends at the lifted pose.
        let (dp, dr) = pose_error(&ik.model().grasp_pose(m.goal()), &request.lifted());
        assert!(dp < 1e-5 && dr < 1e-4);
        // A retreat from the grasp also follows its line.
        let retreat = plan_retreat(&ik, &limits, &sampling, &pick.grasp, 0.12, 0.08).unwrap();
        let mut back = Motion::new(pick.grasp);
        back.push(retreat).unwrap();
        assert_passes_checker(&back, &limits);
        let end = grasp * Translation3::new(0.0, 0.0, -0.12);
        let (d, _) = deviation_from_line(&ik, &back, 0, &grasp, &end);
        assert!(d <= 1e-3);
    }
}

#[test]
fn cartesian_speed_is_respected() {
    let ik = solver();
    let limits = MotionLimits::new(kinematics::SafetyScale::default(), 0.05).unwrap();
    let start = READY;
    let a = ik.model().grasp_pose(&start);
    let b = Translation3::new(0.0, 0.0, -0.1) * a;
    let path =
        CartesianPath::plan(&ik, &start, &b, &limits, &LineSampling::default(), "lower").unwrap();
    // 10 cm at no more than 5 cm/s takes at least 2 s.
    assert!(path.duration() >= 2.0, "{}", path.duration());
}

#[test]
fn unreachable_lines_are_errors() {
    let ik = solver();
    let limits = MotionLimits::default();
    let a = ik.model().grasp_pose(&READY);
    // 1 m further out: the line leaves the workspace part way.
    let far = Translation3::new(1.0, 0.0, 0.0) * a;
    match CartesianPath::plan(
        &ik,
        &READY,
        &far,
        &limits,
        &LineSampling::default(),
        "reach",
    ) {
        Err(PlannerError::CartesianPath { percent, .. }) => {
            assert!(percent > 0.0 && percent < 100.0)
        }
        other => panic!("expected a Cartesian path error, got {other:?}"),
    }
    // A zero-length line.
    assert!(
        CartesianPath::plan(&ik, &READY, &a, &limits, &LineSampling::default(), "none").is_err()
    );
    // Approach distances outside the valid range.
    let mut req = PickRequest::new(READY, a);
    req.approach_distance = -0.1;
    assert!(matches!(
        plan_pick(&ik, &limits, &LineSampling::default(), &req),
        Err(PlannerError::InvalidInput { .. })
    ));
}

#[test]
fn a_motion_stopped_part_way_goes_on_from_where_the_arm_came_to_rest() {
    let ik = solver();
    let limits = MotionLimits::default();
    let sampling = LineSampling::default();
    let grasp = top_down_grasp();
    let request = PickRequest::new(READY, grasp);
    let m = plan_pick(&ik, &limits, &sampling, &request).unwrap().motion;
    let starts = m.segment_starts().to_vec();
    // Stopped in the transit, in the middle of the approach, and at the end.
    for (t, kinds) in [
        (
            starts[1] * 0.5,
            vec![
                SegmentKind::Transit,
                SegmentKind::Approach,
                SegmentKind::Lift,
            ],
        ),
        (
            starts[1] + 0.5 * m.segments()[1].duration(),
            vec![SegmentKind::Approach, SegmentKind::Lift],
        ),
        (m.duration() + 0.01, vec![]),
    ] {
        // Where the arm came to rest after braking: a little beyond the last setpoint.
        let s = m.sample(t);
        let q: JointVector = std::array::from_fn(|j| s.q[j] + 0.01 * s.dq[j]);
        let rest = m.resumed(t, &q, &ik, &limits, &sampling).unwrap();
        let got: Vec<SegmentKind> = rest.segments().iter().map(|s| s.kind).collect();
        assert_eq!(got, kinds, "stopped at {t:.3} s");
        assert_eq!(rest.start(), &q);
        assert_eq!(rest.goal(), m.goal());
        assert_passes_checker(&rest, &limits);
        if kinds.first() == Some(&SegmentKind::Approach) {
            // The approach goes on along its line to the grasp.
            let (d, r) = deviation_from_line(&ik, &rest, 0, &request.pregrasp(), &grasp);
            assert!(
                d <= 1e-3 && r <= 0.5f64.to_radians(),
                "off the line {d} m {r} rad"
            );
            let (dp, _) = pose_error(&ik.model().grasp_pose(rest.segments()[0].goal()), &grasp);
            assert!(dp < 1e-5, "approach ends {dp} m from the grasp");
        }
    }
}

#[test]
fn a_motion_from_another_configuration_of_its_start_pose_replans_every_segment_that_no_longer_joins()
 {
    let ik = solver();
    let limits = MotionLimits::default();
    let sampling = LineSampling::default();
    let grasp = top_down_grasp();
    let request = PickRequest::new(READY, grasp);
    let pick = plan_pick(&ik, &limits, &sampling, &request).unwrap().motion;
    // The approach and the lift, from the pre-grasp, as the executive sends them after the
    // transit; and the arm holding the pre-grasp pose in another configuration (its last
    // joint turned 0.1 rad, the others following), as a resumed straight line may leave it.
    let mut m = Motion::new(pick.segments()[1].sample(0.0).q);
    for s in &pick.segments()[1..] {
        m.push(s.clone()).unwrap();
    }
    let pregrasp = ik.model().grasp_pose(m.start());
    let q = *ik
        .solve_q7(&pregrasp, m.start()[6] + 0.1, m.start()[0])
        .as_slice()
        .iter()
        .min_by(|a, b| {
            let d = |x: &JointVector| kinematics::ik::distance(x, m.start());
            d(a).total_cmp(&d(b))
        })
        .expect("another configuration of the pre-grasp");
    assert!(pose_error(&ik.model().grasp_pose(&q), &pregrasp).0 < 1e-6);
    let rest = m.resumed(0.0, &q, &ik, &limits, &sampling).unwrap();
    let kinds: Vec<SegmentKind> = rest.segments().iter().map(|s| s.kind).collect();
    assert_eq!(kinds, vec![SegmentKind::Approach, SegmentKind::Lift]);
    assert_eq!(rest.start(), &q);
    // The approach reaches the grasp in another configuration than planned, so the lift
    // could not have been kept as it was: it is planned again from where the approach ends.
    let approach_end = rest.segments()[0].goal();
    assert!(kinematics::ik::distance(approach_end, m.segments()[0].goal()) > 1e-3);
    assert!(pose_error(&ik.model().grasp_pose(approach_end), &grasp).0 < 1e-5);
    let (dp, dr) = pose_error(
        &ik.model().grasp_pose(rest.goal()),
        &ik.model().grasp_pose(m.goal()),
    );
    assert!(
        dp < 1e-5 && dr < 1e-4,
        "the lift ends {dp} m, {dr} rad from the planned pose"
    );
    assert_passes_checker(&rest, &limits);
}

#[test]
fn a_hovering_transit_comes_down_onto_the_pregrasp_from_above() {
    let ik = solver();
    let limits = MotionLimits::default();
    let sampling = LineSampling::default();
    // A tilted grasp low beside the robot, its pre-grasp 10 cm back along the approach.
    let grasp = Isometry3::from_parts(
        Translation3::new(0.45, -0.25, 0.12),
        UnitQuaternion::from_euler_angles(2.6, 0.3, -0.8),
    );
    let direct = PickRequest::new(READY, grasp);
    let hovering = PickRequest {
        hover: Some(0.2),
        ..direct
    };
    let above = hovering.hovering().unwrap();
    assert!((above.translation.z - direct.pregrasp().translation.z - 0.2).abs() < 1e-12);
    let a = plan_pick(&ik, &limits, &sampling, &direct).unwrap();
    let b = plan_pick(&ik, &limits, &sampling, &hovering).unwrap();
    assert_passes_checker(&b.motion, &limits);
    // Both end the transit at a pre-grasp configuration of the same pose.
    let (dp, dr) = pose_error(&ik.model().grasp_pose(&b.pregrasp), &direct.pregrasp());
    assert!(dp < 1e-5 && dr < 1e-4, "{dp} {dr}");
    // The hovering transit passes within a millimetre of the raised pose; the direct one
    // does not come near it.
    let nearest = |m: &Motion| {
        let end = m.segment_starts()[1];
        (0..=1000)
            .map(|k| m.sample(end * k as f64 / 1000.0).q)
            .map(|q| pose_error(&ik.model().grasp_pose(&q), &above).0)
            .fold(f64::INFINITY, f64::min)
    };
    assert!(nearest(&b.motion) < 1e-3, "{}", nearest(&b.motion));
    assert!(nearest(&a.motion) > 0.05, "{}", nearest(&a.motion));
    // A hover height outside the valid range is refused.
    let bad = PickRequest {
        hover: Some(2.0),
        ..direct
    };
    assert!(matches!(
        plan_pick(&ik, &limits, &sampling, &bad),
        Err(PlannerError::InvalidInput { .. })
    ));
}
