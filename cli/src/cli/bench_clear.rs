//! `clutch bench clear`: clutter clearing in the spirit of the paper's real-robot test —
//! several seeded scenes, every other one packed so that about half of the targets are
//! occluded (or, with `--pile`, every one a pile), each cleared over the simulated robot in a
//! fixed random order of its objects, two grasp attempts per pick as the paper counts them.
//! Reports the picks that succeeded within one attempt and within two, the objects left,
//! knocked off and removed as blockers, and the planning time per pick.

use std::time::Duration;

use clap::Args;
use kinematics::camera::LabelImage;
use planner::grasp::pipeline::Method;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use sim::scene::generate::{GenerateConfig, Layout, generate};

use super::common::{CliError, Setup};
use executive::adapter_process::AdapterProcess;
use executive::clear::clear;
use executive::pick::{Executive, PickResult, Stage};
use executive::robot::Robot;

#[derive(Debug, Args)]
pub struct ClearBenchArgs {
    /// Scenes to clear (2 or 3 objects each; odd ones packed).
    #[arg(long, default_value_t = 9)]
    scenes: usize,
    /// Every scene a pile of `--pile-objects` objects, touching and stacked.
    #[arg(long)]
    pile: bool,
    /// Objects of each pile.
    #[arg(long, default_value_t = 6, requires = "pile")]
    pile_objects: usize,
    /// Seed of the scenes and of the order of the picks.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    #[arg(long, default_value = super::common::DEFAULT_METHOD, help = super::common::METHOD_HELP)]
    method: String,
    /// Frames without instance masks, as from a real depth camera: the executive segments
    /// each frame itself.
    #[arg(long)]
    no_masks: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// One scene's clearing.
#[derive(Debug, Serialize)]
struct SceneResult {
    seed: u64,
    layout: &'static str,
    objects: usize,
    picks: usize,
    picked: usize,
    picked_first_attempt: usize,
    cleared: usize,
    attempts: u32,
    blockers_removed: usize,
    left: usize,
    knocked_off: usize,
    plan_seconds: Vec<f64>,
    seconds: f64,
}

/// The whole benchmark.
#[derive(Debug, Serialize)]
struct ClearBench {
    method: String,
    scenes: Vec<SceneResult>,
    objects: usize,
    picks: usize,
    picked: usize,
    success_rate_first_attempt: f64,
    success_rate: f64,
    attempts_per_pick: f64,
    left: usize,
    knocked_off: usize,
    blockers_removed: usize,
    plan_seconds_median: f64,
}

/// Runs `clutch bench clear`.
pub fn run_clear(setup: &Setup<'_>, args: &ClearBenchArgs) -> Result<(), CliError> {
    let method = Method::from_name(&args.method)?;
    let mut scenes = Vec::with_capacity(args.scenes);
    let table = setup.cell.table().unwrap_or_default();
    let cell_file = std::env::temp_dir().join(format!(
        "clutch-bench-clear-{}.cell.toml",
        std::process::id()
    ));
    setup
        .cell
        .save(&cell_file, "the cell of clutch bench clear")?;
    let cell_str = cell_file.to_str().ok_or("cell path is not UTF-8")?;
    for i in 0..args.scenes {
        let seed = args.seed + i as u64;
        let config = if args.pile {
            GenerateConfig {
                layout: Layout::Pile,
                table: table.clone(),
                ..GenerateConfig::new(seed, args.pile_objects)
            }
        } else {
            GenerateConfig {
                layout: if i % 2 == 1 {
                    Layout::Packed
                } else {
                    Layout::Loose
                },
                table: table.clone(),
                ..GenerateConfig::new(seed, 2 + i % 2)
            }
        };
        let scene = generate(&config)?;
        let path = std::env::temp_dir().join(format!(
            "clutch-bench-clear-{}-{seed}.json",
            std::process::id()
        ));
        scene.save(&path)?;
        let path_str = path.to_str().ok_or("scene path is not UTF-8")?;
        let mut args_hw = ["--driver", "sim", "--scene", path_str, "--cell", cell_str]
            .map(String::from)
            .to_vec();
        if args.no_masks {
            args_hw.push("--no-masks".into());
        }
        let _adapter = AdapterProcess::start(&args_hw, true)?;
        let robot = Robot::connect(Duration::from_secs(60))?;
        let model = setup.model()?;
        let mut executive =
            Executive::new(robot, model, &setup.cell.on_table(&scene.table), method)?;
        // The scene's labels in a seeded order; without masks the executive's labels are its
        // own, so the most visible goes first.
        let mut order: Vec<u16> = if args.no_masks {
            Vec::new()
        } else {
            (0..scene.objects.len())
                .map(LabelImage::object_label)
                .collect()
        };
        order.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
        let started = std::time::Instant::now();
        let report = clear(&mut executive, &order, 2 * scene.objects.len(), |_| {})?;
        if let Some(PickResult::Fault(e)) = report.picks.last().map(|p| &p.result) {
            return Err(format!("scene {seed}: the robot faulted: {e}").into());
        }
        let r = SceneResult {
            seed,
            layout: config.layout.name(),
            objects: scene.objects.len(),
            picks: report.picks.len(),
            picked: report.picked(),
            picked_first_attempt: report
                .picks
                .iter()
                .filter(|p| p.result == PickResult::Picked && p.attempts == 1)
                .count(),
            cleared: report.cleared(),
            attempts: report.picks.iter().map(|p| p.attempts).sum(),
            blockers_removed: report.picks.iter().map(|p| p.blockers.len()).sum(),
            left: report.left.unwrap_or(0),
            knocked_off: report.knocked_off(scene.objects.len()).unwrap_or(0),
            plan_seconds: report
                .picks
                .iter()
                .map(|p| {
                    p.stage_seconds
                        .iter()
                        .filter(|(s, _)| *s == Stage::Plan)
                        .map(|(_, t)| t)
                        .sum()
                })
                .collect(),
            seconds: started.elapsed().as_secs_f64(),
        };
        if !args.json {
            eprintln!(
                "scene {seed} ({}, {} objects): {} of {} picks succeeded ({} at the first attempt), {} blockers removed, {} left, {} knocked off, {:.0} s",
                r.layout,
                r.objects,
                r.picked,
                r.picks,
                r.picked_first_attempt,
                r.blockers_removed,
                r.left,
                r.knocked_off,
                r.seconds
            );
        }
        scenes.push(r);
    }
    let picks: usize = scenes.iter().map(|s| s.picks).sum();
    let picked: usize = scenes.iter().map(|s| s.picked).sum();
    let first: usize = scenes.iter().map(|s| s.picked_first_attempt).sum();
    let attempts: u32 = scenes.iter().map(|s| s.attempts).sum();
    let mut plan: Vec<f64> = scenes.iter().flat_map(|s| s.plan_seconds.clone()).collect();
    plan.sort_by(f64::total_cmp);
    let bench = ClearBench {
        method: method.name().into(),
        objects: scenes.iter().map(|s| s.objects).sum(),
        picks,
        picked,
        success_rate_first_attempt: first as f64 / picks.max(1) as f64,
        success_rate: picked as f64 / picks.max(1) as f64,
        attempts_per_pick: f64::from(attempts) / picks.max(1) as f64,
        left: scenes.iter().map(|s| s.left).sum(),
        knocked_off: scenes.iter().map(|s| s.knocked_off).sum(),
        blockers_removed: scenes.iter().map(|s| s.blockers_removed).sum(),
        plan_seconds_median: plan.get(plan.len() / 2).copied().unwrap_or(0.0),
        scenes,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&bench)?);
    } else {
        println!(
            "{} scenes, {} objects, {} picks: {} succeeded within two attempts ({:.1} %), {} at the first ({:.1} %), {:.2} attempts per pick; {} blockers removed, {} objects left, {} knocked off; planning {:.3} s per pick (median), grasps by {}",
            bench.scenes.len(),
            bench.objects,
            bench.picks,
            bench.picked,
            100.0 * bench.success_rate,
            first,
            100.0 * bench.success_rate_first_attempt,
            bench.attempts_per_pick,
            bench.blockers_removed,
            bench.left,
            bench.knocked_off,
            bench.plan_seconds_median,
            bench.method
        );
    }
    Ok(())
}
