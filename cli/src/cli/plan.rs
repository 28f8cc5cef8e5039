//! `clutch plan`: observe a scene from the observation pose, perceive, and plan grasps for
//! one target; print the ranked grasps and the one the executive would choose
//! ([`first_pick`]: reachable with its pre-grasp, the pick motion swept through the
//! observed scene).

use std::path::PathBuf;

use clap::Args;
use kinematics::camera::LabelImage;
use kinematics::gripper::Grasp;
use planner::grasp::learned::default_models_dir;
use planner::grasp::pipeline::{GraspPlanConfig, Method, Observation, plan_grasps};
use serde::Serialize;
use sim::Scene;
use sim::camera::noise::DepthNoise;
use sim::camera::render::RenderScene;
use sim::grasps::physics::{TrialConfig, TrialOutcome};
use sim::grasps::scene_labels::trial_in_scene;

use super::common::{CliError, Setup};
use super::output::PoseOut;
use executive::pick_motion::{
    ArmModels, ArmPlanning, Candidate, Refusal, first_pick, path_blockers, refused_summary,
};

/// `clutch plan` arguments.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct PlanArgs {
    /// The scene file.
    #[arg(long)]
    scene: PathBuf,
    /// Id of the object to grasp.
    #[arg(long)]
    target: u32,
    #[arg(long, default_value = super::common::DEFAULT_METHOD, help = super::common::METHOD_HELP)]
    method: String,
    /// Arm configuration to observe from (default: the observation pose).
    #[arg(long, num_args = 1.., value_name = "Q")]
    q: Option<Vec<f64>>,
    /// Grasps to print (all are scored).
    #[arg(long, default_value_t = 10)]
    top: usize,
    /// Seed of the depth noise and the sampler.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Try the chosen grasp in physics and report the outcome.
    #[arg(long)]
    verify: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

impl PlanArgs {
    /// True when JSON output was asked for.
    pub fn json(&self) -> bool {
        self.json
    }
}

#[derive(Serialize)]
struct GraspOut {
    rank: usize,
    pose: PoseOut,
    width: f64,
    quality: f64,
    collision: f64,
    score: f64,
}

#[derive(Serialize)]
struct PlanOut {
    target: u32,
    method: &'static str,
    observed_points: usize,
    proposals: usize,
    grasps: Vec<GraspOut>,
    chosen: Option<GraspOut>,
    /// Why none was chosen.
    #[serde(skip_serializing_if = "Option::is_none")]
    unchosen: Option<String>,
    verified: Option<&'static str>,
}

/// Why the path check refused every reachable grasp, and the objects in the way (those
/// whose removal lets a refused motion through), as the executive would rank them.
fn in_the_way(
    scene: &Scene,
    plan: &planner::grasp::pipeline::GraspPlan,
    target: u16,
    refused: &[Refusal],
    arm: &ArmPlanning<'_>,
) -> String {
    let why = refused_summary(refused);
    match path_blockers(plan, target, refused, arm) {
        Ok(blockers) => {
            let ranked: Vec<String> = blockers
                .iter()
                .filter(|b| b.alpha > 0.0)
                .map(|b| {
                    format!(
                        "object {} (α {:.3})",
                        LabelImage::object_index(b.label)
                            .and_then(|i| scene.objects.get(i))
                            .map_or(0, |o| o.id),
                        b.alpha
                    )
                })
                .collect();
            if ranked.is_empty() {
                format!("{why}; no one object's removal clears a motion")
            } else {
                format!("{why}; in the way: {}", ranked.join(", "))
            }
        }
        Err(e) => format!("{why}; blockers not ranked: {e}"),
    }
}

fn grasp_out(rank: usize, g: &Grasp, quality: f64, collision: f64, score: f64) -> GraspOut {
    GraspOut {
        rank,
        pose: (&g.pose).into(),
        width: g.width,
        quality,
        collision,
        score,
    }
}

