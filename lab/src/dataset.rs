//! `clutch dataset`: training data for the networks, written as .npy arrays that Python
//! reads with numpy alone (format in docs/dataset-format.md).
//!
//! Training scenes use seeds below [`crate::eval::EVAL_SEED_BASE`], so the evaluation's
//! objects are never trained on.

use std::path::{Path, PathBuf};

use kinematics::PandaModel;
use kinematics::camera::LabelImage;
use kinematics::cell::Cell;
use kinematics::gripper::{Grasp, Gripper};
use kinematics::observation::cell_observation;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use perception::cloud::depth_to_cloud;
use perception::observation::{TargetConfig, perceive_target};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sim::camera::masks::MaskCorruption;
use sim::camera::noise::DepthNoise;
use sim::camera::render::RenderScene;
use sim::grasps::label::{LabelConfig, LabelStats, Outcome, label_scene_object};
use sim::grasps::scene_labels::{label_in_scene, scene_obstacles};
use sim::npy;
use sim::objects::Family;
use sim::scene::generate::{GenerateConfig, generate};
use sim::scene::write_atomically;

use crate::LabError;

/// The dataset format version written into the manifest (2: the object families are
/// recorded, objects carry random masses and frictions).
pub const DATASET_FORMAT: u32 = 2;

/// What to export.
#[derive(Debug, Clone)]
pub struct DatasetConfig {
    /// Number of scenes.
    pub scenes: usize,
    /// Objects per scene.
    pub objects: usize,
    /// Seed: scene i uses seed `seed · 100000 + i`.
    pub seed: u64,
    /// The families objects are drawn from (those held out of training never are).
    pub families: Vec<Family>,
    /// This export's share of the scenes: shard i of n exports the scenes with index ≡ i
    /// (mod n) and writes its own manifest for `clutch dataset --merge`.
    pub shard: Shard,
    /// Free-space grasps per target for CollisionNet.
    pub free_space: usize,
    /// Ground-truth labelling.
    pub labels: LabelConfig,
    /// Output folder.
    pub out: PathBuf,
    /// The cell whose camera sees the scenes and whose table carries them.
    pub cell: Cell,
}

/// One share of an export that several machines split: the scenes whose index is `index`
/// modulo `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which share (0-based).
    pub index: usize,
    /// How many shares.
    pub count: usize,
}

impl Shard {
    /// The whole export in one share.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parses `i/N` (0 ≤ i < N).
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("{text:?}: a shard is i/N with 0 ≤ i < N, as in 0/4");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The scene indices of this share among `scenes`.
    pub fn scenes(&self, scenes: usize) -> Vec<usize> {
        (self.index..scenes).step_by(self.count).collect()
    }

    /// The manifest this share writes: `manifest.json` for a whole export, else
    /// `shards/manifest-i-of-N.json`.
    pub fn manifest(&self) -> PathBuf {
        if *self == Shard::WHOLE {
            PathBuf::from("manifest.json")
        } else {
            Path::new("shards").join(format!("manifest-{}-of-{}.json", self.index, self.count))
        }
    }
}

/// Grasp categories of the CollisionNet set.
#[derive(Debug, Clone, Copy)]
#[repr(u8)]
enum Category {
    Positive = 0,
    Negative = 1,
    HardNegative = 2,
    FreeSpace = 3,
}

/// One exported target, as listed in the manifest.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Entry {
    /// Folder of the target's arrays, relative to the dataset.
    pub dir: String,
    /// Seed of the scene.
    pub scene_seed: u64,
    /// The target's object id.
    pub object_id: u32,
    /// The target's label in `scene_labels.npy`.
    pub target_label: u16,
    /// Grasps in the arrays.
    pub grasps: usize,
    /// Of which successful on the isolated object.
    pub positives: usize,
    /// Of which colliding with the scene.
    pub colliding: usize,
}

