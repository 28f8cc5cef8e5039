//! `clutch dataset`: export training data for the networks.

use std::path::{Path, PathBuf};

use clap::Args;
use kinematics::gripper::Gripper;
use sim::grasps::label::LabelConfig;
use sim::grasps::sampler::SamplerConfig;

use super::common::CliError;
use super::progress::Progress;
use lab::dataset::{DatasetConfig, Manifest, Shard, export, merge};
use sim::objects::Family;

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
    /// Families to draw objects from, comma-separated (names or `training`); those held
    /// out of training are refused.
    #[arg(long, default_value = "training")]
    families: String,
    /// Export only share i of N of the scenes (0/4 … 3/4), for several machines to split
    /// one export; its manifest goes to OUT/shards/ for `--merge`.
    #[arg(long, value_name = "i/N")]
    shard: Option<String>,
    /// Merge the shards' manifests in OUT/shards/ into OUT/manifest.json (the scene folders
    /// copied into OUT first) instead of exporting.
    #[arg(long)]
    merge: bool,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
}

/// Prints what an export holds and what its labelling cost.
fn report(manifest: &Manifest, seconds: f64, out: &Path) {
    let entries = &manifest.entries;
    let grasps: usize = entries.iter().map(|e| e.grasps).sum();
    let positives: usize = entries.iter().map(|e| e.positives).sum();
    let colliding: usize = entries.iter().map(|e| e.colliding).sum();
    let l = &manifest.labelling;
    println!(
        "{} targets from {} scenes: {grasps} grasps ({positives} successful, {colliding} colliding) in {seconds:.0} s; wrote {}",
        entries.len(),
        entries
            .iter()
            .map(|e| e.scene_seed)
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
        out.join(manifest.shard.manifest()).display()
    );
    println!(
        "labelling: {} object grasps, {} physics trials, {} in the open hand, {} ruled out by force closure ({} trialled anyway: {} held)",
        l.grasps, l.trials, l.colliding, l.ruled_out, l.audited, l.audit_held
    );
}

/// Runs `clutch dataset`.
pub fn run(setup: &super::common::Setup<'_>, args: &DatasetArgs) -> Result<(), CliError> {
    let started = std::time::Instant::now();
    if args.merge {
        let manifest = merge(&args.out)?;
        report(&manifest, started.elapsed().as_secs_f64(), &args.out);
        return Ok(());
    }
    if args.scenes == 0 || args.objects == 0 || args.objects > 20 || args.seed >= 10 {
        return Err(format!(
            "--scenes {} must be ≥ 1, --objects {} in 1–20, --seed {} in 0–9 (higher seeds reach the held-out evaluation scenes)",
            args.scenes, args.objects, args.seed
        )
        .into());
    }
    let families = Family::parse_list(&args.families).map_err(|e| format!("--families: {e}"))?;
    let shard = match &args.shard {
        Some(text) => Shard::parse(text).map_err(|e| format!("--shard {e}"))?,
        None => Shard::WHOLE,
    };
    let model = setup.model()?;
    let gripper = Gripper::load(&model)?;
    let config = DatasetConfig {
        scenes: args.scenes,
        objects: args.objects,
        seed: args.seed,
        families,
        shard,
        free_space: args.free_space,
        labels: LabelConfig {
            sampler: SamplerConfig {
                contact_pairs: args.pairs,
                ..SamplerConfig::default()
            },
            ..LabelConfig::default()
        },
        out: args.out.clone(),
        cell: setup.cell.clone(),
    };
    let mut bar = Progress::new("scenes");
    let manifest = export(&config, &model, &gripper, |d, t| bar.update(d, t))?;
    report(&manifest, started.elapsed().as_secs_f64(), &args.out);
    Ok(())
}
