//! Ground-truth labelling: positives exist, negatives exist, and the positives survive an
//! independent re-check (physics repeated with perturbed friction and pose).

use std::sync::OnceLock;

use kinematics::PandaModel;
use kinematics::gripper::Gripper;
use nalgebra::Isometry3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim::grasps::label::{LabelConfig, Outcome, label_object, perturb};
use sim::grasps::physics::{PhysicalObject, Support, TrialConfig, TrialOutcome, run_trial};
use sim::grasps::sampler::SamplerConfig;
use sim::objects::MeshSpec;

fn gripper() -> &'static Gripper {
    static G: OnceLock<Gripper> = OnceLock::new();
    G.get_or_init(|| Gripper::load(&PandaModel::load_default().unwrap()).unwrap())
}

fn small_config(seed: u64) -> LabelConfig {
    LabelConfig {
        sampler: SamplerConfig {
            contact_pairs: 6,
            approaches: 4,
            ..SamplerConfig::default()
        },
        hard_negative_tries: 1,
        seed,
        ..LabelConfig::default()
    }
}

#[test]
fn labelled_positives_survive_perturbed_physics() {
    let objects = [
        MeshSpec::Box {
            size: [0.05, 0.06, 0.09],
        },
        MeshSpec::Cylinder {
            radius: 0.03,
            height: 0.1,
        },
        MeshSpec::Bottle {
            radius: 0.03,
            height: 0.18,
            neck_radius: 0.012,
            neck_height: 0.04,
        },
    ];
    let mut checked = 0;
    let mut agree = 0;
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    for (i, spec) in objects.iter().enumerate() {
        let t = std::time::Instant::now();
        let labels = label_object(
            spec,
            std::path::Path::new("."),
            0.15,
            0.8,
            gripper(),
            &small_config(i as u64),
            |_, _| {},
        )
        .unwrap();
        let n = labels.grasps.len();
        eprintln!(
            "{spec:?}: {n} grasps in {:?}: {} success, {} colliding, {} missed, {} dropped, {} hard negatives",
            t.elapsed(),
            labels.count(Outcome::Success),
            labels.count(Outcome::Colliding),
            labels.count(Outcome::Missed),
            labels.count(Outcome::Dropped),
            labels.grasps.iter().filter(|g| g.hard_negative).count()
        );
        assert!(
            labels.count(Outcome::Success) > 0,
            "no positive for {spec:?}"
        );
        assert!(
            labels.grasps.iter().any(|g| g.outcome != Outcome::Success),
            "no negative for {spec:?}"
        );
        // Independent check: the same grasp, friction 20 % lower, pose moved by up to 2 mm
        // and 2°, in a fresh simulation.
        let object = PhysicalObject::of(spec, std::path::Path::new("."), 0.15, 0.8 * 0.8).unwrap();
        let config = TrialConfig::default();
        for g in labels.positives() {
            let grasp = perturb(
                &g.in_world(&Isometry3::identity()),
                0.002,
                [0.035; 3],
                &mut rng,
            );
            checked += 1;
            if run_trial(
                &object,
                &Isometry3::identity(),
                gripper(),
                &grasp,
                &config,
                &Support::Floating,
            ) == TrialOutcome::Success
            {
                agree += 1;
            }
        }
    }
    let rate = agree as f64 / checked as f64;
    eprintln!(
        "independent re-check agrees on {agree}/{checked} positives ({:.1}%)",
        100.0 * rate
    );
    assert!(rate >= 0.9, "agreement {rate}");
}