/// What an export records in its manifest (`manifest.json`, or a shard's).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Manifest {
    /// [`DATASET_FORMAT`].
    pub format: u32,
    /// The export's seed.
    pub seed: u64,
    /// Scenes in the whole export.
    pub scenes: usize,
    /// Objects per scene.
    pub objects_per_scene: usize,
    /// The families the objects were drawn from, by name.
    pub families: Vec<String>,
    /// The share this manifest covers ([`Shard::WHOLE`] once merged).
    pub shard: Shard,
    /// Seconds the export took (summed over the shards once merged).
    pub seconds: f64,
    /// Ground-truth labelling: physics trials run, and candidates the force-closure test
    /// ruled out before any trial.
    pub labelling: LabelStats,
    /// The arrays of every target.
    pub files: Vec<String>,
    /// The targets.
    pub entries: Vec<Entry>,
}

/// The arrays every exported target has.
const FILES: [&str; 9] = [
    "object_points.npy",
    "scene_points.npy",
    "scene_labels.npy",
    "grasps.npy",
    "widths.npy",
    "success.npy",
    "collides.npy",
    "category.npy",
    "balanced_collision.npy",
];

/// Grasp poses as row-major 4 × 4 float32 matrices.
pub fn matrices(grasps: &[Grasp]) -> Vec<f32> {
    grasps
        .iter()
        .flat_map(|g| {
            let m = g.pose.to_homogeneous();
            (0..16).map(move |k| m[(k / 4, k % 4)] as f32)
        })
        .collect()
}

fn save(dir: &Path, name: &str, bytes: Vec<u8>) -> Result<(), LabError> {
    write_atomically(&dir.join(name), &bytes)?;
    Ok(())
}

/// A random grasp in the box `centre ± half`.
fn free_space_grasp(rng: &mut ChaCha8Rng, centre: &Vector3<f64>, half: f64) -> Grasp {
    let mut u = || rng.random_range(-1.0..1.0);
    let p = centre + Vector3::new(u() * half, u() * half, u() * half);
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(u(), u(), u(), u()));
    Grasp {
        pose: Isometry3::from_parts(Translation3::from(p), q),
        width: 0.08,
    }
}

