//! `clutch mine`: label the sampler's own proposals on a training dataset.

use std::path::{Path, PathBuf};

use clap::Args;
use kinematics::gripper::Gripper;
use planner::grasp::learned::default_models_dir;

use super::common::CliError;
use super::progress::Progress;
use lab::mine::{MineConfig, Round, mine};

/// `clutch mine` arguments.
#[derive(Debug, Args)]
pub struct MineArgs {
    /// The dataset (written by `clutch dataset`).
    #[arg(long)]
    data: PathBuf,
    /// Models folder whose sampler proposes (default: $CLUTCH_MODELS or models/).
    #[arg(long)]
    models: Option<PathBuf>,
    /// Proposals per target.
    #[arg(long, default_value_t = 64)]
    per_target: usize,
    /// Mine the second round: refine the proposals up the gated score of the evaluator in
    /// this models folder, as the planner does (writes mined2_*.npy and mined2.json).
    #[arg(long)]
    evaluator: Option<PathBuf>,
}

/// Runs `clutch mine`.
pub fn run(urdf: Option<&Path>, args: &MineArgs) -> Result<(), CliError> {
    if args.per_target == 0 || args.per_target > 4096 {
        return Err(format!("--per-target {} must be in 1–4096", args.per_target).into());
    }
    let model = super::common::load_model(urdf)?;
    let gripper = Gripper::load(&model)?;
    let config = MineConfig {
        data: args.data.clone(),
        models: args.models.clone().unwrap_or_else(default_models_dir),
        per_target: args.per_target,
        round: args.evaluator.clone().map_or(Round::First, Round::Second),
    };
    let mut bar = Progress::new("scenes");
    match mine(&config, &gripper, |d, t| bar.update(d, t))? {
        None => println!(
            "{}: already mined with these networks; nothing to do",
            args.data.display()
        ),
        Some(m) => println!(
            "{} targets: {} grasps ({} successful, {} colliding) in {:.0} s; wrote {}/{}",
            m.targets,
            m.grasps,
            m.successes,
            m.colliding,
            m.seconds,
            args.data.display(),
            config.round.record()
        ),
    }
    Ok(())
}
