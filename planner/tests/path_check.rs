//! Path collision checks of a pick motion against a table, clutter and the target.

use kinematics::collision::mesh::DecompositionParams;
use kinematics::collision::{ShapeObstacles, VoxelGrid};
use kinematics::{ArmCollision, IkConfig, IkSolver, JointVector, PandaModel};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d::shape::SharedShape;
use planner::PlannerError;
use planner::motion::path_check::{PathChecker, SceneObstacles};
use planner::motion::pick::{PickMotion, PickRequest, plan_pick};
use planner::motion::{LineSampling, MotionLimits};

const READY: JointVector = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// Points on a 5 mm lattice filling the box centred at `c` with half-extents `h`.
fn box_points(c: Vector3<f64>, h: Vector3<f64>) -> Vec<Point3<f64>> {
    let n = |k: usize| ((2.0 * h[k]) / 0.005).round() as usize;
    let mut pts = Vec::new();
    for i in 0..=n(0) {
        for j in 0..=n(1) {
            for k in 0..=n(2) {
                let o = Vector3::new(i as f64, j as f64, k as f64) * 0.005 - h;
                pts.push(Point3::from(c + o));
            }
        }
    }
    pts
}

fn grid(points: &[Point3<f64>]) -> VoxelGrid {
    VoxelGrid::from_points(points, 0.01).unwrap()
}

fn table() -> ShapeObstacles {
    let mut t = ShapeObstacles::new();
    t.push(
        Isometry3::translation(0.5, 0.0, -0.02),
        SharedShape::cuboid(0.4, 0.6, 0.02),
    );
    t
}

struct Setup {
    model: PandaModel,
    arm: ArmCollision,
    pick: PickMotion,
    /// Where the fingertips close.
    tcp: Vector3<f64>,
}

fn setup() -> Setup {
    let model = PandaModel::load_default().unwrap();
    let arm = ArmCollision::load(&model, &DecompositionParams::default()).unwrap();
    let limits = MotionLimits::default();
    let ik = IkSolver::new(model.clone(), limits.joint, IkConfig::default()).unwrap();
    // Top-down grasp whose fingertips close 6 cm above the table.
    let grasp = Isometry3::from_parts(
        Translation3::new(0.5, 0.0, 0.165),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    );
    let pick = plan_pick(
        &ik,
        &limits,
        &LineSampling::default(),
        &PickRequest::new(READY, grasp),
    )
    .unwrap();
    let tcp = (grasp * Translation3::new(0.0, 0.0, 0.105))
        .translation
        .vector;
    Setup {
        model,
        arm,
        pick,
        tcp,
    }
}

#[test]
fn a_clear_table_with_the_target_between_the_fingers_passes() {
    let s = setup();
    let checker = PathChecker::new(&s.model, &s.arm);
    // A 3 cm cube standing on the table under the fingertips.
    let target = box_points(Vector3::new(s.tcp.x, s.tcp.y, 0.03), Vector3::repeat(0.015));
    let far_clutter = box_points(Vector3::new(0.5, 0.4, 0.03), Vector3::repeat(0.03));
    let scene = SceneObstacles {
        table: table(),
        clutter: grid(&far_clutter),
        target: Some(grid(&target)),
        held: None,
    };
    checker.check(&s.pick.motion, &scene).unwrap();
}

#[test]
fn the_fingers_may_touch_the_target_but_not_clutter() {
    let s = setup();
    let checker = PathChecker::new(&s.model, &s.arm);
    // A target wider than the open hand along the closing axis: the fingers brush it.
    let wide = box_points(
        Vector3::new(s.tcp.x, s.tcp.y, 0.04),
        Vector3::new(0.06, 0.06, 0.04),
    );
    let as_target = SceneObstacles {
        table: table(),
        clutter: grid(&box_points(
            Vector3::new(0.5, 0.4, 0.03),
            Vector3::repeat(0.03),
        )),
        target: Some(grid(&wide)),
        held: None,
    };
    checker.check(&s.pick.motion, &as_target).unwrap();
    let as_clutter = SceneObstacles {
        table: table(),
        clutter: grid(&wide),
        target: None,
        held: None,
    };
    match checker.check(&s.pick.motion, &as_clutter) {
        Err(PlannerError::Collision { segment, what, .. }) => {
            assert_eq!(segment, "approach");
            assert!(what.contains("finger"), "{what}");
        }
        other => panic!("expected a collision, got {other:?}"),
    }
}

