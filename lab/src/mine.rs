//! `clutch mine`: the VAE sampler's own proposals on the training targets, labelled in
//! physics, so that the evaluator learns the grasps the cascade will ask it about (format in
//! docs/dataset-format.md). The antipodal ground truth and its perturbations rarely show
//! the evaluator grasps that slip out in the shake; the sampler's proposals do.

use std::path::{Path, PathBuf};

use kinematics::gripper::{Grasp, Gripper};
use nalgebra::Point3;
use perception::cloud::LabeledCloud;
use planner::grasp::learned::cloud_input::centre_of;
use planner::grasp::learned::manifest::Manifest as ModelManifest;
use planner::grasp::learned::refine::Refinement;
use planner::grasp::learned::{Clouds, Models, Need};
use planner::grasp::quality::{BetweenFingers, GatePoints};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sim::grasps::physics::{TrialConfig, TrialOutcome};
use sim::grasps::scene_labels::{scene_obstacles, trial_on_table};
use sim::npy;
use sim::objects::Family;
use sim::scene::generate::{GenerateConfig, generate};
use sim::scene::write_atomically;

use crate::LabError;
use crate::dataset::matrices;

/// Which round of mining.
#[derive(Debug, Clone, PartialEq)]
pub enum Round {
    /// The raw proposals and their refinement up the geometric gate: `mined_*.npy`,
    /// `mined.json`.
    First,
    /// The proposals refined up the gated score of the evaluator in this models folder, as
    /// the planner refines them: `mined2_*.npy`, `mined2.json`.
    Second(PathBuf),
}

impl Round {
    /// The prefix of the round's arrays.
    pub fn prefix(&self) -> &'static str {
        match self {
            Round::First => "mined_",
            Round::Second(_) => "mined2_",
        }
    }

    /// The round's record, written last.
    pub fn record(&self) -> &'static str {
        match self {
            Round::First => "mined.json",
            Round::Second(_) => "mined2.json",
        }
    }
}

/// What to mine.
#[derive(Debug, Clone)]
pub struct MineConfig {
    /// A dataset written by `clutch dataset`; the mined arrays go next to its targets'.
    pub data: PathBuf,
    /// The models folder whose sampler proposes.
    pub models: PathBuf,
    /// Proposals per target.
    pub per_target: usize,
    /// Which round.
    pub round: Round,
}

/// What `mined.json` (`mined2.json`) records: the sampler (and evaluator) it came from and
/// how much was mined.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MinedManifest {
    /// sha256 of the sampler's decoder graph.
    pub sampler_sha256: String,
    /// sha256 of the evaluator's head graph whose score the second round climbs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub evaluator_sha256: Option<String>,
    /// Proposals per target asked for.
    pub per_target: usize,
    /// Targets mined.
    pub targets: usize,
    /// Labelled grasps written.
    pub grasps: usize,
    /// Of which lifted and held.
    pub successes: usize,
    /// Of which colliding with the table or another object.
    pub colliding: usize,
    /// Seconds spent.
    pub seconds: f64,
}

#[derive(Deserialize)]
struct DatasetEntry {
    dir: String,
    scene_seed: u64,
    target_label: u16,
}

#[derive(Deserialize)]
struct DatasetManifest {
    format: u32,
    objects_per_scene: usize,
    #[serde(default)]
    families: Vec<String>,
    entries: Vec<DatasetEntry>,
}

fn points(dir: &Path, name: &str) -> Result<Vec<Point3<f32>>, LabError> {
    let path = dir.join(name);
    let a = npy::read(&path)?;
    let v = a
        .as_f32()
        .ok_or_else(|| format!("{}: not float32", path.display()))?;
    Ok(v.chunks_exact(3)
        .map(|p| Point3::new(p[0], p[1], p[2]))
        .collect())
}