/// Runs `clutch plan`.
pub fn run(setup: &Setup<'_>, args: &PlanArgs) -> Result<(), CliError> {
    let method = Method::from_name(&args.method)?;
    let scene = Scene::load(&args.scene)?;
    let index = scene.index_of(args.target).ok_or_else(|| {
        format!(
            "--target {}: no object with that id in {} (ids: {:?})",
            args.target,
            args.scene.display(),
            scene.objects.iter().map(|o| o.id).collect::<Vec<_>>()
        )
    })?;
    let model = setup.model()?;
    let cell = setup.cell.on_table(&scene.table);
    let arms = ArmModels::new(&model, &cell)?;
    let intrinsics = cell.intrinsics();
    let mount = cell.mount();
    let q = match &args.q {
        Some(q) => model.limits.check_configuration(q)?,
        None => cell.observation_joints(&arms.ik)?,
    };
    let camera = mount.camera_pose(&model.hand_pose(&q));
    let render = RenderScene::new(&scene)?;
    let mut frame = render.render(&intrinsics, &camera);
    DepthNoise::default().apply(&mut frame.depth, args.seed);
    let gripper = &arms.gripper;
    let mut config = GraspPlanConfig::default();
    config.sampler.seed = args.seed;
    let observation = Observation {
        depth: &frame.depth,
        labels: &frame.labels,
        intrinsics: &intrinsics,
        camera,
    };
    let plan = plan_grasps(
        &observation,
        LabelImage::object_label(index),
        method,
        gripper,
        &config,
        &Method::load_models(&[method], &default_models_dir())?,
    )?;
    // The executive's choice: the best-scoring grasp whose pick motion is clear.
    let target = LabelImage::object_label(index);
    let arm = arms.planning(q, &config.quality);
    let (chosen, unchosen) = match first_pick(&plan, target, &arm) {
        Candidate::Found(_, _, _, grasp) => (
            plan.ranked
                .iter()
                .enumerate()
                .find(|(_, s)| s.grasp == grasp),
            None,
        ),
        Candidate::Colliding(refused) => (
            None,
            Some(in_the_way(&scene, &plan, target, &refused, &arm)),
        ),
        Candidate::Unreachable => (
            None,
            Some("no grasp scoring ≥ 0.1 has a pick motion".into()),
        ),
        Candidate::NoScene(e) => (None, Some(format!("no scene for the path check: {e}"))),
    };
    let verified = match (args.verify, chosen) {
        (true, Some((_, s))) => Some(
            match trial_in_scene(&scene, index, &s.grasp, gripper, &TrialConfig::default())? {
                TrialOutcome::Success => "success",
                TrialOutcome::Colliding => "colliding",
                TrialOutcome::Blocked => "blocked",
                TrialOutcome::Missed => "missed",
                TrialOutcome::Dropped => "dropped",
            },
        ),
        _ => None,
    };
    let out = PlanOut {
        target: args.target,
        method: method.name(),
        observed_points: plan
            .clouds
            .cloud
            .labels
            .iter()
            .filter(|l| **l == LabelImage::object_label(index))
            .count(),
        proposals: plan.ranked.len(),
        grasps: plan
            .ranked
            .iter()
            .take(args.top)
            .enumerate()
            .map(|(i, s)| grasp_out(i, &s.grasp, s.quality, s.collision, s.score))
            .collect(),
        chosen: chosen.map(|(i, s)| grasp_out(i, &s.grasp, s.quality, s.collision, s.score)),
        unchosen,
        verified,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "target {} ({} points seen), method {}, {} proposals",
        out.target, out.observed_points, out.method, out.proposals
    );
    println!("rank  quality collision  score | grasp x y z | qx qy qz qw");
    for g in &out.grasps {
        println!(
            "{:>4}  {:7.3} {:9.3} {:6.3} | {}",
            g.rank,
            g.quality,
            g.collision,
            g.score,
            g.pose.line()
        );
    }
    match &out.chosen {
        Some(c) => println!(
            "chosen: rank {} (score {:.3}, width {:.3} m)",
            c.rank, c.score, c.width
        ),
        None => println!(
            "chosen: none — {}",
            out.unchosen.as_deref().unwrap_or("no grasp")
        ),
    }
    if let Some(v) = out.verified {
        println!("physics: {v}");
    }
    Ok(())
}
