//! Ground truth per object: antipodal candidates, the open-hand collision filter, the
//! force-closure test (candidates that cannot hold are ruled out without a trial, a sample
//! of them trialled anyway to measure the test), physics trials, hard negatives from
//! perturbed positives; cached per mesh.

use std::path::{Path, PathBuf};

use kinematics::gripper::{Grasp, Gripper};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::closure::{Closure, ClosureConfig, ClosureObject};
use super::physics::{PhysicalObject, Support, TrialConfig, TrialOutcome, run_trial};
use super::sampler::{SamplerConfig, antipodal_candidates};
use crate::error::{Result, SimError};
use crate::objects::MeshSpec;
use crate::scene::{PoseSpec, write_atomically};

/// The version of the physics' object model in the label cache's keys: labels cached under
/// an older one are computed again (2: exact convex pieces of the procedural shapes; 3: the
/// force-closure test and its statistics, pairs counted once a candidate is reachable, the
/// fingers pressing with the whole force and stiff contacts; 4: the finger motors' gains in
/// newtons, so that the fingers squeeze with the commanded force and not a tenth of it, and
/// fingers that turn with the palm; 5: 12 solver iterations, so that the fingers stay
/// parallel under the squeeze and a gripped object does not spin between them, and the
/// squeezing fingers held centred on the palm).
const PHYSICS_VERSION: u32 = 5;

/// How an object's grasps are labelled.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelConfig {
    /// The candidate sampler.
    pub sampler: SamplerConfig,
    /// The physics trial.
    pub trial: TrialConfig,
    /// Perturbations tried per positive to find hard negatives.
    pub hard_negative_tries: usize,
    /// Largest translation of a perturbation, per axis (m).
    pub perturb_translation: f64,
    /// Largest rotation of a perturbation about the grasp's x, y, z (rad).
    pub perturb_rotation: [f64; 3],
    /// The force-closure test that rules candidates out before their trial (None: every
    /// candidate clear of the hand is trialled).
    pub closure: Option<ClosureConfig>,
    /// Every how many ruled-out candidates one is trialled anyway, its trial's outcome its
    /// label (0: none), to measure how often the test rules out a grasp that holds.
    pub audit_every: usize,
    /// Seed.
    pub seed: u64,
}

impl Default for LabelConfig {
    fn default() -> Self {
        Self {
            sampler: SamplerConfig::default(),
            trial: TrialConfig::default(),
            hard_negative_tries: 2,
            perturb_translation: 0.03,
            perturb_rotation: [0.6, 0.2, 0.6],
            closure: Some(ClosureConfig::default()),
            audit_every: 10,
            seed: 0,
        }
    }
}

/// What labelling cost and saved.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct LabelStats {
    /// Grasps labelled (candidates and perturbations).
    pub grasps: usize,
    /// Of which the open hand already collided with the object (no trial needed).
    pub colliding: usize,
    /// Of which the force-closure test ruled out (no trial, unless audited): nothing between
    /// the pads, or contacts that cannot resist some wrench.
    pub ruled_out: usize,
    /// Of those, ruled out for contacts that cannot resist some wrench.
    #[serde(default)]
    pub no_closure: usize,
    /// Physics trials run.
    pub trials: usize,
    /// Ruled-out grasps trialled anyway.
    pub audited: usize,
    /// Of which the trial lifted and held the object: the test was wrong.
    pub audit_held: usize,
    /// Of those, ruled out for contacts that cannot resist some wrench.
    #[serde(default)]
    pub audit_held_no_closure: usize,
}

impl LabelStats {
    /// Adds `other`'s counts.
    pub fn add(&mut self, other: &LabelStats) {
        self.grasps += other.grasps;
        self.colliding += other.colliding;
        self.ruled_out += other.ruled_out;
        self.no_closure += other.no_closure;
        self.trials += other.trials;
        self.audited += other.audited;
        self.audit_held += other.audit_held;
        self.audit_held_no_closure += other.audit_held_no_closure;
    }
}

/// The label of one grasp.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Lifted and held through the shake.
    Success,
    /// The open hand intersects the object.
    Colliding,
    /// The fingers closed on nothing.
    Missed,
    /// The object slipped out.
    Dropped,
}

impl From<TrialOutcome> for Outcome {
    fn from(t: TrialOutcome) -> Self {
        match t {
            TrialOutcome::Success => Outcome::Success,
            TrialOutcome::Colliding | TrialOutcome::Blocked => Outcome::Colliding,
            TrialOutcome::Missed => Outcome::Missed,
            TrialOutcome::Dropped => Outcome::Dropped,
        }
    }
}