fn labels(dir: &Path, name: &str) -> Result<Vec<u16>, LabError> {
    let path = dir.join(name);
    let a = npy::read(&path)?;
    let v = a
        .as_i32()
        .ok_or_else(|| format!("{}: not int32", path.display()))?;
    v.into_iter()
        .map(|l| u16::try_from(l).map_err(|_| format!("{}: label {l}", path.display()).into()))
        .collect()
}

/// One scene's targets mined: (grasps, successes, colliding) written.
fn mine_scene(
    seed: u64,
    entries: &[&DatasetEntry],
    objects: usize,
    families: &[Family],
    config: &MineConfig,
    models: &Models,
    gripper: &Gripper,
) -> Result<(usize, usize, usize), LabError> {
    let sampler = models
        .sampler
        .as_ref()
        .ok_or("the sampler was not loaded")?;
    let evaluator = match config.round {
        Round::First => None,
        Round::Second(_) => Some(
            models
                .evaluator
                .as_ref()
                .ok_or("the evaluator was not loaded")?,
        ),
    };
    let scene = generate(&GenerateConfig {
        families: families.to_vec(),
        ..GenerateConfig::new(seed, objects)
    })?;
    let quality = BetweenFingers::default();
    let trial = TrialConfig::default();
    let mut totals = (0, 0, 0);
    for e in entries {
        let dir = config.data.join(&e.dir);
        let k = usize::from(e.target_label)
            .checked_sub(2)
            .filter(|k| *k < scene.objects.len())
            .ok_or_else(|| format!("{}: target label {} is no object", e.dir, e.target_label))?;
        let object = points(&dir, "object_points.npy")?;
        let gate_points = GatePoints::new(&object);
        let crop = LabeledCloud {
            points: points(&dir, "scene_points.npy")?,
            labels: labels(&dir, "scene_labels.npy")?,
        };
        let clouds = Clouds {
            object: &object,
            scene: &crop,
            target: e.target_label,
            centre: centre_of(&object),
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed * 64 + k as u64);
        let proposals = sampler.sample(&clouds, config.per_target, rng.random())?;
        let refinement = Refinement {
            seed: rng.random(),
            ..Refinement::default()
        };
        let mined: Vec<Grasp> = match evaluator {
            // Few raw proposals hold the object between the pads; the cascade's refinement
            // moves them there. The same chains, climbing the geometric score (the cascade's
            // gate) instead of the evaluator's, find the grasps the evaluator will be asked
            // about.
            None => {
                let score = |gs: &[Grasp]| -> planner::Result<Vec<f64>> {
                    Ok(gs.iter().map(|g| quality.score(g, &gate_points)).collect())
                };
                let (refined, _, _) = refinement.run(&proposals, &score(&proposals)?, 1, score)?;
                proposals.into_iter().chain(refined).collect()
            }
            // As the planner refines them: up the gated evaluator.
            Some(evaluator) => {
                let context = evaluator.context(&clouds)?;
                let score = |gs: &[Grasp]| context.gated(&quality, &gate_points, gs);
                refinement.run(&proposals, &score(&proposals)?, 1, score)?.0
            }
        };
        let others = scene_obstacles(&scene, Some(k))?;
        let mut grasps = Vec::new();
        let (mut success, mut collides) = (Vec::new(), Vec::new());
        for g in &mined {
            // As the cascade does: opened to fit, and only grasps the observed points do
            // not rule out (the evaluator is not asked about the others).
            let g = quality.preshape(g, &gate_points);
            if quality.score(&g, &gate_points) <= 0.0 {
                continue;
            }
            let outcome = trial_on_table(&scene, k, &g, gripper, &trial)?;
            success.push(u8::from(outcome == TrialOutcome::Success));
            collides.push(u8::from(gripper.collides(&g, &others)));
            grasps.push(g);
        }
        let m = grasps.len();
        let widths: Vec<f32> = grasps.iter().map(|g| g.width as f32).collect();
        let save = |name: &str, bytes: Vec<u8>| {
            write_atomically(
                &dir.join(format!("{}{name}", config.round.prefix())),
                &bytes,
            )
        };
        save("grasps.npy", npy::f32_array(&[m, 4, 4], &matrices(&grasps)))?;
        save("widths.npy", npy::f32_array(&[m], &widths))?;
        save("success.npy", npy::u8_array(&[m], &success))?;
        save("collides.npy", npy::u8_array(&[m], &collides))?;
        totals.0 += m;
        totals.1 += success.iter().filter(|s| **s == 1).count();
        totals.2 += collides.iter().filter(|c| **c == 1).count();
    }
    Ok(totals)
}