#[test]
fn clutter_in_the_approach_corridor_is_a_collision() {
    let s = setup();
    let checker = PathChecker::new(&s.model, &s.arm);
    // A box hanging where the hand passes 5 cm before the grasp.
    let blocker = box_points(
        Vector3::new(s.tcp.x, s.tcp.y, 0.26),
        Vector3::new(0.02, 0.08, 0.01),
    );
    let scene = SceneObstacles {
        table: table(),
        clutter: grid(&blocker),
        target: None,
        held: None,
    };
    let err = checker.check(&s.pick.motion, &scene).unwrap_err();
    assert!(matches!(err, PlannerError::Collision { .. }), "{err}");
    // A table too high for the fingertips.
    let mut high = ShapeObstacles::new();
    high.push(
        Isometry3::translation(0.5, 0.0, 0.05),
        SharedShape::cuboid(0.4, 0.6, 0.02),
    );
    let scene = SceneObstacles {
        table: high,
        clutter: grid(&[]),
        target: None,
        held: None,
    };
    match checker.check(&s.pick.motion, &scene).unwrap_err() {
        PlannerError::Collision { what, .. } => assert!(what.contains("the table"), "{what}"),
        other => panic!("{other}"),
    }
}

/// The observed scene: the same pick passes with the target's points touching the fingers and
/// fails once those points are labelled as another object, or sit under the table's plane.
#[test]
fn an_observed_cloud_is_swept_with_its_target_allowed_between_the_fingers() {
    use kinematics::camera::LabelImage;
    use perception::cloud::LabeledCloud;
    use perception::plane::Plane;

    let s = setup();
    let checker = PathChecker::new(&s.model, &s.arm);
    // Wider than the open hand: the fingers brush it on the way in.
    let cube = box_points(
        Vector3::new(s.tcp.x, s.tcp.y, 0.04),
        Vector3::new(0.06, 0.06, 0.04),
    );
    let cloud = |label: u16| LabeledCloud {
        points: cube.iter().map(|p| p.cast::<f32>()).collect(),
        labels: vec![label; cube.len()],
    };
    let target = LabelImage::object_label(0);
    let table = Plane {
        normal: nalgebra::Vector3::z(),
        d: 0.0,
    };
    let as_target = SceneObstacles::observed(&cloud(target), &table, target, 0.01).unwrap();
    checker.check(&s.pick.motion, &as_target).unwrap();
    let as_other = SceneObstacles::observed(&cloud(target + 1), &table, target, 0.01).unwrap();
    let e = checker.check(&s.pick.motion, &as_other).unwrap_err();
    assert!(e.to_string().contains("the clutter"), "{e}");
    let raised = Plane {
        normal: nalgebra::Vector3::z(),
        d: 0.1,
    };
    let e = checker
        .check(
            &s.pick.motion,
            &SceneObstacles::observed(&cloud(target), &raised, target, 0.01).unwrap(),
        )
        .unwrap_err();
    assert!(e.to_string().contains("the table"), "{e}");
}

/// The pick followed by a straight carry along +y at the lift's height: the arm passes over
/// a low wall across the way, the object hanging from the fingers does not.
#[test]
fn the_held_object_is_swept_along_the_carry() {
    use planner::motion::{CartesianPath, Segment, SegmentKind, SegmentPath};

    let s = setup();
    let checker = PathChecker::new(&s.model, &s.arm);
    let limits = MotionLimits::default();
    let ik = IkSolver::new(s.model.clone(), limits.joint, IkConfig::default()).unwrap();
    let lifted = s.model.grasp_pose(&s.pick.lifted);
    let across = Translation3::new(0.0, 0.2, 0.0) * lifted;
    let path = CartesianPath::plan(
        &ik,
        &s.pick.lifted,
        &across,
        &limits,
        &LineSampling::default(),
        "carry",
    )
    .unwrap();
    let mut motion = s.pick.motion.clone();
    motion
        .push(Segment {
            kind: SegmentKind::Carry,
            opening: 0.03,
            path: SegmentPath::Cartesian(path),
        })
        .unwrap();
    // An 8 cm tall block held by its top, hanging below the fingertips; the lift raises its
    // bottom to 10 cm.
    let cube = box_points(
        Vector3::new(s.tcp.x, s.tcp.y, 0.04),
        Vector3::new(0.015, 0.015, 0.04),
    );
    let held = parry3d::shape::ConvexPolyhedron::from_convex_hull(&cube);
    // A wall across the carry 10 cm on, its top 12 cm up: under the fingers, above the
    // block's bottom.
    let wall = |top: f64| {
        grid(&box_points(
            Vector3::new(s.tcp.x, s.tcp.y + 0.1, 0.5 * top),
            Vector3::new(0.1, 0.01, 0.5 * top),
        ))
    };
    let scene = |top: f64, held: Option<parry3d::shape::ConvexPolyhedron>| SceneObstacles {
        table: table(),
        clutter: wall(top),
        target: Some(grid(&cube)),
        held,
    };
    checker.check(&motion, &scene(0.12, None)).unwrap();
    match checker
        .check(&motion, &scene(0.12, held.clone()))
        .unwrap_err()
    {
        PlannerError::Collision { segment, what, .. } => {
            assert_eq!(segment, "carry");
            assert_eq!(what, "the held object touches the clutter");
        }
        other => panic!("{other}"),
    }
    // A wall lower than the held object's bottom is passed; the rest of the motion alone is
    // checked from where the carry starts.
    checker.check(&motion, &scene(0.08, held.clone())).unwrap();
    let start = s.pick.motion.duration();
    assert!(
        checker
            .check_from(&motion, &scene(0.12, held), start)
            .is_err()
    );
}