/// One labelled grasp in the object's frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LabeledGrasp {
    /// Grasp-frame pose in the object frame.
    pub pose: PoseSpec,
    /// Opening (m).
    pub width: f64,
    /// What the trial gave.
    pub outcome: Outcome,
    /// A perturbed positive that failed.
    pub hard_negative: bool,
}

impl LabeledGrasp {
    /// The grasp placed with the object at `object_pose`.
    pub fn in_world(&self, object_pose: &Isometry3<f64>) -> Grasp {
        Grasp {
            pose: object_pose * self.pose.isometry(),
            width: self.width,
        }
    }
}

/// An object's ground truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObjectGrasps {
    /// The object.
    pub object: MeshSpec,
    /// Mass and friction it was labelled with.
    pub mass: f64,
    /// Friction.
    pub friction: f64,
    /// Seed of the labelling.
    pub seed: u64,
    /// What the labelling cost and saved.
    #[serde(default)]
    pub stats: LabelStats,
    /// The grasps.
    pub grasps: Vec<LabeledGrasp>,
}

impl ObjectGrasps {
    /// The grasps with `outcome`.
    pub fn count(&self, outcome: Outcome) -> usize {
        self.grasps.iter().filter(|g| g.outcome == outcome).count()
    }

    /// The successful grasps.
    pub fn positives(&self) -> impl Iterator<Item = &LabeledGrasp> {
        self.grasps.iter().filter(|g| g.outcome == Outcome::Success)
    }

    /// Writes the labels as JSON, atomically.
    pub fn save(&self, path: &Path) -> Result<()> {
        write_atomically(
            path,
            serde_json::to_string(self)
                .expect("labels serialise")
                .as_bytes(),
        )
    }

    /// Reads labels written by [`ObjectGrasps::save`].
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| SimError::Io {
            file: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        serde_json::from_str(&text).map_err(|e| SimError::Io {
            file: path.to_path_buf(),
            reason: format!("not a grasp label file: {e}"),
        })
    }
}

/// A perturbation of `grasp` by up to `t` per axis and `r` about the grasp's own axes.
pub fn perturb(grasp: &Grasp, t: f64, r: [f64; 3], rng: &mut impl Rng) -> Grasp {
    let mut u = |a: f64| {
        if a > 0.0 {
            rng.random_range(-a..a)
        } else {
            0.0
        }
    };
    let shift = Translation3::new(u(t), u(t), u(t));
    let turn = UnitQuaternion::from_euler_angles(u(r[0]), u(r[1]), u(r[2]));
    Grasp {
        pose: grasp.pose * shift * turn,
        width: grasp.width,
    }
}

/// Labels the grasps of `spec` (resolved against `base`), calling `progress(done, total)`
/// after every trial.
pub fn label_object(
    spec: &MeshSpec,
    base: &Path,
    mass: f64,
    friction: f64,
    gripper: &Gripper,
    config: &LabelConfig,
    mut progress: impl FnMut(usize, usize),
) -> Result<ObjectGrasps> {
    let mesh = spec.mesh(base)?;
    let object = PhysicalObject::of(spec, base, mass, friction)?;
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let at = Isometry3::identity();
    let candidates = antipodal_candidates(
        &mesh,
        &config.sampler,
        |g| !object.collides_with_hand(&at, gripper, g),
        &mut rng,
    )?;
    let mut labeller = Labeller {
        object: &object,
        closure: ClosureObject::new(&object.pieces),
        // Rapier averages the two bodies' frictions at a contact.
        friction: 0.5 * (friction + config.trial.finger_friction),
        gripper,
        config,
        stats: LabelStats::default(),
    };
    let total = candidates.len();
    let mut grasps = Vec::with_capacity(total * 2);
    for (k, c) in candidates.iter().enumerate() {
        grasps.push(LabeledGrasp {
            pose: PoseSpec::from_isometry(&c.grasp.pose),
            width: c.grasp.width,
            outcome: labeller.label(&c.grasp, Some(c.clear)),
            hard_negative: false,
        });
        progress(k + 1, total);
    }
    let positives: Vec<Grasp> = grasps
        .iter()
        .filter(|g| g.outcome == Outcome::Success)
        .map(|g| g.in_world(&at))
        .collect();
    for p in positives {
        for _ in 0..config.hard_negative_tries {
            let g = perturb(
                &p,
                config.perturb_translation,
                config.perturb_rotation,
                &mut rng,
            );
            let outcome = labeller.label(&g, None);
            if outcome != Outcome::Success {
                grasps.push(LabeledGrasp {
                    pose: PoseSpec::from_isometry(&g.pose),
                    width: g.width,
                    outcome,
                    hard_negative: true,
                });
            }
        }
    }
    Ok(ObjectGrasps {
        object: spec.clone(),
        mass,
        friction,
        seed: config.seed,
        stats: labeller.stats,
        grasps,
    })
}

