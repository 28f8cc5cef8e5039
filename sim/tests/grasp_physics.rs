//! Grasp trials in physics: what must succeed and what must fail.

use std::sync::OnceLock;

use kinematics::PandaModel;
use kinematics::gripper::{Grasp, Gripper};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use sim::grasps::physics::{PhysicalObject, Support, TrialConfig, TrialOutcome, run_trial};
use sim::objects::MeshSpec;

fn gripper() -> &'static Gripper {
    static G: OnceLock<Gripper> = OnceLock::new();
    G.get_or_init(|| Gripper::load(&PandaModel::load_default().unwrap()).unwrap())
}

/// A box of `size` whose centre floats at (0, 0, 0.3), and its pose.
fn floating_box(size: [f64; 3]) -> (PhysicalObject, Isometry3<f64>) {
    let pose = Isometry3::translation(0.0, 0.0, 0.3 - 0.5 * size[2]);
    let spec = MeshSpec::Box { size };
    let object = PhysicalObject::of(&spec, std::path::Path::new("."), 0.15, 0.8).unwrap();
    (object, pose)
}

/// A top-down grasp closing along world x with its TCP at `tcp`.
fn top_down(tcp: Vector3<f64>, width: f64) -> Grasp {
    let rotation = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let pose = Isometry3::from_parts(Translation3::from(tcp), rotation)
        * Translation3::new(0.0, 0.0, -0.105);
    Grasp { pose, width }
}

#[test]
fn a_centred_grasp_across_a_five_centimetre_box_succeeds() {
    let (object, pose) = floating_box([0.05, 0.05, 0.05]);
    let grasp = top_down(Vector3::new(0.0, 0.0, 0.3), 0.08);
    let t = std::time::Instant::now();
    let outcome = run_trial(
        &object,
        &pose,
        gripper(),
        &grasp,
        &TrialConfig::default(),
        &Support::Floating,
    );
    eprintln!("trial took {:?}", t.elapsed());
    assert_eq!(outcome, TrialOutcome::Success);
}

#[test]
fn off_centre_wide_and_penetrating_grasps_fail() {
    let config = TrialConfig::default();
    let (object, pose) = floating_box([0.05, 0.05, 0.05]);
    // 4 cm off along the pads' width: the fingers close beside the box.
    let off = top_down(Vector3::new(0.0, 0.04, 0.3), 0.08);
    assert_eq!(
        run_trial(&object, &pose, gripper(), &off, &config, &Support::Floating),
        TrialOutcome::Missed
    );
    // Across a 10 cm side: the open hand cannot straddle it.
    let (wide, wide_pose) = floating_box([0.10, 0.05, 0.05]);
    let across = top_down(Vector3::new(0.0, 0.0, 0.3), 0.08);
    assert_ne!(
        run_trial(
            &wide,
            &wide_pose,
            gripper(),
            &across,
            &config,
            &Support::Floating
        ),
        TrialOutcome::Success
    );
    // Opened only 3 cm around a 5 cm box: the fingers start inside it.
    let inside = top_down(Vector3::new(0.0, 0.0, 0.3), 0.03);
    assert_eq!(
        run_trial(
            &object,
            &pose,
            gripper(),
            &inside,
            &config,
            &Support::Floating
        ),
        TrialOutcome::Colliding
    );
}

#[test]
fn thin_walls_are_pinched_with_the_whole_force() {
    // A 6 mm plate and a mug's 5 mm wall, 150 g each, pinched from above 1 cm below the
    // top (the mug 2.5 cm): the fingers press with 20 N however thin the wall, and the stiff contacts keep
    // them from sinking through it (they fell through at rapier's default softness, or
    // pressed a 6 mm wall with 6 N).
    let config = TrialConfig::default();
    let (plate, pose) = floating_box([0.08, 0.006, 0.1]);
    let pinch = top_down(Vector3::new(0.0, 0.0, 0.34), 0.026);
    let pinch = Grasp {
        pose: pinch.pose
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
        ..pinch
    };
    assert_eq!(
        run_trial(
            &plate,
            &pose,
            gripper(),
            &pinch,
            &config,
            &Support::Floating
        ),
        TrialOutcome::Success
    );
    let mug = MeshSpec::Mug {
        radius: 0.04,
        height: 0.1,
        thickness: 0.005,
    };
    let object = PhysicalObject::of(&mug, std::path::Path::new("."), 0.15, 0.8).unwrap();
    // The wall on the mug's −y side (the handle is on +x), the fingers closing along y.
    let rim = top_down(Vector3::new(0.0, -0.0375, 0.075), 0.025);
    let rim = Grasp {
        pose: rim.pose
            * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
        ..rim
    };
    assert_eq!(
        run_trial(
            &object,
            &Isometry3::identity(),
            gripper(),
            &rim,
            &config,
            &Support::Floating
        ),
        TrialOutcome::Success
    );
}
