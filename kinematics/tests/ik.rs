//! Inverse kinematics: round trips over random configurations, and bad input.

use kinematics::pose::pose_error;
use kinematics::{IkConfig, IkSolver, KinematicsError, PandaModel, Q7Choice};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn solver(config: IkConfig) -> IkSolver {
    let model = PandaModel::load_default().unwrap();
    let limits = model.limits;
    IkSolver::new(model, limits, config).unwrap()
}

/// A fixed seed that is none of the sampled configurations: the usual ready pose.
const SEED: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

#[test]
fn round_trip_ten_thousand_random_configurations() {
    let ik = solver(IkConfig::default());
    let limits = *ik.limits();
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let n = 10_000;
    let mut ok = 0;
    let mut numerical = 0;
    for _ in 0..n {
        let q: [f64; 7] =
            std::array::from_fn(|j| rng.random_range(limits.q_min[j]..limits.q_max[j]));
        let target = ik.model().grasp_pose(&q);
        match ik.solve(&target, &SEED) {
            Ok(solutions) => {
                for s in &solutions {
                    assert!(
                        limits.contains(&s.q),
                        "solution outside the limits: {:?}",
                        s.q
                    );
                    let (dp, dr) = pose_error(&ik.model().grasp_pose(&s.q), &target);
                    assert!(dp <= 1e-5 && dr <= 1e-4, "solution error {dp} m {dr} rad");
                }
                for w in solutions.windows(2) {
                    assert!(w[0].distance_to_seed <= w[1].distance_to_seed, "not ranked");
                }
                if solutions[0].method == kinematics::IkMethod::Numerical {
                    numerical += 1;
                }
                ok += 1;
            }
            Err(e) => eprintln!("failed at {q:?}: {e}"),
        }
    }
    let rate = ok as f64 / n as f64;
    eprintln!(
        "solved {ok}/{n} ({:.2}%), {numerical} by the numerical fallback",
        rate * 100.0
    );
    assert!(rate >= 0.995, "solve rate {rate}");
}

#[test]
fn closed_form_recovers_the_true_configuration() {
    let ik = solver(IkConfig::default());
    let limits = *ik.limits();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut found = 0;
    let n = 2_000;
    for _ in 0..n {
        let q: [f64; 7] =
            std::array::from_fn(|j| rng.random_range(limits.q_min[j]..limits.q_max[j]));
        let target = ik.model().grasp_pose(&q);
        let sols = ik.solve_q7(&target, q[6], q[0]);
        if sols
            .as_slice()
            .iter()
            .any(|s| kinematics::ik::distance(s, &q) < 1e-6)
        {
            found += 1;
        }
        for s in sols.as_slice() {
            let (dp, dr) = pose_error(&ik.model().grasp_pose(s), &target);
            assert!(dp < 1e-6 && dr < 1e-6);
        }
    }
    // Only configurations at the singular shoulder or wrist (measure zero) may be missed.
    assert_eq!(found, n, "closed form missed the true configuration");
}

#[test]
fn fixed_and_near_seed_q7_choices() {
    let q = [0.2, 0.3, -0.4, -1.9, 0.5, 1.7, 0.3];
    let fixed = solver(IkConfig {
        q7: Q7Choice::Fixed(0.3),
        ..IkConfig::default()
    });
    let target = fixed.model().grasp_pose(&q);
    let sols = fixed.solve(&target, &SEED).unwrap();
    assert!(sols.iter().all(|s| (s.q[6] - 0.3).abs() < 1e-12));
    assert!(
        sols.iter()
            .any(|s| kinematics::ik::distance(&s.q, &q) < 1e-6)
    );

    let near = solver(IkConfig {
        q7: Q7Choice::NearSeed { step: 0.05 },
        ..IkConfig::default()
    });
    let best = near.solve_nearest(&target, &q).unwrap();
    assert!(
        kinematics::ik::distance(&best.q, &q) < 1e-6,
        "nearest to a seed equal to the truth is the truth"
    );
}

#[test]
fn refinement_reaches_tolerance_from_a_nearby_start() {
    let ik = solver(IkConfig::default());
    let q = [0.5, 0.2, -0.3, -2.1, 0.4, 2.0, -0.4];
    let target = ik.model().grasp_pose(&q);
    let start = q.map(|v| v + 0.05);
    let r = kinematics::ik::refine::refine(
        ik.model(),
        ik.limits(),
        &Default::default(),
        &target,
        &start,
    );
    assert!(r.position_error < 1e-5 && r.rotation_error < 1e-4, "{r:?}");
}

#[test]
fn bad_input_gives_typed_errors() {
    let ik = solver(IkConfig::default());
    let pose = kinematics::pose::pose_from_xyz_quat;
    // NaN in the pose.
    assert!(matches!(
        pose(&[0.4, f64::NAN, 0.3, 1.0, 0.0, 0.0, 0.0]),
        Err(KinematicsError::NonFinite { .. })
    ));
    // A NaN that sneaks into an isometry built by hand.
    let mut bad = ik.model().grasp_pose(&SEED);
    bad.translation.vector.x = f64::NAN;
    assert!(matches!(
        ik.solve(&bad, &SEED),
        Err(KinematicsError::NonFinite { .. })
    ));
    // A quaternion of norm 2.
    assert!(matches!(
        pose(&[0.4, 0.0, 0.3, 2.0, 0.0, 0.0, 0.0]),
        Err(KinematicsError::NonUnitQuaternion { .. })
    ));
    // A pose 2 m away.
    let far = pose(&[2.0, 0.0, 0.3, 1.0, 0.0, 0.0, 0.0]).unwrap();
    let err = ik.solve(&far, &SEED).unwrap_err();
    assert!(matches!(err, KinematicsError::Unreachable { .. }), "{err}");
    assert!(err.to_string().contains("reaches"), "{err}");
    // A seed outside the limits and one with the wrong length.
    let ok = ik.model().grasp_pose(&SEED);
    let mut outside = SEED;
    outside[3] = 0.5;
    assert!(matches!(
        ik.solve(&ok, &outside),
        Err(KinematicsError::OutsideLimits { joint: 4, .. })
    ));
    assert!(matches!(
        ik.solve(&ok, &SEED[..6]),
        Err(KinematicsError::JointCount {
            expected: 7,
            got: 6
        })
    ));
    // Forward kinematics of bad joint vectors.
    let model = ik.model();
    assert!(matches!(
        model.checked_link_poses(&[0.0; 8], 0.0),
        Err(KinematicsError::JointCount {
            expected: 7,
            got: 8
        })
    ));
    assert!(matches!(
        model.checked_link_poses(&[0.0, 0.0, 0.0, -1.0, 0.0, 5.0, 0.0], 0.0),
        Err(KinematicsError::OutsideLimits { joint: 6, .. })
    ));
    assert!(matches!(
        model.checked_link_poses(&SEED, 0.2),
        Err(KinematicsError::OpeningOutOfRange { .. })
    ));
    // A chosen q7 outside its range.
    let fixed = solver(IkConfig {
        q7: Q7Choice::Fixed(3.5),
        ..IkConfig::default()
    });
    assert!(matches!(
        fixed.solve(&ok, &SEED),
        Err(KinematicsError::OutsideLimits { joint: 7, .. })
    ));
}
