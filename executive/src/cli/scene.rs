//! `clutch scene gen`, `clutch scene check` and `clutch render`.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use kinematics::camera::{Intrinsics, LabelImage};
use kinematics::{CameraMount, IkConfig, IkSolver};
use sim::Scene;
use sim::camera::files::write_frame;
use sim::camera::masks::MaskCorruption;
use sim::camera::noise::DepthNoise;
use sim::camera::observation::observation_configuration;
use sim::camera::render::RenderScene;
use sim::scene::generate::{GenerateConfig, generate};

use super::CliError;
use super::output::joints_line;

#[derive(Debug, Subcommand)]
pub enum SceneCommand {
    /// Generate a seeded clutter scene and write it as JSON.
    Gen {
        /// Seed of every random choice.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Number of objects.
        #[arg(long, default_value_t = 8)]
        objects: usize,
        /// Objects side by side and touching, as on a shelf.
        #[arg(long)]
        packed: bool,
        /// Output file.
        #[arg(long)]
        out: PathBuf,
    },
    /// Validate a scene file; any error names its field.
    Check {
        /// The scene file.
        file: PathBuf,
    },
}

/// `clutch render` arguments.
#[derive(Debug, Args)]
#[command(allow_negative_numbers = true)]
pub struct RenderArgs {
    /// The scene file.
    file: PathBuf,
    /// Arm configuration q1 … q7 (default: the observation pose).
    #[arg(long, num_args = 1.., value_name = "Q")]
    q: Option<Vec<f64>>,
    /// Output folder.
    #[arg(long)]
    out: PathBuf,
    /// Leave out the depth noise.
    #[arg(long)]
    no_noise: bool,
    /// Corrupt the masks as the paper's training data does.
    #[arg(long)]
    corrupt_masks: bool,
    /// Seed of the noise and the corruption.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// Runs a `clutch scene` subcommand.
pub fn run_scene(command: &SceneCommand) -> Result<(), CliError> {
    match command {
        SceneCommand::Gen {
            seed,
            objects,
            packed,
            out,
        } => {
            let config = GenerateConfig {
                packed: *packed,
                ..GenerateConfig::new(*seed, *objects)
            };
            let scene = generate(&config)?;
            scene.save(out)?;
            println!(
                "wrote {} ({} {} objects, seed {seed})",
                out.display(),
                scene.objects.len(),
                if *packed { "packed" } else { "loose" }
            );
        }
        SceneCommand::Check { file } => {
            let scene = Scene::load(file)?;
            println!("{}: valid, {} objects", file.display(), scene.objects.len());
            for (i, o) in scene.objects.iter().enumerate() {
                let c = scene.object_centre(i)?;
                let kind = serde_json::to_value(&o.mesh)?;
                let kind = kind
                    .as_object()
                    .and_then(|m| m.keys().next().cloned())
                    .unwrap_or_default();
                println!(
                    "  id {:>3}  {:<8} at ({:.3}, {:.3}, {:.3})",
                    o.id, kind, c.x, c.y, c.z
                );
            }
        }
    }
    Ok(())
}

/// Runs `clutch render`.
pub fn run_render(urdf: Option<&Path>, args: &RenderArgs) -> Result<(), CliError> {
    let scene = Scene::load(&args.file)?;
    let model = super::kin::load(urdf)?;
    let intrinsics = Intrinsics::d415();
    let mount = CameraMount::default();
    let q = match &args.q {
        Some(q) => model.limits.check_configuration(q)?,
        None => {
            let ik = IkSolver::new(model.clone(), model.limits, IkConfig::default())?;
            observation_configuration(&ik, &mount, &intrinsics, &scene.table)?
        }
    };
    let camera = mount.camera_pose(&model.hand_pose(&q));
    let render = RenderScene::new(&scene)?;
    let mut frame = render.render(&intrinsics, &camera);
    if !args.no_noise {
        DepthNoise::default().apply(&mut frame.depth, args.seed);
    }
    if args.corrupt_masks {
        MaskCorruption::default().apply(
            &mut frame.labels,
            &render,
            &intrinsics,
            &camera,
            args.seed,
        );
    }
    let files = write_frame(&args.out, &frame, &intrinsics, &camera, &scene)?;
    let seen = (0..scene.objects.len())
        .filter(|i| frame.labels.data.contains(&LabelImage::object_label(*i)))
        .count();
    println!("camera at q = {}", joints_line(&q));
    println!(
        "{} of {} objects visible; wrote:",
        seen,
        scene.objects.len()
    );
    for f in files {
        println!("  {}", f.display());
    }
    Ok(())
}
