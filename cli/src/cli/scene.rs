//! `clutch scene gen`, `clutch scene check` and `clutch render`.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use kinematics::camera::LabelImage;
use kinematics::{IkConfig, IkSolver};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim::Scene;
use sim::camera::files::write_frame;
use sim::camera::masks::MaskCorruption;
use sim::camera::noise::DepthNoise;
use sim::camera::render::RenderScene;
use sim::objects::Family;
use sim::scene::generate::{GenerateConfig, generate};
use sim::scene::write_atomically;

use super::common::{CliError, Setup};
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
        #[command(flatten)]
        layout: super::common::LayoutArgs,
        /// Families to draw objects from, comma-separated: names, `training`, `held-out` or
        /// `all`.
        #[arg(long, default_value = "all")]
        families: String,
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

#[derive(Debug, Subcommand)]
pub enum ObjectsCommand {
    /// Write one seeded object of a family as a Wavefront OBJ mesh (and its scene-file
    /// shape as JSON) to look at.
    Gen {
        /// The family: box, cylinder, bottle, bowl, mug, superquadric, polytope, union,
        /// extrusion, blob or torus.
        #[arg(long)]
        family: String,
        /// Seed of the shape.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output OBJ file.
        #[arg(long)]
        out: PathBuf,
        /// Also write the shape as a scene file's `mesh` field (JSON) here.
        #[arg(long)]
        spec: Option<PathBuf>,
    },
}

/// Runs a `clutch objects` subcommand.
pub fn run_objects(command: &ObjectsCommand) -> Result<(), CliError> {
    let ObjectsCommand::Gen {
        family,
        seed,
        out,
        spec,
    } = command;
    let family = Family::from_name(family).ok_or_else(|| {
        format!(
            "--family {family:?}: one of {}",
            Family::ALL.map(Family::name).join(", ")
        )
    })?;
    let shape = family.sample(&mut ChaCha8Rng::seed_from_u64(*seed));
    let here = Path::new(".");
    let mesh = shape.mesh(here)?;
    let pieces = shape.convex_pieces(here)?.len();
    write_atomically(out, mesh.to_obj().as_bytes())?;
    if let Some(spec) = spec {
        write_atomically(spec, serde_json::to_string_pretty(&shape)?.as_bytes())?;
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for v in &mesh.vertices {
        for a in 0..3 {
            lo[a] = lo[a].min(v[a]);
            hi[a] = hi[a].max(v[a]);
        }
    }
    println!(
        "wrote {} ({} seed {seed}{}: {} vertices, {} triangles, {:.1} × {:.1} × {:.1} cm, {} convex piece{})",
        out.display(),
        family.name(),
        if family.is_held_out() {
            ", held out of training"
        } else {
            ""
        },
        mesh.vertices.len(),
        mesh.triangles.len(),
        100.0 * (hi[0] - lo[0]),
        100.0 * (hi[1] - lo[1]),
        100.0 * (hi[2] - lo[2]),
        pieces,
        if pieces == 1 { "" } else { "s" }
    );
    Ok(())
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
            layout,
            families,
            out,
        } => {
            let config = GenerateConfig {
                layout: layout.layout(),
                families: Family::parse_list(families).map_err(|e| format!("--families: {e}"))?,
                ..GenerateConfig::new(*seed, *objects)
            };
            let scene = generate(&config)?;
            scene.save(out)?;
            println!(
                "wrote {} ({} objects, {}, seed {seed})",
                out.display(),
                scene.objects.len(),
                config.layout.name()
            );
        }
        SceneCommand::Check { file } => {
            let scene = Scene::load(file)?;
            println!("{}: valid, {} objects", file.display(), scene.objects.len());
            for (i, o) in scene.objects.iter().enumerate() {
                let c = scene.object_centre(i)?;
                let kind = o.mesh.kind();
                println!(
                    "  id {:>3}  {:<12} at ({:.3}, {:.3}, {:.3})",
                    o.id, kind, c.x, c.y, c.z
                );
            }
        }
    }
    Ok(())
}

/// Runs `clutch render`.
pub fn run_render(setup: &Setup<'_>, args: &RenderArgs) -> Result<(), CliError> {
    let scene = Scene::load(&args.file)?;
    let model = setup.model()?;
    let cell = setup.cell.on_table(&scene.table);
    let intrinsics = cell.intrinsics();
    let mount = cell.mount();
    let q = match &args.q {
        Some(q) => model.limits.check_configuration(q)?,
        None => {
            let ik = IkSolver::new(model.clone(), model.limits, IkConfig::default())?;
            cell.observation_joints(&ik)?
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