/// Labels grasps of one floating object: the open-hand check, the force-closure test, the
/// trial; counting what each step cost and saved.
struct Labeller<'a> {
    object: &'a PhysicalObject,
    closure: ClosureObject<'a>,
    friction: f64,
    gripper: &'a Gripper,
    config: &'a LabelConfig,
    stats: LabelStats,
}

impl Labeller<'_> {
    /// The label of `grasp`; `clear` says whether the open hand is known to be clear of the
    /// object already (the sampler checked it), None to check.
    fn label(&mut self, grasp: &Grasp, clear: Option<bool>) -> Outcome {
        let at = Isometry3::identity();
        self.stats.grasps += 1;
        let clear =
            clear.unwrap_or_else(|| !self.object.collides_with_hand(&at, self.gripper, grasp));
        if !clear {
            self.stats.colliding += 1;
            return Outcome::Colliding;
        }
        let ruled_out = match self
            .config
            .closure
            .as_ref()
            .map(|c| self.closure.test(grasp, self.friction, c))
        {
            Some(Closure::NoContact) => Some(Outcome::Missed),
            Some(Closure::Fails) => Some(Outcome::Dropped),
            Some(Closure::Antipodal | Closure::Holds(_) | Closure::Unknown) | None => None,
        };
        if let Some(outcome) = ruled_out {
            self.stats.ruled_out += 1;
            self.stats.no_closure += (outcome == Outcome::Dropped) as usize;
            let audit = self.config.audit_every > 0
                && self.stats.ruled_out.is_multiple_of(self.config.audit_every);
            if !audit {
                return outcome;
            }
            self.stats.audited += 1;
        }
        self.stats.trials += 1;
        let outcome: Outcome = run_trial(
            self.object,
            &at,
            self.gripper,
            grasp,
            &self.config.trial,
            &Support::Floating,
        )
        .into();
        if let (Some(reason), Outcome::Success) = (ruled_out, outcome) {
            self.stats.audit_held += 1;
            self.stats.audit_held_no_closure += (reason == Outcome::Dropped) as usize;
        }
        outcome
    }
}

/// Where the labels of `spec` under `config`, tried with `gripper`, are cached:
/// `$CLUTCH_CACHE` or `target/clutch-cache`, then `grasps/<hash>.json`.
pub fn cache_path(
    spec: &MeshSpec,
    config: &LabelConfig,
    mass: f64,
    friction: f64,
    gripper: &Gripper,
) -> PathBuf {
    let root = std::env::var_os("CLUTCH_CACHE")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/clutch-cache"));
    let key = format!(
        "{}|{config:?}|{mass}|{friction}|physics {PHYSICS_VERSION}|hand {:016x}",
        serde_json::to_string(spec).expect("specs serialise"),
        gripper.fingerprint()
    );
    root.join("grasps").join(format!(
        "{:016x}.json",
        kinematics::stable_hash::fnv1a(key.as_bytes())
    ))
}

/// [`label_object`] through the cache: labels are computed once per mesh and configuration.
pub fn label_object_cached(
    spec: &MeshSpec,
    base: &Path,
    mass: f64,
    friction: f64,
    gripper: &Gripper,
    config: &LabelConfig,
    progress: impl FnMut(usize, usize),
) -> Result<ObjectGrasps> {
    let path = cache_path(spec, config, mass, friction, gripper);
    if let Ok(hit) = ObjectGrasps::load(&path)
        && hit.object == *spec
    {
        return Ok(hit);
    }
    let labels = label_object(spec, base, mass, friction, gripper, config, progress)?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| SimError::Io {
            file: dir.to_path_buf(),
            reason: e.to_string(),
        })?;
    }
    labels.save(&path)?;
    Ok(labels)
}

/// The cached ground truth of object `index` of `scene`, with its mass and friction.
pub fn label_scene_object(
    scene: &crate::scene::Scene,
    index: usize,
    gripper: &Gripper,
    config: &LabelConfig,
) -> Result<ObjectGrasps> {
    let o = &scene.objects[index];
    label_object_cached(
        &o.mesh,
        &scene.base,
        o.mass,
        o.friction,
        gripper,
        config,
        |_, _| {},
    )
}
