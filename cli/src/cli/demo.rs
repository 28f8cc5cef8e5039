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

use super::common::{CliError, Setup};
use executive::adapter_process::AdapterProcess;
use executive::clear::clear;
use executive::pick::{Executive, PickReport, PickResult};
use executive::robot::Robot;
use kinematics::cell::Cell;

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

/// The simulated cell started: the scene on the cell's table, the files both were written
/// to, the cell the executive plans in and the adapter process.
pub struct SimCell {
    /// The scene on the table.
    pub scene: Scene,
    /// Its file.
    pub scene_file: PathBuf,
    /// The cell, on the scene's table.
    pub cell: Cell,
    /// The cell's file, next to the scene's.
    pub cell_file: PathBuf,
    /// `clutch-hw --driver sim`, stopped when dropped.
    _adapter: AdapterProcess,
}

impl SimArgs {
    /// The scene moved onto `cell`'s table (written to a temporary file unless it is a
    /// given file on that table already), the cell written next to it, and
    /// `clutch-hw --driver sim` started on both as a child process.
    pub fn start(&self, cell: &Cell) -> Result<SimCell, CliError> {
        let temporary =
            |name: &str| std::env::temp_dir().join(format!("clutch-{}-{name}", std::process::id()));
        let (scene, given) = match (&self.scene, self.seed) {
            (Some(p), _) => (Scene::load(p)?, Some(p.clone())),
            (None, Some(seed)) => (
                generate(&GenerateConfig {
                    table: cell.table().unwrap_or_default(),
                    ..GenerateConfig::new(seed, self.objects)
                })?,
                None,
            ),
            (None, None) => (
                Scene::from_json(DEMO_SCENE, Path::new("."), "scenes/demo.json")?,
                None,
            ),
        };
        let name = match (&given, self.seed) {
            (Some(p), _) => p
                .file_stem()
                .map_or("scene".into(), |s| s.to_string_lossy().into_owned()),
            (None, Some(seed)) => format!("scene-seed{seed}"),
            (None, None) => "demo".into(),
        };
        // An estimated table is the scene's own.
        let table = cell.table().unwrap_or_else(|| scene.table.clone());
        let scene_file = match given {
            Some(p) if scene.table == table => p,
            _ => {
                let path = temporary(&format!("{name}.json"));
                scene.placed_on(&table)?.save(&path)?;
                path
            }
        };
        let scene = Scene::load(&scene_file)?;
        let cell_file =
            scene_file.with_file_name(format!("clutch-{}-{name}.cell.toml", std::process::id()));
        cell.save(
            &cell_file,
            &format!("the cell clutch ran {} in", scene_file.display()),
        )?;
        let mut adapter_args = vec!["--driver".to_string(), "sim".into(), "--scene".into()];
        adapter_args.push(scene_file.to_str().ok_or("scene path is not UTF-8")?.into());
        adapter_args.push("--cell".into());
        adapter_args.push(cell_file.to_str().ok_or("cell path is not UTF-8")?.into());
        for f in &self.faults {
            adapter_args.extend(["--fault".to_string(), f.clone()]);
        }
        if self.no_masks {
            adapter_args.push("--no-masks".into());
        }
        let adapter = AdapterProcess::start(&adapter_args, false)?;
        Ok(SimCell {
            cell: cell.on_table(&scene.table),
            scene,
            scene_file,
            cell_file,
            _adapter: adapter,
        })
    }
}

#[derive(Debug, Args)]
pub struct DemoArgs {
    #[command(flatten)]
    sim: SimArgs,
    #[arg(long, default_value = super::common::DEFAULT_METHOD, help = super::common::METHOD_HELP)]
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
pub fn run(setup: &Setup<'_>, args: &DemoArgs) -> Result<(), CliError> {
    let method = Method::from_name(&args.method)?;
    let sim = args.sim.start(setup.cell)?;
    let scene = &sim.scene;
    println!(
        "clutch demo: {} objects on the table ({}, cell {}), grasps by {}",
        scene.objects.len(),
        sim.scene_file.display(),
        sim.cell_file.display(),
        method.name()
    );
    let robot = Robot::connect(Duration::from_secs(60))?;
    let model = setup.model()?;
    let mut executive = Executive::new(robot, model, &sim.cell, method)?;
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
        executive.transitions(),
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
