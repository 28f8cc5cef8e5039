//! `clutch eval`: grasp planners measured on held-out seeded clutter scenes — success,
//! coverage and the area under the success–coverage curve — with a CSV and a chart.
//!
//! Held-out split: evaluation scenes use seeds from [`EVAL_SEED_BASE`] up; training data
//! (`clutch dataset`) uses seeds below it, so no evaluated object is ever trained on; and
//! whole families ([`Family::HELD_OUT`]) never enter training, so the evaluation reports
//! shapes of families the networks saw and of families they never did side by side. Each
//! target's first choice is the executive's ([`first_pick`]), tried in the scene; every other
//! scored grasp too, unless [`EvalConfig::every_grasp`] is off.

pub mod chart;
pub mod metrics;

use kinematics::PandaModel;
use kinematics::camera::LabelImage;
use kinematics::cell::Cell;
use kinematics::observation::cell_observation;
use metrics::{Choice, Evaluated, TargetResult};
use nalgebra::Point3;
use planner::PlannerError;
use planner::grasp::learned::{Models, default_models_dir};
use planner::grasp::pipeline::{GraspPlanConfig, LearnedConfig, Method, Observation, plan_grasps};
use sim::camera::noise::DepthNoise;
use sim::camera::render::RenderScene;
use sim::grasps::label::{LabelConfig, label_scene_object};
use sim::grasps::physics::TrialConfig;
use sim::grasps::sampler::SamplerConfig;
use sim::grasps::scene_labels::{label_in_scene, trial_in_scene};
use sim::objects::Family;
use sim::scene::generate::{GenerateConfig, Layout, generate};

use crate::LabError;
use executive::pick_motion::{ArmModels, Candidate, MIN_SCORE, first_pick};

/// First seed of evaluation scenes; training scenes use lower seeds.
pub const EVAL_SEED_BASE: u64 = 1_000_000;

/// What to evaluate.
#[derive(Debug, Clone)]
pub struct EvalConfig {
    /// Number of scenes.
    pub scenes: usize,
    /// Objects per scene.
    pub objects: usize,
    /// The families the scenes' objects are drawn from.
    pub families: Vec<Family>,
    /// How the objects are arranged.
    pub layout: Layout,
    /// Methods to compare.
    pub methods: Vec<Method>,
    /// Offset of the scene seeds (within the held-out range).
    pub seed: u64,
    /// Antipodal contact pairs per object for the ground truth.
    pub truth_pairs: usize,
    /// The learned cascade's settings (its thresholds).
    pub learned: LearnedConfig,
    /// The cell: its camera sees the scenes, its table carries them, its arm plans.
    pub cell: Cell,
    /// Whether every scored grasp is tried in physics (success, coverage, AUC, the ranking's
    /// ROC area), or only each target's first choice: those trials take about nine tenths
    /// of an evaluation's time once the objects' ground truth is cached.
    pub every_grasp: bool,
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

/// Per method, the results of every target of every scene, in order.
pub type EvalResults = Vec<(Method, Vec<TargetResult>)>;

/// Evaluates one scene: every object is a target once.
fn eval_scene(
    index: usize,
    config: &EvalConfig,
    model: &PandaModel,
    arms: &ArmModels,
    models: &Models,
) -> Result<Vec<Vec<TargetResult>>, LabError> {
    let gripper = &arms.gripper;
    let seed = EVAL_SEED_BASE + config.seed * 100_000 + index as u64;
    let scene = generate(&GenerateConfig {
        families: config.families.clone(),
        layout: config.layout,
        table: config.cell.table().unwrap_or_default(),
        ..GenerateConfig::new(seed, config.objects)
    })?;
    let intrinsics = config.cell.intrinsics();
    let (observe_q, camera) = cell_observation(model, &config.cell, &scene.table)?;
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
        let shape = scene.objects[i].mesh.kind();
        let held_out = scene.objects[i]
            .mesh
            .family()
            .is_some_and(Family::is_held_out);
        let label = LabelImage::object_label(i);
        if !frame.labels.data.contains(&label) {
            continue;
        }
        let truth = label_scene_object(&scene, i, gripper, &truth_cfg)?;
        let ground_truth: Vec<Point3<f64>> = label_in_scene(&scene, i, &truth, gripper)?
            .iter()
            .filter(|g| g.is_free_positive())
            .map(|g| Point3::from(g.grasp.pose.translation.vector))
            .collect();
        for (m, method) in config.methods.iter().enumerate() {
            let mut plan_cfg = GraspPlanConfig {
                learned: config.learned,
                ..GraspPlanConfig::default()
            };
            plan_cfg.sampler.seed = seed;
            let plan = match plan_grasps(&observation, label, *method, gripper, &plan_cfg, models) {
                Ok(p) => p,
                // A network that fails is the evaluation's failure, not the target's.
                Err(e @ PlannerError::Model { .. }) => return Err(e.into()),
                Err(_) => {
                    per_method[m].push(TargetResult {
                        proposals: Vec::new(),
                        ground_truth: ground_truth.clone(),
                        shape,
                        held_out,
                        choice: Choice::NoGrasp,
                    });
                    continue;
                }
            };
            let mut proposals = Vec::new();
            let tried = if config.every_grasp {
                &plan.ranked[..]
            } else {
                &[]
            };
            for s in tried.iter().filter(|s| s.score > 0.0) {
                let outcome = trial_in_scene(&scene, i, &s.grasp, gripper, &trial)?;
                proposals.push(Evaluated {
                    score: s.score,
                    outcome,
                    position: Point3::from(s.grasp.pose.translation.vector),
                });
            }
            let scored = plan.ranked.iter().any(|s| s.score >= MIN_SCORE);
            let choice =
                match first_pick(&plan, label, &arms.planning(observe_q, &plan_cfg.quality)) {
                    Candidate::Found(_, _, _, grasp) => {
                        Choice::Tried(trial_in_scene(&scene, i, &grasp, gripper, &trial)?)
                    }
                    Candidate::Colliding(_) => Choice::Colliding,
                    Candidate::Unreachable if scored => Choice::Unreachable,
                    Candidate::Unreachable | Candidate::NoScene(_) => Choice::NoGrasp,
                };
            per_method[m].push(TargetResult {
                proposals,
                ground_truth: ground_truth.clone(),
                shape,
                held_out,
                choice,
            });
        }
    }
    Ok(per_method)
}

/// Runs the evaluation on every core, calling `progress(done, total)` per scene.
pub fn evaluate(
    config: &EvalConfig,
    model: &PandaModel,
    progress: impl FnMut(usize, usize) + Send,
) -> Result<EvalResults, LabError> {
    let models = Method::load_models(&config.methods, &default_models_dir())?;
    let arms = ArmModels::new(model, &config.cell).map_err(|e| format!("the arm's models: {e}"))?;
    let scenes = crate::parallel::map_indexed(
        config.scenes,
        |i| eval_scene(i, config, model, &arms, &models),
        progress,
    )?;
    Ok(config
        .methods
        .iter()
        .enumerate()
        .map(|(m, method)| (*method, scenes.iter().flat_map(|r| r[m].clone()).collect()))
        .collect())
}
