//! Forward kinematics against Franka's published check and against the `k` crate.

use kinematics::{Link, PandaModel};
use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const Q_CHECK: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

#[test]
fn franka_fk_check_to_ten_microns() {
    let model = PandaModel::load_default().unwrap();
    let poses = model.link_poses(&Q_CHECK, 0.0);
    let hand = poses.get(Link::Hand).translation.vector;
    let target = poses.get(Link::GraspTarget).translation.vector;
    assert!(
        (hand - Vector3::new(0.30702, 0.0, 0.59027)).norm() < 1e-5,
        "hand at {hand:?}"
    );
    assert!(
        (target - Vector3::new(0.30702, 0.0, 0.48527)).norm() < 1e-5,
        "grasp target at {target:?}"
    );
    // Orientation ≈ (x, y, z, w) = (1, 0.0002, 0, 0): the hand points straight down.
    let q = poses.get(Link::Hand).rotation;
    assert!((q.i.abs() - 1.0).abs() < 1e-3, "hand quaternion {q:?}");
    // The grasp frame shares the hand's origin and approach axis.
    let grasp = poses.grasp();
    assert!((grasp.translation.vector - hand).norm() < 1e-12);
    let approach = grasp.rotation * Vector3::z();
    assert!((approach - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-3);
    // Fingers close along the grasp frame's x: the left finger moves along +x as it opens.
    let open = model.link_poses(&Q_CHECK, 0.08);
    let travel = open.get(Link::LeftFinger).translation.vector
        - poses.get(Link::LeftFinger).translation.vector;
    let x = grasp.rotation * Vector3::x();
    assert!(
        (travel - 0.04 * x).norm() < 1e-9,
        "finger travel {travel:?} vs grasp x {x:?}"
    );
}

#[test]
fn fk_agrees_with_the_k_crate() {
    let model = PandaModel::load_default().unwrap();
    let chain = k::Chain::<f64>::from_urdf_file(kinematics::model::default_urdf_path()).unwrap();
    let hand = chain
        .find("panda_hand_joint")
        .expect("hand joint in k's chain");
    let arm = k::SerialChain::from_end(hand);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let limits = model.limits;
    for _ in 0..200 {
        let q: [f64; 7] =
            std::array::from_fn(|j| rng.random_range(limits.q_min[j]..limits.q_max[j]));
        arm.set_joint_positions_clamped(&q);
        let theirs = arm.end_transform();
        let ours = model.hand_pose(&q);
        let dt = (ours.translation.vector
            - Vector3::new(
                theirs.translation.x,
                theirs.translation.y,
                theirs.translation.z,
            ))
        .norm();
        assert!(dt < 1e-9, "position differs by {dt} at {q:?}");
        let qt = theirs.rotation;
        let dot = ours
            .rotation
            .coords
            .dot(&nalgebra::Vector4::new(qt.i, qt.j, qt.k, qt.w));
        assert!(dot.abs() > 1.0 - 1e-12, "rotation differs at {q:?}");
    }
}

#[test]
fn jacobian_matches_finite_differences() {
    let model = PandaModel::load_default().unwrap();
    let q = [0.3, -0.5, 0.2, -2.0, 0.4, 1.8, -0.6];
    let (pose, jac) = model.grasp_jacobian(&q);
    let h = 1e-6;
    for j in 0..7 {
        let mut qp = q;
        qp[j] += h;
        let p2 = model.grasp_pose(&qp);
        let dv = (p2.translation.vector - pose.translation.vector) / h;
        let dw = (p2.rotation * pose.rotation.inverse()).scaled_axis() / h;
        let col = jac.column(j);
        assert!(
            (dv - col.fixed_rows::<3>(0)).norm() < 1e-5,
            "linear column {j}"
        );
        assert!(
            (dw - col.fixed_rows::<3>(3)).norm() < 1e-5,
            "angular column {j}"
        );
    }
}