/// The carries to a drop zone beside the table end there, hand down, and return to look;
/// from a lift that ends below the drop zone the second rises straight up first.
#[test]
fn carries_end_at_the_drop_zone_and_return_to_look() {
    use planner::motion::SegmentKind;
    use planner::motion::carry::{CarryRequest, plan_carries};

    let s = setup();
    let limits = MotionLimits::default();
    let ik = IkSolver::new(s.model.clone(), limits.joint, IkConfig::default()).unwrap();
    let drop = Isometry3::from_parts(
        Translation3::new(0.4, 0.55, 0.4),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    );
    let request = CarryRequest {
        lifted: s.pick.lifted,
        drop,
        look: READY,
        holding: 0.03,
        opening: 0.08,
    };
    let carries = plan_carries(&ik, &limits, &LineSampling::default(), &request).unwrap();
    assert_eq!(
        carries.len(),
        2,
        "the lift ends at 0.265 m, below the drop zone"
    );
    for carry in &carries {
        let kinds: Vec<SegmentKind> = carry.iter().map(|c| c.kind).collect();
        assert_eq!(kinds.last(), Some(&SegmentKind::Return));
        assert!(
            kinds[..kinds.len() - 1]
                .iter()
                .all(|k| *k == SegmentKind::Carry)
        );
        let at_drop = s.model.grasp_pose(carry[carry.len() - 2].goal());
        assert!((at_drop.translation.vector - drop.translation.vector).norm() < 1e-3);
        // Pointing down, turned about z in some way.
        assert!((at_drop.rotation * Vector3::z()).z < -0.999);
        let back = carry.last().unwrap().goal();
        assert!(back.iter().zip(&READY).all(|(a, b)| (a - b).abs() < 1e-9));
    }
    let raised = s.model.grasp_pose(carries[1][0].goal());
    let lifted = s.model.grasp_pose(&s.pick.lifted);
    assert!((raised.translation.z - 0.4).abs() < 1e-3);
    assert!((raised.translation.vector.xy() - lifted.translation.vector.xy()).norm() < 1e-3);
}

/// Every carry planned from lifts over the table, in every candidate, streams within
/// Franka's rules (no velocity, acceleration or jerk jump at a segment's ends).
#[test]
fn carries_from_across_the_table_stream_within_frankas_rules() {
    use kinematics::FRANKA_LIMITS;
    use kinematics::franka_rules::StreamChecker;
    use planner::motion::Motion;
    use planner::motion::carry::{CarryRequest, plan_carries};

    let model = PandaModel::load_default().unwrap();
    let limits = MotionLimits::default();
    let ik = IkSolver::new(model.clone(), limits.joint, IkConfig::default()).unwrap();
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let drop = Isometry3::from_parts(Translation3::new(0.4, 0.55, 0.4), down);
    let mut checked = 0;
    for x in [0.4, 0.55, 0.7] {
        for y in [-0.25, 0.0, 0.25] {
            for yaw in [0.0, 1.0, 2.0] {
                let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw);
                let lifted = Isometry3::from_parts(Translation3::new(x, y, 0.25), turn * down);
                let q = ik.solve_nearest(&lifted, &READY).unwrap().q;
                let request = CarryRequest {
                    lifted: q,
                    drop,
                    look: READY,
                    holding: 0.04,
                    opening: 0.08,
                };
                for carry in plan_carries(&ik, &limits, &LineSampling::default(), &request).unwrap()
                {
                    let mut motion = Motion::new(q);
                    for segment in carry {
                        motion.push(segment).unwrap();
                    }
                    let stream: Vec<JointVector> = motion.stream().map(|s| s.q).collect();
                    if let Err(v) = StreamChecker::check_stream(FRANKA_LIMITS, q, &stream) {
                        panic!("carry from ({x}, {y}) turned {yaw} rad: {v}");
                    }
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 27, "{checked} carries checked");
}