/// The sha256 of the `role` graph of the network `need` in `models`.
fn graph_sha(models: &Path, need: Need, role: &str) -> Result<String, LabError> {
    let manifest = ModelManifest::load(models)?;
    let entry = manifest.model(need.name())?;
    Ok(entry
        .files
        .get(role)
        .ok_or_else(|| format!("{}: {} has no {role}", models.display(), need.name()))?
        .sha256
        .clone())
}

/// Mines every target of the dataset on every core, calling `progress(done, total)` per
/// scene; the round's record is written last. Returns None when the dataset was already
/// mined in this round with the same networks and settings.
pub fn mine(
    config: &MineConfig,
    gripper: &Gripper,
    progress: impl FnMut(usize, usize) + Send,
) -> Result<Option<MinedManifest>, LabError> {
    let started = std::time::Instant::now();
    let path = config.data.join("manifest.json");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let dataset: DatasetManifest =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    if dataset.format != crate::dataset::DATASET_FORMAT {
        return Err(format!(
            "{}: dataset format {}, not {}: export it again with this clutch",
            path.display(),
            dataset.format,
            crate::dataset::DATASET_FORMAT
        )
        .into());
    }
    let families = dataset
        .families
        .iter()
        .map(|f| {
            Family::from_name(f).ok_or_else(|| format!("{}: unknown family {f:?}", path.display()))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let sha = graph_sha(&config.models, Need::Sampler, "decoder")?;
    let evaluator_sha = match &config.round {
        Round::First => None,
        Round::Second(dir) => Some(graph_sha(dir, Need::Evaluator, "head")?),
    };
    let record = config.data.join(config.round.record());
    if let Ok(old) = std::fs::read_to_string(&record)
        && let Ok(old) = serde_json::from_str::<MinedManifest>(&old)
        && old.sampler_sha256 == sha
        && old.evaluator_sha256 == evaluator_sha
        && old.per_target == config.per_target
    {
        return Ok(None);
    }
    // A half-updated dataset must not pass for a mined one.
    if record.exists() {
        std::fs::remove_file(&record).map_err(|e| format!("{}: {e}", record.display()))?;
    }
    let mut models = Models::load(&config.models, &[Need::Sampler])?;
    if let Round::Second(dir) = &config.round {
        models.evaluator = Models::load(dir, &[Need::Evaluator])?.evaluator;
    }
    let mut seeds: Vec<u64> = dataset.entries.iter().map(|e| e.scene_seed).collect();
    seeds.dedup();
    let per_scene = crate::parallel::map_indexed(
        seeds.len(),
        |i| {
            let of: Vec<&DatasetEntry> = dataset
                .entries
                .iter()
                .filter(|e| e.scene_seed == seeds[i])
                .collect();
            mine_scene(
                seeds[i],
                &of,
                dataset.objects_per_scene,
                &families,
                config,
                &models,
                gripper,
            )
        },
        progress,
    )?;
    let out = MinedManifest {
        sampler_sha256: sha,
        evaluator_sha256: evaluator_sha,
        per_target: config.per_target,
        targets: dataset.entries.len(),
        grasps: per_scene.iter().map(|t| t.0).sum(),
        successes: per_scene.iter().map(|t| t.1).sum(),
        colliding: per_scene.iter().map(|t| t.2).sum(),
        seconds: started.elapsed().as_secs_f64(),
    };
    write_atomically(&record, serde_json::to_string_pretty(&out)?.as_bytes())?;
    Ok(Some(out))
}
