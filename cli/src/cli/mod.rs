//! Argument parsing and dispatch of the `clutch` subcommands.

mod bench;
mod bench_clear;
mod bench_plan;
mod bench_soak;
mod common;
mod dataset;
mod demo;
mod eval;
mod grasps;
mod kin;
mod logging;
mod mine;
mod motion;
mod operator;
mod output;
mod plan;
mod progress;
mod scene;

use std::path::PathBuf;

use clap::{Parser, Subcommand};
use kinematics::cell::Cell;

use common::{CliError, Setup};

/// clutch: target-driven 6-DOF grasping in clutter for the Franka Panda.
#[derive(Debug, Parser)]
#[command(
    name = "clutch",
    version,
    about = "clutch: target-driven 6-DOF grasping in clutter for the Franka Panda"
)]
pub struct Cli {
    /// The Panda URDF (default: assets/franka_panda/panda.urdf, or $CLUTCH_ASSETS).
    #[arg(long, global = true, value_name = "FILE")]
    urdf: Option<PathBuf>,
    /// The work cell (TOML, docs/cell.md): camera and its mount, table, drop zone, speeds
    /// (default: the simulated cell, cells/sim.toml).
    #[arg(long, global = true, value_name = "FILE")]
    cell: Option<PathBuf>,
    /// How the transition log and warnings are written on standard error: text or json (one
    /// object per line); `CLUTCH_LOG` sets the level (default info).
    #[arg(long, global = true, value_enum, default_value_t)]
    log: logging::LogFormat,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Kinematics of the Panda: forward and inverse.
    Kin {
        #[command(subcommand)]
        command: kin::KinCommand,
    },
    /// Motion planning: jerk-limited joint and Cartesian motions.
    Motion {
        #[command(subcommand)]
        command: motion::MotionCommand,
    },
    /// Clutter scenes: generate and check scene files.
    Scene {
        #[command(subcommand)]
        command: scene::SceneCommand,
    },
    /// The object library: write a family's seeded objects as meshes to look at.
    Objects {
        #[command(subcommand)]
        command: scene::ObjectsCommand,
    },
    /// Ground-truth grasps: sample and label them in physics.
    Grasps {
        #[command(subcommand)]
        command: grasps::GraspsCommand,
    },
    /// Export training data for the networks (numpy-readable arrays).
    Dataset(dataset::DatasetArgs),
    /// Label the VAE sampler's own proposals on a training dataset (for the evaluator).
    Mine(mine::MineArgs),
    /// Compare grasp planners on held-out scenes: success, coverage, AUC, a chart.
    Eval(eval::EvalArgs),
    /// Observe a scene, perceive and plan grasps for one target.
    Plan(plan::PlanArgs),
    /// Render what the wrist camera sees of a scene file: depth, masks, pictures.
    Render(scene::RenderArgs),
    /// The main job: start the simulated robot and clear a cluttered table.
    Demo(demo::DemoArgs),
    /// Run the executive as a service for the operator's commands (starts the simulated
    /// robot unless --connect).
    Serve(operator::ServeArgs),
    /// Observe the table and list the visible objects (asks `clutch serve`).
    Look,
    /// Pick one object by its id and drop it beside the table (asks `clutch serve`).
    Pick(operator::PickArgs),
    /// Clear the table, in a given or chosen order (asks `clutch serve`).
    Clear(operator::ClearArgs),
    /// Where the executive is (asks `clutch serve`).
    Status,
    /// Stop the arm at once and end the running order (asks `clutch serve`).
    Abort,
    /// Benchmarks across processes.
    Bench {
        #[command(subcommand)]
        command: bench::BenchCommand,
    },
}

impl Cli {
    /// True when the subcommand prints JSON (errors are then printed as JSON too).
    pub fn json(&self) -> bool {
        match &self.command {
            Command::Kin { command } => command.json(),
            Command::Motion { command } => command.json(),
            Command::Plan(args) => args.json(),
            Command::Bench { command } => command.json(),
            Command::Scene { .. }
            | Command::Objects { .. }
            | Command::Render(_)
            | Command::Grasps { .. }
            | Command::Eval(_)
            | Command::Dataset(_)
            | Command::Mine(_)
            | Command::Demo(_)
            | Command::Serve(_)
            | Command::Look
            | Command::Pick(_)
            | Command::Clear(_)
            | Command::Status
            | Command::Abort => false,
        }
    }
}

/// Runs the parsed command in the cell of `--cell` (the arm of `--urdf`, else of the cell).
pub fn run(cli: &Cli) -> Result<(), CliError> {
    logging::init(cli.log)?;
    let cell = match &cli.cell {
        Some(path) => Cell::load(path)?,
        None => Cell::sim(),
    };
    let urdf = cli.urdf.clone().or_else(|| cell.robot.urdf.clone());
    let setup = Setup {
        urdf: urdf.as_deref(),
        cell: &cell,
    };
    let urdf = setup.urdf;
    match &cli.command {
        Command::Kin { command } => kin::run(&setup, command),
        Command::Motion { command } => motion::run(urdf, command),
        Command::Scene { command } => scene::run_scene(command),
        Command::Objects { command } => scene::run_objects(command),
        Command::Render(args) => scene::run_render(&setup, args),
        Command::Grasps { command } => grasps::run(urdf, command),
        Command::Plan(args) => plan::run(&setup, args),
        Command::Eval(args) => eval::run(&setup, args),
        Command::Dataset(args) => dataset::run(&setup, args),
        Command::Mine(args) => mine::run(urdf, args),
        Command::Bench { command } => bench::run(&setup, command),
        Command::Demo(args) => demo::run(&setup, args),
        Command::Serve(args) => operator::run_serve(&setup, args),
        Command::Look => operator::run_operator(operator::OperatorCommand::Look),
        Command::Pick(args) => operator::run_operator(operator::OperatorCommand::Pick(args)),
        Command::Clear(args) => operator::run_operator(operator::OperatorCommand::Clear(args)),
        Command::Status => operator::run_operator(operator::OperatorCommand::Status),
        Command::Abort => operator::run_operator(operator::OperatorCommand::Abort),
    }
}
