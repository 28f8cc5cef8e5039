//! Ground-truth positives of an object still succeed where it stands in a scene, unless the
//! scene is in the way.

use kinematics::PandaModel;
use kinematics::gripper::Gripper;
use sim::grasps::label::{LabelConfig, label_object};
use sim::grasps::physics::{TrialConfig, TrialOutcome};
use sim::grasps::sampler::SamplerConfig;
use sim::grasps::scene_labels::{label_in_scene, trial_in_scene};
use sim::scene::generate::{GenerateConfig, generate};

#[test]
fn isolated_positives_hold_up_in_the_scene() {
    let gripper = Gripper::load(&PandaModel::load_default().unwrap()).unwrap();
    let scene = generate(&GenerateConfig::new(7, 6)).unwrap();
    let config = LabelConfig {
        sampler: SamplerConfig {
            contact_pairs: 8,
            approaches: 4,
            ..Default::default()
        },
        hard_negative_tries: 0,
        ..Default::default()
    };
    let (mut tried, mut held) = (0, 0);
    for i in 0..scene.objects.len() {
        let o = &scene.objects[i];
        let labels = label_object(
            &o.mesh,
            &scene.base,
            o.mass,
            o.friction,
            &gripper,
            &config,
            |_, _| {},
        )
        .unwrap();
        let placed = label_in_scene(&scene, i, &labels, &gripper).unwrap();
        for g in placed.iter().filter(|g| g.is_free_positive()) {
            tried += 1;
            let r = trial_in_scene(&scene, i, &g.grasp, &gripper, &TrialConfig::default()).unwrap();
            if r == TrialOutcome::Success {
                held += 1;
            } else {
                eprintln!("object {i}: {r:?}");
            }
        }
    }
    eprintln!("{held}/{tried} free positives succeed in the scene");
    assert!(tried > 0 && held as f64 >= 0.8 * tried as f64);
}
