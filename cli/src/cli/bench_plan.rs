//! `clutch bench plan`: one target's whole planning timed, stage by stage — observation →
//! clouds → proposals → evaluator and refinement → collision scorer → IK and the pick
//! motion for the best candidates — over repeated runs on one held-out scene; medians.
//! With the learned models it also times the paper's merged-cloud evaluator form (one pass
//! over the same number of grasps) beside the fast head. Then the blocker ranking of one
//! target on packed scenes with 1 to 10 blockers: how it grows with the blockers ranked.

use std::path::Path;
use std::time::Instant;

use clap::Args;
use kinematics::camera::LabelImage;
use kinematics::observation::cell_observation;
use planner::grasp::blockers::rank_blockers;
use planner::grasp::learned::cloud_input::{centre_of, centred_poses};
use planner::grasp::learned::default_models_dir;
use planner::grasp::learned::manifest::Manifest;
use planner::grasp::learned::network::{Input, Network};
use planner::grasp::learned::{Clouds, Models};
use planner::grasp::pipeline::{GraspPlanConfig, Method, Observation, plan_grasps};
use serde::Serialize;
use sim::camera::noise::DepthNoise;
use sim::camera::render::RenderScene;
use sim::scene::generate::{GenerateConfig, Layout, generate};

use super::common::{CliError, Setup};
use executive::pick_motion::{ArmModels, Candidate, first_pick};

