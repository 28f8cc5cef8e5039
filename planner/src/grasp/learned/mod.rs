//! The learned cascade's runtime: networks trained by `training/run`, exported to ONNX in
//! `models/` with a manifest, loaded once with tract. The VAE sampler proposes grasps on the
//! target's points, the evaluator scores them, Metropolis–Hastings refines them, CollisionNet
//! scores the survivors against the scene crop.

pub mod cloud_input;
mod clouds;
pub mod encoder;
pub mod grouping;
pub mod manifest;
pub mod network;
pub mod refine;
pub mod sampler;
pub mod scorer;

use std::path::{Path, PathBuf};

pub use clouds::{Cloud, Clouds};
use manifest::Manifest;
use sampler::VaeSampler;
use scorer::Scorer;

use crate::error::Result;

/// Where the models are: `$CLUTCH_MODELS`, else the repository's `models/`.
pub fn default_models_dir() -> PathBuf {
    std::env::var_os("CLUTCH_MODELS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../models"))
}

/// The networks one planning method needs, loaded once.
#[derive(Debug, Default)]
pub struct Models {
    /// The VAE sampler on the target's points.
    pub sampler: Option<VaeSampler>,
    /// The grasp evaluator P(S | X_o, g).
    pub evaluator: Option<Scorer>,
    /// CollisionNet P(C | X, g).
    pub collision_net: Option<Scorer>,
    /// The single-stage P(S, ¬C | X, g) with the target mask.
    pub single_stage: Option<Scorer>,
    /// The instance-agnostic sampler on the scene crop.
    pub sampler_agnostic: Option<VaeSampler>,
    /// The instance-agnostic P(S, ¬C | X, g), no mask.
    pub single_stage_agnostic: Option<Scorer>,
}

/// A network a method needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Need {
    /// [`Models::sampler`].
    Sampler,
    /// [`Models::evaluator`].
    Evaluator,
    /// [`Models::collision_net`].
    CollisionNet,
    /// [`Models::single_stage`].
    SingleStage,
    /// [`Models::sampler_agnostic`].
    SamplerAgnostic,
    /// [`Models::single_stage_agnostic`].
    SingleStageAgnostic,
}

impl Need {
    /// The network's name in the manifest.
    pub fn name(self) -> &'static str {
        match self {
            Need::Sampler => "sampler",
            Need::Evaluator => "evaluator",
            Need::CollisionNet => "collision_net",
            Need::SingleStage => "single_stage",
            Need::SamplerAgnostic => "sampler_agnostic",
            Need::SingleStageAgnostic => "single_stage_agnostic",
        }
    }
}

impl Models {
    /// No networks (enough for the geometric methods).
    pub fn none() -> Models {
        Models::default()
    }

    /// Loads the networks in `needs` from `dir`.
    pub fn load(dir: &Path, needs: &[Need]) -> Result<Models> {
        let mut models = Models::none();
        if needs.is_empty() {
            return Ok(models);
        }
        let manifest = Manifest::load(dir)?;
        for need in needs {
            let name = need.name();
            match need {
                Need::Sampler => models.sampler = Some(VaeSampler::load(&manifest, name)?),
                Need::Evaluator => models.evaluator = Some(Scorer::load(&manifest, name)?),
                Need::CollisionNet => models.collision_net = Some(Scorer::load(&manifest, name)?),
                Need::SingleStage => models.single_stage = Some(Scorer::load(&manifest, name)?),
                Need::SamplerAgnostic => {
                    models.sampler_agnostic = Some(VaeSampler::load(&manifest, name)?)
                }
                Need::SingleStageAgnostic => {
                    models.single_stage_agnostic = Some(Scorer::load(&manifest, name)?)
                }
            }
        }
        Ok(models)
    }
}
