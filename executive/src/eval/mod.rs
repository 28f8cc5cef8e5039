//! `clutch eval`: grasp planners measured on held-out seeded clutter scenes — success,
//! coverage and the area under the success–coverage curve — with a CSV and a chart.
//!
//! Held-out split: evaluation scenes use seeds from [`EVAL_SEED_BASE`] up; training data
//! (`clutch dataset`) uses seeds below it, so no evaluated object is ever trained on.

pub mod chart;
pub mod metrics;

use kinematics::camera::{Intrinsics, LabelImage};
use kinematics::gripper::Gripper;
use kinematics::{CameraMount, IkConfig, IkSolver, PandaModel};
use metrics::{Evaluated, TargetResult};
use nalgebra::Point3;
use planner::grasp::pipeline::{GraspPlanConfig, Method, Observation, plan_grasps};
use sim::camera::noise::DepthNoise;
use sim::camera::observation::observation_configuration;
use sim::camera::render::RenderScene;
use sim::grasps::label::{LabelConfig, label_object_cached};
use sim::grasps::physics::{TrialConfig, TrialOutcome};
use sim::grasps::sampler::SamplerConfig;
use sim::grasps::scene_labels::{label_in_scene, trial_in_scene};
use sim::scene::generate::{GenerateConfig, generate};

use crate::cli::CliError;

/// First seed of evaluation scenes; training scenes use lower seeds.
pub const EVAL_SEED_BASE: u64 = 1_000_000;

/// What to evaluate.
#[derive(Debug, Clone)]
pub struct EvalConfig {
    /// Number of scenes.
    pub scenes: usize,
    /// Objects per scene.
    pub objects: usize,
    /// Methods to compare.
    pub methods: Vec<Method>,
    /// Offset of the scene seeds (within the held-out range).
    pub seed: u64,
    /// Antipodal contact pairs per object for the ground truth.
    pub truth_pairs: usize,
}

/// The ground-truth labelling used for coverage.
fn truth_config(pairs: usize) -> LabelConfig {
    LabelConfig {
        sampler: SamplerConfig {
            contact_pairs: pairs,
            approaches: 4,
            ..SamplerConfig::default()
        },
        hard_negative_tries: 0,
        ..LabelConfig::default()
    }
}

/// One scene's results: its index, then per method its targets' results.
type SceneResults = (usize, Vec<Vec<TargetResult>>);

/// Per method, the results of every target of every scene, in order.
pub type EvalResults = Vec<(Method, Vec<TargetResult>)>;

/// Evaluates one scene: every object is a target once.
fn eval_scene(
    index: usize,
    config: &EvalConfig,
    model: &PandaModel,
    gripper: &Gripper,
) -> Result<Vec<Vec<TargetResult>>, CliError> {
    let seed = EVAL_SEED_BASE + config.seed * 100_000 + index as u64;
    let scene = generate(&GenerateConfig::new(seed, config.objects))?;
    let ik = IkSolver::new(model.clone(), model.limits, IkConfig::default())?;
    let intrinsics = Intrinsics::d415();
    let mount = CameraMount::default();
    let q = observation_configuration(&ik, &mount, &intrinsics, &scene.table)?;
    let camera = mount.camera_pose(&model.hand_pose(&q));
    let mut frame = RenderScene::new(&scene)?.render(&intrinsics, &camera);
    DepthNoise::default().apply(&mut frame.depth, seed);
    let observation = Observation {
        depth: &frame.depth,
        labels: &frame.labels,
        intrinsics: &intrinsics,
        camera,
    };
    let trial = TrialConfig::default();
    let truth_cfg = truth_config(config.truth_pairs);
    let mut per_method: Vec<Vec<TargetResult>> = vec![Vec::new(); config.methods.len()];
    for i in 0..scene.objects.len() {
        let label = LabelImage::object_label(i);
        if !frame.labels.data.contains(&label) {
            continue;
        }
        let o = &scene.objects[i];
        let truth = label_object_cached(
            &o.mesh,
            &scene.base,
            o.mass,
            o.friction,
            gripper,
            &truth_cfg,
            |_, _| {},
        )?;
        let ground_truth: Vec<Point3<f64>> = label_in_scene(&scene, i, &truth, gripper)?
            .iter()
            .filter(|g| g.is_free_positive())
            .map(|g| Point3::from(g.grasp.pose.translation.vector))
            .collect();
        for (m, method) in config.methods.iter().enumerate() {
            let mut plan_cfg = GraspPlanConfig::default();
            plan_cfg.sampler.seed = seed;
            let plan = match plan_grasps(&observation, label, *method, gripper, &plan_cfg) {
                Ok(p) => p,
                Err(_) => {
                    per_method[m].push(TargetResult {
                        proposals: Vec::new(),
                        ground_truth: ground_truth.clone(),
                    });
                    continue;
                }
            };
            let mut proposals = Vec::new();
            for s in plan.ranked.iter().filter(|s| s.score > 0.0) {
                let outcome = trial_in_scene(&scene, i, &s.grasp, gripper, &trial)?;
                proposals.push(Evaluated {
                    score: s.score,
                    success: outcome == TrialOutcome::Success,
                    position: Point3::from(s.grasp.pose.translation.vector),
                });
            }
            per_method[m].push(TargetResult {
                proposals,
                ground_truth: ground_truth.clone(),
            });
        }
    }
    Ok(per_method)
}

/// Runs the evaluation on every core, calling `progress(done, total)` per scene.
pub fn evaluate(
    config: &EvalConfig,
    model: &PandaModel,
    gripper: &Gripper,
    mut progress: impl FnMut(usize, usize) + Send,
) -> Result<EvalResults, CliError> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(config.scenes.max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let done = std::sync::Mutex::new((0usize, &mut progress));
    let results: Vec<Result<Vec<SceneResults>, String>> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if i >= config.scenes {
                            return Ok(mine);
                        }
                        let r = eval_scene(i, config, model, gripper)
                            .map_err(|e| format!("scene {i}: {e}"))?;
                        mine.push((i, r));
                        let mut d = done.lock().unwrap_or_else(|e| e.into_inner());
                        d.0 += 1;
                        let n = d.0;
                        (d.1)(n, config.scenes);
                    }
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().unwrap_or_else(|_| Err("a worker panicked".into())))
            .collect()
    });
    let mut scenes: Vec<SceneResults> = Vec::new();
    for r in results {
        scenes.extend(r?);
    }
    scenes.sort_by_key(|(i, _)| *i);
    Ok(config
        .methods
        .iter()
        .enumerate()
        .map(|(m, method)| {
            (
                *method,
                scenes.iter().flat_map(|(_, r)| r[m].clone()).collect(),
            )
        })
        .collect())
}