/// `clutch bench plan` arguments.
#[derive(Debug, Args)]
pub struct PlanBenchArgs {
    /// Planning method (see `clutch plan --help`).
    #[arg(long, default_value = "cascaded")]
    method: String,
    /// Timed runs (each with its own sampling seed), after one warm-up run.
    #[arg(long, default_value_t = 20)]
    runs: usize,
    /// Seed of the held-out scene (6 objects); the target is the most visible object the
    /// arm can pick (its warm-up planning found a pick motion), else the most visible.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Timed runs of the blocker ranking per scene size (0: no blocker table).
    #[arg(long, default_value_t = 10)]
    blocker_runs: usize,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// The blocker ranking timed on packed scenes, by the blockers ranked (ms).
#[derive(Debug, Serialize)]
struct BlockerTiming {
    /// Objects in the scene.
    objects: usize,
    /// Other objects in the target's scene crop: the blockers ranked (J).
    blockers: usize,
    median_ms: f64,
    p90_ms: f64,
    /// The median over the whole planning's median of the main scene.
    vs_planning: f64,
}

/// Medians of one stage (ms).
#[derive(Debug, Serialize)]
struct Stage {
    name: &'static str,
    median_ms: f64,
    p90_ms: f64,
}

#[derive(Debug, Serialize)]
struct PlanBench {
    method: &'static str,
    runs: usize,
    target: u32,
    target_pixels: usize,
    /// Whether the warm-up found the target a pick motion (else no object had one).
    target_has_pick: bool,
    load_ms: f64,
    stages: Vec<Stage>,
    picks_found: usize,
    /// Share of the runs that found a collision-free pick motion.
    motion_share: f64,
    blocker_ranking: Vec<BlockerTiming>,
    merged_form_ms: Option<f64>,
    fast_head_ms: Option<f64>,
}

fn quantile(v: &[f64], q: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s.get(((s.len() as f64 - 1.0) * q).round() as usize)
        .copied()
        .unwrap_or(f64::NAN)
}

/// The paper's form and the fast head, one pass each over `n` grasps of `clouds` (ms).
fn forms(
    dir: &Path,
    models: &Models,
    clouds: &Clouds<'_>,
    grasps: &[kinematics::gripper::Grasp],
) -> Result<(f64, f64), CliError> {
    let manifest = Manifest::load(dir)?;
    let entry = manifest.model("evaluator_merged")?;
    let graph = entry
        .files
        .get("merged")
        .ok_or("evaluator_merged has no merged graph")?;
    let merged = Network::load(dir, graph)?;
    let n_points = graph.inputs[0].shape[0].as_u64().unwrap_or(512) as usize;
    let c = centre_of(clouds.object);
    let points: Vec<f32> = clouds
        .object
        .iter()
        .take(n_points)
        .flat_map(|p| [p.x - c.x, p.y - c.y, p.z - c.z])
        .collect();
    let poses = centred_poses(grasps, &c);
    let started = Instant::now();
    merged.run(&[
        Input::F32(&[points.len() / 3, 3], &points),
        Input::F32(&[grasps.len(), 4, 4], &poses),
    ])?;
    let merged_ms = started.elapsed().as_secs_f64() * 1e3;
    let evaluator = models.evaluator.as_ref().ok_or("no evaluator loaded")?;
    let context = evaluator.context(clouds)?;
    let started = Instant::now();
    context.score(grasps)?;
    Ok((merged_ms, started.elapsed().as_secs_f64() * 1e3))
}

/// The blocker ranking of the most visible object of packed scenes with 1 to 10 other
/// objects in its scene crop (seeds from `seed`; a count no scene tried gives is left out),
/// `runs` timed runs each after the planning of that target.
fn blocker_table(
    setup: &Setup<'_>,
    seed: u64,
    runs: usize,
    method: Method,
    models: &Models,
    arms: &ArmModels,
    planning_ms: f64,
) -> Result<Vec<BlockerTiming>, CliError> {
    let model = setup.model()?;
    let intrinsics = setup.cell.intrinsics();
    let config = GraspPlanConfig::default();
    let mut out = Vec::new();
    // For each count J of blockers, the first packed scene (J + 1 objects and more, a few
    // seeds) whose most visible object has J others in its scene crop.
    for blockers in 1..=10 {
        let tries = (0..4u64).flat_map(|k| [1, 2, 3, 4, 6].map(|extra| (k, blockers + extra)));
        for (k, objects) in tries {
            let scene = generate(&GenerateConfig {
                table: setup.cell.table().unwrap_or_default(),
                layout: Layout::Packed,
                ..GenerateConfig::new(
                    lab::eval::EVAL_SEED_BASE + seed + 100 * k + objects as u64,
                    objects,
                )
            });
            let Ok(scene) = scene else {
                continue; // this many objects do not fit the table
            };
            let (_, camera) = cell_observation(&model, setup.cell, &scene.table)?;
            let frame = RenderScene::new(&scene)?.render(&intrinsics, &camera);
            let Some(target) = most_visible(&frame.labels, scene.objects.len())
                .first()
                .map(|s| s.0)
            else {
                continue;
            };
            let observation = Observation {
                depth: &frame.depth,
                labels: &frame.labels,
                intrinsics: &intrinsics,
                camera,
            };
            let plan = plan_grasps(&observation, target, method, &arms.gripper, &config, models)?;
            let net = models.collision_net.as_ref();
            if rank_blockers(&plan, target, &arms.gripper, &config, net)?.len() != blockers {
                continue;
            }
            let mut times = Vec::with_capacity(runs);
            for _ in 0..runs {
                let started = Instant::now();
                rank_blockers(&plan, target, &arms.gripper, &config, net)?;
                times.push(started.elapsed().as_secs_f64() * 1e3);
            }
            let median_ms = quantile(&times, 0.5);
            out.push(BlockerTiming {
                objects,
                blockers,
                median_ms,
                p90_ms: quantile(&times, 0.9),
                vs_planning: median_ms / planning_ms,
            });
            break;
        }
    }
    Ok(out)
}

/// The objects of `frame` seen (label, pixels), most visible first.
fn most_visible(labels: &LabelImage, objects: usize) -> Vec<(u16, usize)> {
    let mut seen: Vec<(u16, usize)> = (0..objects)
        .map(|i| {
            let l = LabelImage::object_label(i);
            (l, labels.data.iter().filter(|x| **x == l).count())
        })
        .filter(|(_, n)| *n > 0)
        .collect();
    seen.sort_by_key(|s| std::cmp::Reverse(s.1));
    seen
}

/// Runs `clutch bench plan`.
pub fn run(setup: &Setup<'_>, args: &PlanBenchArgs) -> Result<(), CliError> {
    let method = Method::from_name(&args.method)?;
    if args.runs == 0 {
        return Err("--runs must be at least 1".into());
    }
    let model = setup.model()?;
    let scene = generate(&GenerateConfig {
        table: setup.cell.table().unwrap_or_default(),
        ..GenerateConfig::new(lab::eval::EVAL_SEED_BASE + args.seed, 6)
    })?;
    let intrinsics = setup.cell.intrinsics();
    let (observe_q, camera) = cell_observation(&model, setup.cell, &scene.table)?;
    let mut frame = RenderScene::new(&scene)?.render(&intrinsics, &camera);
    DepthNoise::default().apply(&mut frame.depth, args.seed);
    let seen = most_visible(&frame.labels, scene.objects.len());
    let arms = ArmModels::new(&model, setup.cell)?;
    let gripper = &arms.gripper;
    let dir = default_models_dir();
    let started = Instant::now();
    let models = Method::load_models(&[method], &dir)?;
    let load_ms = started.elapsed().as_secs_f64() * 1e3;
    let observation = Observation {
        depth: &frame.depth,
        labels: &frame.labels,
        intrinsics: &intrinsics,
        camera,
    };
    let mut config = GraspPlanConfig::default();
    let quality = config.quality;
    let planning = arms.planning(observe_q, &quality);
    // The warm-up: the most visible object whose planning finds a pick motion.
    let pickable = |target: u16| -> Result<bool, CliError> {
        let plan = plan_grasps(&observation, target, method, gripper, &config, &models)?;
        Ok(matches!(
            first_pick(&plan, target, &planning),
            Candidate::Found(..)
        ))
    };
    let mut chosen = None;
    for &(label, pixels) in &seen {
        if pickable(label)? {
            chosen = Some((label, pixels, true));
            break;
        }
    }
    let (target, target_pixels, has_pick) = match chosen {
        Some(c) => c,
        None => {
            let (l, n) = *seen.first().ok_or("no object of the scene is in view")?;
            (l, n, false)
        }
    };
    let names = [
        "perception",
        "sampling",
        "evaluation",
        "collision",
        "IK + motion",
        "total",
    ];
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    let mut found = 0;
    let mut last = None;
    for run in 1..=args.runs {
        config.sampler.seed = run as u64;
        let started = Instant::now();
        let plan = plan_grasps(&observation, target, method, gripper, &config, &models)?;
        let planned = Instant::now();
        let pick = first_pick(&plan, target, &planning);
        let total = started.elapsed().as_secs_f64();
        found += matches!(pick, Candidate::Found(..)) as usize;
        let t = plan.timing;
        let stages = [
            t.perception,
            t.sampling,
            t.evaluation,
            t.collision,
            total - (planned - started).as_secs_f64(),
            total,
        ];
        for (v, s) in times.iter_mut().zip(stages) {
            v.push(s * 1e3);
        }
        last = Some(plan);
    }
    let (merged_form_ms, fast_head_ms) = match (&last, method.needs().is_empty()) {
        (Some(plan), false) => {
            let clouds = Clouds::of(&plan.clouds, target);
            let grasps: Vec<_> = plan.ranked.iter().map(|s| s.grasp).collect();
            match forms(&dir, &models, &clouds, &grasps) {
                Ok((m, f)) => (Some(m), Some(f)),
                Err(_) => (None, None),
            }
        }
        _ => (None, None),
    };
    let planning_ms = quantile(&times[names.len() - 1], 0.5);
    let blocker_ranking = if args.blocker_runs == 0 {
        Vec::new()
    } else {
        blocker_table(
            setup,
            args.seed,
            args.blocker_runs,
            method,
            &models,
            &arms,
            planning_ms,
        )?
    };
    let out = PlanBench {
        method: method.name(),
        runs: args.runs,
        target: executive::operator::messages::id_of_label(target),
        target_pixels,
        target_has_pick: has_pick,
        load_ms,
        stages: names
            .iter()
            .zip(&times)
            .map(|(name, v)| Stage {
                name,
                median_ms: quantile(v, 0.5),
                p90_ms: quantile(v, 0.9),
            })
            .collect(),
        picks_found: found,
        motion_share: found as f64 / args.runs as f64,
        blocker_ranking,
        merged_form_ms,
        fast_head_ms,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "planning object {} ({} px seen{}) with {}, {} runs after a warm-up; models loaded in {:.0} ms",
        out.target,
        out.target_pixels,
        if out.target_has_pick {
            ", the most visible with a pick"
        } else {
            "; no object had a pick in the warm-up"
        },
        out.method,
        out.runs,
        out.load_ms
    );
    println!("{:<14} {:>10} {:>10}", "stage", "median ms", "p90 ms");
    for s in &out.stages {
        println!("{:<14} {:>10.1} {:>10.1}", s.name, s.median_ms, s.p90_ms);
    }
    println!(
        "a collision-free pick motion found in {found} of {} runs",
        out.runs
    );
    if !out.blocker_ranking.is_empty() {
        println!(
            "blocker ranking on packed scenes ({} runs each):",
            args.blocker_runs
        );
        println!(
            "{:>7} {:>9} {:>10} {:>10} {:>12}",
            "objects", "blockers", "median ms", "p90 ms", "vs planning"
        );
        for b in &out.blocker_ranking {
            println!(
                "{:>7} {:>9} {:>10.1} {:>10.1} {:>11.2}x",
                b.objects, b.blockers, b.median_ms, b.p90_ms, b.vs_planning
            );
        }
    }
    if let (Some(m), Some(f)) = (out.merged_form_ms, out.fast_head_ms) {
        println!(
            "evaluator, one pass over {} grasps: fast head {f:.1} ms, the paper's merged-cloud form {m:.1} ms",
            last.map_or(0, |p| p.ranked.len())
        );
    }
    Ok(())
}
