//! models/manifest.json, written by `training/run`: what each network is, its files with
//! their sha256, input and output names, the grouping sizes and the gripper's points.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::grouping::GroupSpec;
use crate::error::{PlannerError, Result};

/// The manifest format this planner reads.
pub const MANIFEST_FORMAT: u32 = 1;

/// How to make the models again, said with every model error.
pub const REGENERATE: &str = "regenerate them with `training/run` (training/README.md)";

/// One ONNX input or output.
#[derive(Debug, Clone, Deserialize)]
pub struct TensorSpec {
    /// Its name in the graph.
    pub name: String,
    /// Its shape; `"m"` marks the grasp-batch axis.
    pub shape: Vec<serde_json::Value>,
    /// Element type (`float32`, `int64`).
    pub dtype: String,
}

/// One ONNX file of a network.
#[derive(Debug, Clone, Deserialize)]
pub struct GraphEntry {
    /// File name inside the models folder.
    pub file: String,
    /// sha256 of the file.
    pub sha256: String,
    /// Inputs, in order.
    pub inputs: Vec<TensorSpec>,
    /// Outputs, in order.
    pub outputs: Vec<TensorSpec>,
}

/// One trained network.
#[derive(Debug, Clone, Deserialize)]
pub struct ModelEntry {
    /// What it is.
    pub description: String,
    /// `object` (the target's points) or `scene` (the crop around it).
    pub cloud: String,
    /// Whether the scene points carry the target mask as a fourth feature.
    pub mask_feature: bool,
    /// Its graphs by role (`encoder`, `head`, `decoder`, `merged`).
    pub files: BTreeMap<String, GraphEntry>,
    /// Validation metrics on held-out scenes.
    pub validation: serde_json::Value,
}

/// The grouping of the two clouds.
#[derive(Debug, Clone, Copy, Deserialize)]
pub struct CloudGroups {
    /// Of the target's points.
    pub object: GroupSpec,
    /// Of the scene crop.
    pub scene: GroupSpec,
}

/// The parts of the training configuration the runtime needs.
#[derive(Debug, Clone, Deserialize)]
pub struct TrainingConfig {
    /// Grouping sizes.
    pub groups: CloudGroups,
}

/// The manifest of a models folder.
#[derive(Debug, Clone, Deserialize)]
pub struct Manifest {
    /// Format version.
    pub format: u32,
    /// Training configuration.
    pub config: TrainingConfig,
    /// Every network by name.
    pub models: BTreeMap<String, ModelEntry>,
    /// Folder the manifest was read from.
    #[serde(skip)]
    pub dir: PathBuf,
}

/// The error for a model file: what is wrong and how to regenerate it.
pub fn model_error(path: &Path, reason: impl std::fmt::Display) -> PlannerError {
    PlannerError::Model {
        path: path.display().to_string(),
        reason: format!("{reason}; {REGENERATE}"),
    }
}

impl Manifest {
    /// Reads `dir/manifest.json`.
    pub fn load(dir: &Path) -> Result<Manifest> {
        let path = dir.join("manifest.json");
        let text = std::fs::read_to_string(&path).map_err(|e| model_error(&path, e))?;
        let mut manifest: Manifest =
            serde_json::from_str(&text).map_err(|e| model_error(&path, e))?;
        if manifest.format != MANIFEST_FORMAT {
            return Err(model_error(
                &path,
                format!(
                    "format {} (this planner reads {MANIFEST_FORMAT})",
                    manifest.format
                ),
            ));
        }
        manifest.dir = dir.to_path_buf();
        Ok(manifest)
    }

    /// The network called `name`.
    pub fn model(&self, name: &str) -> Result<&ModelEntry> {
        self.models.get(name).ok_or_else(|| {
            model_error(
                &self.dir.join("manifest.json"),
                format!(
                    "no network {name:?} (it has {})",
                    self.models.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            )
        })
    }
}
