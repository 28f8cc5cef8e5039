//! `clutch grasps label`: ground-truth grasps of one object, labelled in physics.

use std::path::{Path, PathBuf};

use clap::Subcommand;
use kinematics::gripper::Gripper;
use sim::grasps::label::{LabelConfig, Outcome, label_object, label_object_cached};
use sim::grasps::sampler::SamplerConfig;
use sim::objects::MeshSpec;

use super::common::CliError;
use super::progress::Progress;

#[derive(Debug, Subcommand)]
pub enum GraspsCommand {
    /// Sample antipodal grasps on an object, label each with a physics trial, add hard
    /// negatives, and write them as JSON (object frame).
    Label {
        /// The object: an OBJ file, or a shape as JSON, e.g. '{"box":{"size":[0.05,0.05,0.1]}}'.
        #[arg(long)]
        object: String,
        /// Uniform scale of an OBJ file.
        #[arg(long, default_value_t = 1.0)]
        scale: f64,
        /// Antipodal contact pairs to sample (each gives approaches × depths grasps).
        #[arg(long, default_value_t = SamplerConfig::default().contact_pairs)]
        pairs: usize,
        /// Mass of the object (kg).
        #[arg(long, default_value_t = 0.15)]
        mass: f64,
        /// Friction coefficient of the object.
        #[arg(long, default_value_t = 0.8)]
        friction: f64,
        /// Seed of the sampling.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Label again even if the cache holds this object.
        #[arg(long)]
        no_cache: bool,
        /// Trial every candidate clear of the hand: no force-closure test first.
        #[arg(long)]
        no_closure: bool,
        /// Trial every N-th candidate the force-closure test rules out anyway, to measure
        /// the test (1: all of them; 0: none).
        #[arg(long, default_value_t = LabelConfig::default().audit_every)]
        audit_every: usize,
        /// Output file.
        #[arg(long)]
        out: PathBuf,
    },
}

/// The object as a mesh spec: an existing .obj path, or JSON.
fn parse_object(text: &str, scale: f64) -> Result<MeshSpec, CliError> {
    let path = Path::new(text);
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("obj"))
    {
        let abs = std::fs::canonicalize(path).map_err(|e| format!("--object {text}: {e}"))?;
        return Ok(MeshSpec::Obj { path: abs, scale });
    }
    serde_json::from_str(text).map_err(|e| {
        format!("--object {text}: neither an .obj file nor a shape in JSON ({e}); e.g. '{{\"cylinder\":{{\"radius\":0.03,\"height\":0.1}}}}'").into()
    })
}

/// Runs a `clutch grasps` subcommand.
pub fn run(urdf: Option<&Path>, command: &GraspsCommand) -> Result<(), CliError> {
    let GraspsCommand::Label {
        object,
        scale,
        pairs,
        mass,
        friction,
        seed,
        no_cache,
        no_closure,
        audit_every,
        out,
    } = command;
    let spec = parse_object(object, *scale)?;
    let base = Path::new(".");
    spec.validate(base)
        .map_err(|(field, reason)| format!("--object: {field}: {reason}"))?;
    let mass_ok = mass.is_finite() && *mass > 0.0 && *mass <= 20.0;
    let friction_ok = friction.is_finite() && (0.0..=5.0).contains(friction);
    if !(mass_ok && friction_ok) {
        return Err(format!(
            "--mass {mass} must lie in (0, 20] kg and --friction {friction} in [0, 5]"
        )
        .into());
    }
    let model = super::common::load_model(urdf)?;
    let gripper = Gripper::load(&model)?;
    let config = LabelConfig {
        sampler: SamplerConfig {
            contact_pairs: *pairs,
            ..SamplerConfig::default()
        },
        seed: *seed,
        closure: if *no_closure {
            None
        } else {
            LabelConfig::default().closure
        },
        audit_every: *audit_every,
        ..LabelConfig::default()
    };
    let mut bar = Progress::new("physics trials");
    let progress = |done, total| bar.update(done, total);
    let labels = if *no_cache {
        label_object(&spec, base, *mass, *friction, &gripper, &config, progress)?
    } else {
        label_object_cached(&spec, base, *mass, *friction, &gripper, &config, progress)?
    };
    labels.save(out)?;
    println!(
        "{} grasps: {} success, {} colliding, {} missed, {} dropped ({} hard negatives); wrote {}",
        labels.grasps.len(),
        labels.count(Outcome::Success),
        labels.count(Outcome::Colliding),
        labels.count(Outcome::Missed),
        labels.count(Outcome::Dropped),
        labels.grasps.iter().filter(|g| g.hard_negative).count(),
        out.display()
    );
    let s = labels.stats;
    println!(
        "{} physics trials; {} grasps in the open hand, {} ruled out by force closure ({} for no closure; {} trialled anyway: {} held, {} of them for no closure)",
        s.trials,
        s.colliding,
        s.ruled_out,
        s.no_closure,
        s.audited,
        s.audit_held,
        s.audit_held_no_closure
    );
    Ok(())
}
