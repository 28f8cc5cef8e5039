//! `clutch dataset`: export training data for the networks.

use std::path::{Path, PathBuf};

use clap::Args;
use kinematics::gripper::Gripper;
use sim::grasps::label::LabelConfig;
use sim::grasps::sampler::SamplerConfig;

use super::CliError;
use super::progress::Progress;
use crate::dataset::{DatasetConfig, export};

/// `clutch dataset` arguments.
#[derive(Debug, Args)]
pub struct DatasetArgs {
    /// Number of training scenes.
    #[arg(long, default_value_t = 100)]
    scenes: usize,
    /// Objects per scene.
    #[arg(long, default_value_t = 6)]
    objects: usize,
    /// Seed: scene i uses seed `seed · 100000 + i` (below the evaluation range).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Antipodal contact pairs per object for the ground truth.
    #[arg(long, default_value_t = SamplerConfig::default().contact_pairs)]
    pairs: usize,
    /// Free-space grasps per target for CollisionNet.
    #[arg(long, default_value_t = 200)]
    free_space: usize,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

/// Runs `clutch dataset`.
pub fn run(urdf: Option<&Path>, args: &DatasetArgs) -> Result<(), CliError> {
    if args.scenes == 0 || args.objects == 0 || args.objects > 20 || args.seed >= 10 {
        return Err(format!(
            "--scenes {} must be ≥ 1, --objects {} in 1–20, --seed {} in 0–9 (higher seeds reach the held-out evaluation scenes)",
            args.scenes, args.objects, args.seed
        )
        .into());
    }
    let model = super::kin::load(urdf)?;
    let gripper = Gripper::load(&model)?;
    let config = DatasetConfig {
        scenes: args.scenes,
        objects: args.objects,
        seed: args.seed,
        free_space: args.free_space,
        labels: LabelConfig {
            sampler: SamplerConfig {
                contact_pairs: args.pairs,
                ..SamplerConfig::default()
            },
            ..LabelConfig::default()
        },
        out: args.out.clone(),
    };
    let started = std::time::Instant::now();
    let mut bar = Progress::new("scenes");
    let entries = export(&config, &model, &gripper, |d, t| bar.update(d, t))?;
    let grasps: usize = entries.iter().map(|e| e.grasps).sum();
    let positives: usize = entries.iter().map(|e| e.positives).sum();
    let colliding: usize = entries.iter().map(|e| e.colliding).sum();
    println!(
        "{} targets from {} scenes: {grasps} grasps ({positives} successful, {colliding} colliding) in {:.0} s; wrote {}/manifest.json",
        entries.len(),
        args.scenes,
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}
