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
use executive::adapter_process::AdapterProcess;
use executive::clear::clear;
use executive::pick::{Executive, PickReport, PickResult};
use executive::robot::Robot;

/// The demo table (scenes/demo.json, built in): five boxes and cylinders, two of them close.
const DEMO_SCENE: &str = include_str!("../../../scenes/demo.json");

/// The simulated cell of `clutch demo` and `clutch serve`: a scene and its robot.
#[derive(Debug, Args)]
pub struct SimArgs {
    /// The scene to clear (default: the demo table, scenes/demo.json).
    #[arg(long, value_name = "FILE", conflicts_with = "seed")]
    scene: Option<PathBuf>,
    /// Clear a generated scene of this seed instead.
    #[arg(long)]
    seed: Option<u64>,
    /// Objects in the generated scene.
    #[arg(long, default_value_t = 5)]
    objects: usize,
    /// A fault the simulated robot plays (estop, reflex, link or frozen at a cycle), for fault drills.
    #[arg(long = "fault", value_name = "CYCLE:KIND")]
    faults: Vec<String>,
    /// Frames without the rendered instance masks, as from a real depth camera: the
    /// executive segments each frame itself (table plane, clusters above it).
    #[arg(long)]
    no_masks: bool,
}

impl SimArgs {
    /// The scene (written to a temporary file when generated) and `clutch-hw --driver sim`
    /// started on it as a child process.
    pub fn start(&self) -> Result<(Scene, PathBuf, AdapterProcess), CliError> {
        let temporary = |name: String, scene: Scene| -> Result<(Scene, PathBuf), CliError> {
            let path = std::env::temp_dir().join(format!("clutch-{}-{name}", std::process::id()));
            scene.save(&path)?;
            Ok((scene, path))
        };
        let (scene, path) = match (&self.scene, self.seed) {
            (Some(p), _) => (Scene::load(p)?, p.clone()),
            (None, Some(seed)) => temporary(
                format!("scene-seed{seed}.json"),
                generate(&GenerateConfig::new(seed, self.objects))?,
            )?,
            (None, None) => temporary(
                "demo.json".into(),
                Scene::from_json(DEMO_SCENE, Path::new("."), "scenes/demo.json")?,
            )?,
        };
        let path_str = path.to_str().ok_or("scene path is not UTF-8")?;
        let mut adapter_args = ["--driver", "sim", "--scene", path_str]
            .map(String::from)
            .to_vec();
        for f in &self.faults {
            adapter_args.extend(["--fault".to_string(), f.clone()]);
        }
        if self.no_masks {
            adapter_args.push("--no-masks".into());
        }
        let adapter = AdapterProcess::start(&adapter_args, false)?;
        Ok((scene, path, adapter))
    }
}

#[derive(Debug, Args)]
pub struct DemoArgs {
    #[command(flatten)]
    sim: SimArgs,
    #[arg(long, default_value = super::DEFAULT_METHOD, help = super::METHOD_HELP)]
    method: String,
    /// Most picks before stopping (default: twice the objects).
    #[arg(long)]
    max_picks: Option<usize>,
    /// Folder of the planning pictures (grasps by score, blocker ranking), one per planning.
    #[arg(long, default_value = "clutch-pictures")]
    pictures: PathBuf,
    /// Write a Rerun recording of the whole run to this file (.rrd).
    #[arg(long, value_name = "FILE")]
    rerun: Option<PathBuf>,
}

/// Runs `clutch demo`.
pub fn run(urdf: Option<&Path>, args: &DemoArgs) -> Result<(), CliError> {
    let method = Method::from_name(&args.method)?;
    let (scene, path, _adapter) = args.sim.start()?;
    println!(
        "clutch demo: {} objects on the table ({}), grasps by {}",
        scene.objects.len(),
        path.display(),
        method.name()
    );
    let robot = Robot::connect(Duration::from_secs(60))?;
    let model = super::kin::load(urdf)?;
    let mut executive = Executive::new(robot, model, &scene.table, method)?;
    executive.write_pictures_to(args.pictures.clone())?;
    if let Some(file) = &args.rerun {
        executive.record_to(file)?;
    }
    let max_picks = args.max_picks.unwrap_or(2 * scene.objects.len());
    let started = Instant::now();
    println!("pick  object  attempts  score  blockers  result    seconds per stage");
    let mut row = 0;
    let report = clear(&mut executive, &[], max_picks, |pick| {
        row += 1;
        let id = scene.objects[usize::from(pick.target - 2)].id;
        println!("{}", pick_row(row, id, pick));
    })?;
    if let Some(file) = executive.finish_recording()? {
        println!("rerun recording: {}", file.display());
    }
    if let Some(PickResult::Fault(e)) = report.picks.last().map(|p| &p.result) {
        return Err(format!("the robot faulted: {e}").into());
    }
    println!(
        "cleared {} of {} objects in {} picks, {} still on the table, {} knocked off, {:.0} s, {} transitions, {} motions ({} resumed after a lost link); planning pictures in {}",
        report.cleared(),
        scene.objects.len(),
        report.picks.len(),
        report.left.unwrap_or(0),
        report.knocked_off(scene.objects.len()).unwrap_or(0),
        started.elapsed().as_secs_f64(),
        executive.log().len(),
        executive.motions().finished,
        executive.motions().resumed,
        args.pictures.display()
    );
    Ok(())
}

/// One line of the per-pick table: pick number, object id, attempts, score, blockers
/// removed first, result and the seconds per stage.
pub fn pick_row(row: usize, id: u32, pick: &PickReport) -> String {
    let times: Vec<String> = pick
        .stage_seconds
        .iter()
        .map(|(s, t)| format!("{s:?} {t:.2}"))
        .collect();
    format!(
        "{row:>4}  {id:>6}  {:>8}  {:5.3}  {:>8}  {:<8}  {}",
        pick.attempts,
        pick.score,
        pick.blockers.len(),
        pick.result.to_string(),
        times.join(", ")
    )
}
