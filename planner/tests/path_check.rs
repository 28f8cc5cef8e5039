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
    };
    checker.check(&s.pick.motion, &as_target).unwrap();
    let as_clutter = SceneObstacles {
        table: table(),
        clutter: grid(&wide),
        target: None,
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