/// Exports one scene; returns its manifest entries and what labelling its objects took.
fn export_scene(
    i: usize,
    config: &DatasetConfig,
    model: &PandaModel,
    gripper: &Gripper,
) -> Result<(Vec<Entry>, LabelStats), LabError> {
    let seed = config.seed * 100_000 + i as u64;
    if seed >= crate::eval::EVAL_SEED_BASE {
        return Err(
            format!("scene seed {seed} would fall in the held-out evaluation range").into(),
        );
    }
    let scene = generate(&GenerateConfig {
        families: config.families.clone(),
        table: config.cell.table().unwrap_or_default(),
        ..GenerateConfig::new(seed, config.objects)
    })?;
    let intrinsics = config.cell.intrinsics();
    let (_, camera) = cell_observation(model, &config.cell, &scene.table)?;
    let render = RenderScene::new(&scene)?;
    let mut frame = render.render(&intrinsics, &camera);
    DepthNoise::default().apply(&mut frame.depth, seed);
    MaskCorruption::default().apply(&mut frame.labels, &render, &intrinsics, &camera, seed);
    let cloud = depth_to_cloud(&frame.depth, Some(&frame.labels), &intrinsics, &camera)?;
    let target_cfg = TargetConfig {
        seed,
        ..TargetConfig::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut entries = Vec::new();
    let mut stats = LabelStats::default();
    for k in 0..scene.objects.len() {
        let label = LabelImage::object_label(k);
        let Ok(clouds) = perceive_target(&cloud, label, &target_cfg) else {
            continue; // Not visible (or merged away by the mask corruption).
        };
        let o = &scene.objects[k];
        let truth = label_scene_object(&scene, k, gripper, &config.labels)?;
        stats.add(&truth.stats);
        let placed = label_in_scene(&scene, k, &truth, gripper)?;
        let mut grasps: Vec<Grasp> = placed.iter().map(|g| g.grasp).collect();
        let mut success: Vec<u8> = placed
            .iter()
            .map(|g| (g.outcome == Outcome::Success) as u8)
            .collect();
        let mut collides: Vec<u8> = placed.iter().map(|g| g.collides as u8).collect();
        let mut category: Vec<u8> = placed
            .iter()
            .map(|g| match (g.outcome, g.hard_negative) {
                (Outcome::Success, _) => Category::Positive as u8,
                (_, true) => Category::HardNegative as u8,
                _ => Category::Negative as u8,
            })
            .collect();
        let others = scene_obstacles(&scene, Some(k))?;
        let centre = clouds.centroid.coords.cast::<f64>();
        let half = f64::from(target_cfg.crop_half_extents.x);
        for _ in 0..config.free_space {
            let g = free_space_grasp(&mut rng, &centre, half);
            collides.push(gripper.collides(&g, &others) as u8);
            grasps.push(g);
            success.push(0);
            category.push(Category::FreeSpace as u8);
        }
        // Balanced CollisionNet subset: per category as many colliding as free grasps.
        let mut balanced: Vec<i32> = Vec::new();
        for c in 0..4u8 {
            let of = |hit: u8| -> Vec<i32> {
                (0..grasps.len())
                    .filter(|&j| category[j] == c && collides[j] == hit)
                    .map(|j| j as i32)
                    .collect()
            };
            let (mut hit, mut free) = (of(1), of(0));
            let n = hit.len().min(free.len());
            for v in [&mut hit, &mut free] {
                for j in (1..v.len()).rev() {
                    v.swap(j, rng.random_range(0..=j));
                }
                balanced.extend_from_slice(&v[..n]);
            }
        }
        balanced.sort_unstable();
        let dir_name = format!("scene_{i:05}/object_{:03}", o.id);
        let dir = config.out.join(&dir_name);
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let pts = |p: &[nalgebra::Point3<f32>]| {
            p.iter().flat_map(|v| [v.x, v.y, v.z]).collect::<Vec<f32>>()
        };
        let m = grasps.len();
        save(
            &dir,
            "object_points.npy",
            npy::f32_array(&[clouds.object.len(), 3], &pts(&clouds.object)),
        )?;
        save(
            &dir,
            "scene_points.npy",
            npy::f32_array(&[clouds.scene.len(), 3], &pts(&clouds.scene.points)),
        )?;
        let labels: Vec<i32> = clouds.scene.labels.iter().map(|l| i32::from(*l)).collect();
        save(
            &dir,
            "scene_labels.npy",
            npy::i32_array(&[labels.len()], &labels),
        )?;
        save(
            &dir,
            "grasps.npy",
            npy::f32_array(&[m, 4, 4], &matrices(&grasps)),
        )?;
        let widths: Vec<f32> = grasps.iter().map(|g| g.width as f32).collect();
        save(&dir, "widths.npy", npy::f32_array(&[m], &widths))?;
        save(&dir, "success.npy", npy::u8_array(&[m], &success))?;
        save(&dir, "collides.npy", npy::u8_array(&[m], &collides))?;
        save(&dir, "category.npy", npy::u8_array(&[m], &category))?;
        save(
            &dir,
            "balanced_collision.npy",
            npy::i32_array(&[balanced.len()], &balanced),
        )?;
        entries.push(Entry {
            dir: dir_name,
            scene_seed: seed,
            object_id: o.id,
            target_label: label,
            grasps: m,
            positives: success.iter().filter(|s| **s == 1).count(),
            colliding: collides.iter().filter(|c| **c == 1).count(),
        });
    }
    Ok((entries, stats))
}

/// Exports the dataset (this config's shard of it) on every core, calling
/// `progress(done, total)` per scene; the manifest is written last.
pub fn export(
    config: &DatasetConfig,
    model: &PandaModel,
    gripper: &Gripper,
    progress: impl FnMut(usize, usize) + Send,
) -> Result<Manifest, LabError> {
    if let Some(f) = config.families.iter().find(|f| f.is_held_out()) {
        return Err(format!(
            "the {} family is held out of training: no dataset may contain it",
            f.name()
        )
        .into());
    }
    let started = std::time::Instant::now();
    std::fs::create_dir_all(&config.out).map_err(|e| format!("{}: {e}", config.out.display()))?;
    let scenes = config.shard.scenes(config.scenes);
    let per_scene = crate::parallel::map_indexed(
        scenes.len(),
        |k| export_scene(scenes[k], config, model, gripper),
        progress,
    )?;
    let mut entries = Vec::new();
    let mut labelling = LabelStats::default();
    for (e, stats) in per_scene {
        entries.extend(e);
        labelling.add(&stats);
    }
    let manifest = Manifest {
        format: DATASET_FORMAT,
        seed: config.seed,
        scenes: config.scenes,
        objects_per_scene: config.objects,
        families: config
            .families
            .iter()
            .map(|f| f.name().to_string())
            .collect(),
        shard: config.shard,
        seconds: started.elapsed().as_secs_f64(),
        labelling,
        files: FILES.map(String::from).to_vec(),
        entries,
    };
    write_manifest(&config.out, &manifest)?;
    Ok(manifest)
}

fn write_manifest(out: &Path, manifest: &Manifest) -> Result<(), LabError> {
    let path = out.join(manifest.shard.manifest());
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    }
    write_atomically(&path, serde_json::to_string_pretty(manifest)?.as_bytes())?;
    Ok(())
}

