//! The learned cascade's networks against their training side: the Rust mirror of the
//! centring and grouping gives the exporter's indices, every ONNX graph run through tract
//! gives the exporter's golden outputs within 1e-4, and a missing or damaged model is a
//! clear error that says how to regenerate it; a target with few grasps kept is sampled
//! again. Models: `$CLUTCH_MODELS` or `models/`.

use std::path::{Path, PathBuf};

use kinematics::PandaModel;
use kinematics::camera::LabelImage;
use kinematics::cell::Cell;
use kinematics::gripper::Gripper;
use kinematics::observation::cell_observation;
use nalgebra::Point3;
use planner::grasp::learned::cloud_input::centre_of;
use planner::grasp::learned::default_models_dir;
use planner::grasp::learned::grouping::group;
use planner::grasp::learned::manifest::Manifest;
use planner::grasp::learned::network::{Input, Network};
use planner::grasp::learned::{Models, Need};
use planner::grasp::pipeline::{GraspPlan, GraspPlanConfig, Method, Observation, plan_grasps};
use sim::npy;
use sim::scene::generate::{GenerateConfig, generate};

fn array(dir: &Path, name: &str) -> npy::Array {
    let path = dir.join(format!("{name}.npy"));
    npy::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn points(a: &npy::Array) -> Vec<Point3<f32>> {
    a.as_f32()
        .unwrap()
        .chunks_exact(3)
        .map(|p| Point3::new(p[0], p[1], p[2]))
        .collect()
}

fn indices(a: &npy::Array) -> Vec<usize> {
    a.as_i32().unwrap().iter().map(|&i| i as usize).collect()
}

#[test]
fn centring_and_grouping_match_the_exporter() {
    let dir = default_models_dir();
    let manifest = Manifest::load(&dir).unwrap();
    let gold = dir.join("golden/grouping");
    let object = points(&array(&gold, "object_points"));
    let scene = points(&array(&gold, "scene_points"));
    let centre = points(&array(&gold, "centre"))[0];
    assert!(
        (centre_of(&object) - centre).norm() < 1e-6,
        "centre {:?} vs the exporter's {centre:?}",
        centre_of(&object)
    );
    let specs = &manifest.config.groups;
    for (cloud, pts, spec) in [
        ("object", &object, specs.object),
        ("scene", &scene, specs.scene),
    ] {
        let centred: Vec<Point3<f32>> = pts.iter().map(|p| p - centre.coords).collect();
        let g = group(&centred, &spec);
        for (name, ours) in [
            ("ctr1", &g.ctr1),
            ("idx1", &g.idx1),
            ("ctr2", &g.ctr2),
            ("idx2", &g.idx2),
        ] {
            let theirs = indices(&array(&gold, &format!("{cloud}_{name}")));
            assert_eq!(ours, &theirs, "{cloud} {name} differs from the exporter's");
        }
    }
}

#[test]
fn every_graph_gives_the_exporters_outputs_through_tract() {
    let dir = default_models_dir();
    let manifest = Manifest::load(&dir).unwrap();
    let mut checked = 0;
    for (name, model) in &manifest.models {
        for graph in model.files.values() {
            let net = Network::load(&dir, graph).unwrap();
            let gold = dir
                .join("golden")
                .join(graph.file.trim_end_matches(".onnx"));
            let arrays: Vec<npy::Array> =
                graph.inputs.iter().map(|i| array(&gold, &i.name)).collect();
            let longs: Vec<Vec<i64>> = arrays
                .iter()
                .map(|a| {
                    a.as_i32()
                        .map(|v| v.into_iter().map(i64::from).collect())
                        .unwrap_or_default()
                })
                .collect();
            let floats: Vec<Vec<f32>> = arrays
                .iter()
                .map(|a| a.as_f32().unwrap_or_default())
                .collect();
            let inputs: Vec<Input<'_>> = arrays
                .iter()
                .enumerate()
                .map(|(k, a)| match a.dtype {
                    npy::Dtype::I32 => Input::I64(&a.shape, &longs[k]),
                    _ => Input::F32(&a.shape, &floats[k]),
                })
                .collect();
            let outputs = net.run(&inputs).unwrap();
            assert_eq!(outputs.len(), graph.outputs.len(), "{}", graph.file);
            for ((shape, got), spec) in outputs.iter().zip(&graph.outputs) {
                let want = array(&gold, &spec.name);
                assert_eq!(shape, &want.shape, "{} {}", graph.file, spec.name);
                let worst = got
                    .iter()
                    .zip(want.as_f32().unwrap())
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0f32, f32::max);
                assert!(
                    worst <= 1e-4,
                    "{name}: {} {} differs by {worst}",
                    graph.file,
                    spec.name
                );
            }
            checked += 1;
        }
    }
    assert!(checked >= 11, "only {checked} graphs in the manifest");
}

