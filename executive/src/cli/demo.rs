//! `clutch demo`: the main job. It starts the simulated robot (`clutch-hw --driver sim`) as a
//! child process on a scene, and clears the table: observe, pick the most visible object,
//! drop it beside the table, until nothing is left or the picks run out. It prints a line per
//! pick and a summary.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use clap::Args;
use planner::grasp::pipeline::Method;
use sim::Scene;
use sim::scene::generate::{GenerateConfig, generate};

use super::CliError;
use crate::adapter_process::AdapterProcess;
use crate::pick::{Executive, PickResult};
use crate::robot::Robot;

#[derive(Debug, Args)]
pub struct DemoArgs {
    /// The scene to clear (default: a generated one).
    #[arg(long, value_name = "FILE", conflicts_with = "seed")]
    scene: Option<PathBuf>,
    /// Seed of the generated scene.
    #[arg(long, default_value_t = 3)]
    seed: u64,
    /// Objects in the generated scene.
    #[arg(long, default_value_t = 5)]
    objects: usize,
    /// Grasp planner: surface-normal, voxel, voxel-target.
    #[arg(long, default_value = "voxel")]
    method: String,
    /// Most picks before stopping (default: twice the objects).
    #[arg(long)]
    max_picks: Option<usize>,
    /// A fault the simulated robot plays (estop, reflex or frozen at a cycle), for fault drills.
    #[arg(long = "fault", value_name = "CYCLE:KIND")]
    faults: Vec<String>,
}

/// Runs `clutch demo`.
pub fn run(urdf: Option<&Path>, args: &DemoArgs) -> Result<(), CliError> {
    let method = Method::from_name(&args.method)?;
    let (scene, path) = match &args.scene {
        Some(p) => (Scene::load(p)?, p.clone()),
        None => {
            let scene = generate(&GenerateConfig::new(args.seed, args.objects))?;
            let path = std::env::temp_dir().join(format!(
                "clutch-demo-{}-seed{}.json",
                std::process::id(),
                args.seed
            ));
            scene.save(&path)?;
            (scene, path)
        }
    };
    println!(
        "clutch demo: {} objects on the table ({}), grasps by {}",
        scene.objects.len(),
        path.display(),
        method.name()
    );
    let path_str = path.to_str().ok_or("scene path is not UTF-8")?;
    let mut adapter_args = ["--driver", "sim", "--scene", path_str]
        .map(String::from)
        .to_vec();
    for f in &args.faults {
        adapter_args.extend(["--fault".to_string(), f.clone()]);
    }
    let _adapter = AdapterProcess::start(&adapter_args, false)?;
    let robot = Robot::connect(Duration::from_secs(60))?;
    let model = super::kin::load(urdf)?;
    let mut executive = Executive::new(robot, model, &scene.table, method)?;
    let max_picks = args.max_picks.unwrap_or(2 * scene.objects.len());
    let started = Instant::now();
    let mut rows = Vec::new();
    println!(
        "pick  object  attempts  score  result    seconds (observe plan approach grasp lift place verify)"
    );
    while rows.len() < max_picks {
        let view = executive.look()?;
        let visible = Executive::visible(&view);
        let Some(&(label, _)) = visible.iter().find(|(l, _)| {
            !rows
                .iter()
                .any(|(t, r): &(u16, PickResult)| t == l && *r == PickResult::NoGrasp)
        }) else {
            break;
        };
        let report = executive.pick(label);
        let id = scene.objects[usize::from(report.target - 2)].id;
        let times: Vec<String> = report
            .stage_seconds
            .iter()
            .map(|(s, t)| format!("{s:?} {t:.2}"))
            .collect();
        println!(
            "{:>4}  {:>6}  {:>8}  {:5.3}  {:<8}  {}",
            rows.len() + 1,
            id,
            report.attempts,
            report.score,
            match &report.result {
                PickResult::Picked => "picked".to_string(),
                PickResult::NoGrasp => "no grasp".to_string(),
                PickResult::Missed => "missed".to_string(),
                PickResult::Fault(e) => format!("fault: {e}"),
            },
            times.join(", ")
        );
        if let PickResult::Fault(e) = &report.result {
            return Err(format!("the robot faulted: {e}").into());
        }
        rows.push((label, report.result));
    }
    let picked = rows
        .iter()
        .filter(|(_, r)| *r == PickResult::Picked)
        .count();
    let left = Executive::visible(&executive.look()?).len();
    println!(
        "cleared {picked} of {} objects in {} picks, {left} still on the table, {:.0} s, {} transitions",
        scene.objects.len(),
        rows.len(),
        started.elapsed().as_secs_f64(),
        executive.log().len()
    );
    Ok(())
}