/// Merges the shards' manifests under `out/shards/` into `out/manifest.json`: every share
/// of one export must be there (the same seed, scenes, objects and families), each once.
pub fn merge(out: &Path) -> Result<Manifest, LabError> {
    let dir = out.join("shards");
    let listing = std::fs::read_dir(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut shards: Vec<Manifest> = Vec::new();
    for item in listing {
        let path = item.map_err(|e| format!("{}: {e}", dir.display()))?.path();
        if path.extension().is_none_or(|e| e != "json") {
            continue;
        }
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let m: Manifest = serde_json::from_str(&text)
            .map_err(|e| format!("{}: not a shard manifest: {e}", path.display()))?;
        shards.push(m);
    }
    shards.sort_by_key(|m| m.shard.index);
    let first = shards
        .first()
        .ok_or_else(|| format!("{}: no shard manifests", dir.display()))?
        .clone();
    let count = first.shard.count;
    for (k, m) in shards.iter().enumerate() {
        let same = m.format == first.format
            && m.seed == first.seed
            && m.scenes == first.scenes
            && m.objects_per_scene == first.objects_per_scene
            && m.families == first.families
            && m.shard.count == count;
        if !same {
            return Err(format!(
                "shard {}/{} was exported with other settings than shard {}/{count}",
                m.shard.index, m.shard.count, first.shard.index
            )
            .into());
        }
        if m.shard.index != k {
            return Err(format!("shard {k}/{count} is missing (or one is there twice)").into());
        }
    }
    if shards.len() != count {
        return Err(format!("{} of {count} shards are there", shards.len()).into());
    }
    let mut entries: Vec<Entry> = shards.iter().flat_map(|m| m.entries.clone()).collect();
    entries.sort_by(|a, b| a.dir.cmp(&b.dir));
    let mut labelling = LabelStats::default();
    for m in &shards {
        labelling.add(&m.labelling);
    }
    let merged = Manifest {
        shard: Shard::WHOLE,
        seconds: shards.iter().map(|m| m.seconds).sum(),
        labelling,
        entries,
        ..first
    };
    write_manifest(out, &merged)?;
    Ok(merged)
}