fn copy_models(to: &Path) {
    let from = default_models_dir();
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(&from).unwrap() {
        let path = entry.unwrap().path();
        if path.is_file() {
            std::fs::copy(&path, to.join(path.file_name().unwrap())).unwrap();
        }
    }
}

#[test]
fn a_missing_or_damaged_model_says_how_to_regenerate_it() {
    let tmp: PathBuf = std::env::temp_dir().join(format!("clutch-models-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    let err = Models::load(&tmp, &[Need::Sampler])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("manifest.json") && err.contains("training/run"),
        "{err}"
    );

    copy_models(&tmp);
    std::fs::remove_file(tmp.join("evaluator_head.onnx")).unwrap();
    let err = Models::load(&tmp, &[Need::Evaluator])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("evaluator_head.onnx") && err.contains("training/run"),
        "{err}"
    );

    let mut bytes = std::fs::read(tmp.join("collision_net_encoder.onnx")).unwrap();
    let last = bytes.len() - 1;
    bytes[last] ^= 0xff;
    std::fs::write(tmp.join("collision_net_encoder.onnx"), bytes).unwrap();
    let err = Models::load(&tmp, &[Need::CollisionNet])
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("sha256") && err.contains("training/run"),
        "{err}"
    );
    assert!(
        Models::load(&tmp, &[Need::Sampler]).is_ok(),
        "the untouched sampler still loads"
    );
    std::fs::remove_dir_all(&tmp).unwrap();
}

/// The cascade's plan for object 0 of a seeded scene, with `rounds` and `enough_kept`.
fn plan_with_rounds(rounds: usize, enough_kept: usize) -> GraspPlan {
    let scene = generate(&GenerateConfig::new(1_000_007, 4)).unwrap();
    let cell = Cell::sim();
    let model = PandaModel::load_default().unwrap();
    let (_, camera) = cell_observation(&model, &cell, &scene.table).unwrap();
    let intrinsics = cell.intrinsics();
    let frame = sim::camera::render::RenderScene::new(&scene)
        .unwrap()
        .render(&intrinsics, &camera);
    let observation = Observation {
        depth: &frame.depth,
        labels: &frame.labels,
        intrinsics: &intrinsics,
        camera,
    };
    let mut config = GraspPlanConfig::default();
    config.learned.rounds = rounds;
    config.learned.enough_kept = enough_kept;
    let models = Method::load_models(&[Method::Cascaded], &default_models_dir()).unwrap();
    plan_grasps(
        &observation,
        LabelImage::object_label(0),
        Method::Cascaded,
        &Gripper::load(&model).unwrap(),
        &config,
        &models,
    )
    .unwrap()
}

#[test]
fn a_target_with_few_grasps_kept_is_sampled_again() {
    let once = plan_with_rounds(1, 0);
    // The grasps the evaluator keeps that the collision scorer finds clear.
    let kept = |p: &GraspPlan| {
        let learned = GraspPlanConfig::default().learned;
        p.ranked
            .iter()
            .filter(|s| learned.keeps_clear(s.quality, s.collision))
            .count()
    };
    assert!(kept(&once) > 0, "the first round keeps some grasps");
    // Enough kept after the first round: no other round runs.
    let enough = plan_with_rounds(3, kept(&once));
    assert_eq!(enough.ranked.len(), once.ranked.len());
    // Never enough: every round runs, the first round's grasps among the rest.
    let thrice = plan_with_rounds(3, usize::MAX);
    let samples = GraspPlanConfig::default().learned.samples;
    assert!(thrice.ranked.len() >= once.ranked.len() + 2 * samples);
    assert!(kept(&thrice) > kept(&once), "later rounds keep more grasps");
    // One fewer than the first round kept: the second round runs.
    let twice = plan_with_rounds(3, kept(&once) + 1);
    assert!(twice.ranked.len() > once.ranked.len());
    assert!(
        once.ranked
            .iter()
            .all(|s| thrice.ranked.iter().any(|t| t.grasp == s.grasp)),
        "the first round is the same with more rounds after it"
    );
}
