//! `clutch serve` (the executive as a service) and the operator's commands, its clients:
//! `clutch look`, `clutch pick <id>`, `clutch clear [--order ids]`, `clutch status`,
//! `clutch abort`.

use std::path::PathBuf;
use std::time::Duration;

use clap::Args;
use planner::grasp::pipeline::Method;

use super::common::{CliError, Setup};
use super::demo::SimArgs;
use executive::operator::client::Operator;
use executive::operator::messages::{OperatorAction, OperatorRequest, Progress, read_text};
use executive::operator::server::serve;
use executive::pick::{Executive, Stage};
use executive::robot::Robot;

#[derive(Debug, Args)]
pub struct ServeArgs {
    #[command(flatten)]
    sim: SimArgs,
    /// Use the `clutch-hw` already running (mock driver, real hardware) instead of starting
    /// the simulated robot; the cell is `--cell`'s.
    #[arg(long)]
    connect: bool,
    #[arg(long, default_value = super::common::DEFAULT_METHOD, help = super::common::METHOD_HELP)]
    method: String,
    /// Most picks of one clear order.
    #[arg(long, default_value_t = 20)]
    max_picks: usize,
    /// Folder of the look and planning pictures.
    #[arg(long, default_value = "clutch-pictures")]
    pictures: PathBuf,
}

/// Runs `clutch serve` until SIGINT/SIGTERM.
pub fn run_serve(setup: &Setup<'_>, args: &ServeArgs) -> Result<(), CliError> {
    let method = Method::from_name(&args.method)?;
    let (cell, _sim) = if args.connect {
        (setup.cell.clone(), None)
    } else {
        let sim = args.sim.start(setup.cell)?;
        eprintln!(
            "clutch serve: simulated robot on {} ({} objects, cell {})",
            sim.scene_file.display(),
            sim.scene.objects.len(),
            sim.cell_file.display()
        );
        (sim.cell.clone(), Some(sim))
    };
    let model = setup.model()?;
    let pictures = std::path::absolute(&args.pictures)?;
    let plan_pictures = pictures.clone();
    let make = move || {
        let robot = Robot::connect(Duration::from_secs(60)).map_err(|e| e.to_string())?;
        let mut executive =
            Executive::new(robot, model, &cell, method).map_err(|e| e.to_string())?;
        executive
            .write_pictures_to(plan_pictures)
            .map_err(|e| format!("pictures folder: {e}"))?;
        Ok(executive)
    };
    serve(make, pictures, args.max_picks)?;
    Ok(())
}

#[derive(Debug, Args)]
pub struct PickArgs {
    /// Instance id of the object, as `clutch look` lists it.
    id: u32,
}

#[derive(Debug, Args)]
pub struct ClearArgs {
    /// Instance ids in the order to pick them (default: the most visible first).
    #[arg(long, value_delimiter = ',')]
    order: Vec<u32>,
}

/// The operator's commands.
#[derive(Debug)]
pub enum OperatorCommand<'a> {
    /// `clutch look`.
    Look,
    /// `clutch pick`.
    Pick(&'a PickArgs),
    /// `clutch clear`.
    Clear(&'a ClearArgs),
    /// `clutch status`.
    Status,
    /// `clutch abort`.
    Abort,
}

fn stage_name(i: u32) -> String {
    Stage::from_index(i).map_or_else(|| format!("stage {i}"), |s| format!("{s:?}"))
}

fn show(p: &Progress) {
    if p.finished == 0 {
        let target = if p.target > 0 {
            format!(" [object {}]", p.target)
        } else {
            String::new()
        };
        println!(
            "[{:8.3} s] {} → {}{target}: {}",
            p.at_s,
            stage_name(p.from),
            stage_name(p.to),
            read_text(&p.text)
        );
    }
}

/// Runs one operator command against `clutch serve`.
pub fn run_operator(command: OperatorCommand<'_>) -> Result<(), CliError> {
    let operator = Operator::connect()?;
    match command {
        OperatorCommand::Look => {
            let r = operator.ask(&OperatorRequest::new(OperatorAction::Look, &[])?)?;
            if r.accepted == 0 {
                return Err(format!("look failed: {}", read_text(&r.text)).into());
            }
            println!("  id  pixels   centroid x y z (m)       size x y z (m)");
            for o in &r.objects[..r.count as usize] {
                println!(
                    "{:>4}  {:>6}   {:6.3} {:6.3} {:6.3}     {:5.3} {:5.3} {:5.3}",
                    o.id,
                    o.pixels,
                    o.centroid[0],
                    o.centroid[1],
                    o.centroid[2],
                    o.size[0],
                    o.size[1],
                    o.size[2]
                );
            }
            println!("{} objects visible; {}", r.count, read_text(&r.text));
        }
        OperatorCommand::Pick(args) => {
            let end = operator.run(
                &OperatorRequest::new(OperatorAction::Pick, &[args.id])?,
                None,
                show,
            )?;
            println!("{end}");
            if !end.ends_with(": picked") {
                return Err(end.into());
            }
        }
        OperatorCommand::Clear(args) => {
            let end = operator.run(
                &OperatorRequest::new(OperatorAction::Clear, &args.order)?,
                None,
                show,
            )?;
            println!("{end}");
            if !end.starts_with("cleared") {
                return Err(end.into());
            }
        }
        OperatorCommand::Status => {
            let r = operator.ask(&OperatorRequest::new(OperatorAction::Status, &[])?)?;
            println!(
                "{} ({}): {}",
                stage_name(r.stage),
                if r.busy == 1 { "busy" } else { "idle" },
                read_text(&r.text)
            );
        }
        OperatorCommand::Abort => {
            let r = operator.ask(&OperatorRequest::new(OperatorAction::Abort, &[])?)?;
            println!("{}", read_text(&r.text));
        }
    }
    Ok(())
}
