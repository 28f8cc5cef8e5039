//! Clutter scenes: the table and the objects on it, the JSON scene file (docs/scene-format.md)
//! with validation that names the field of any error, and generation (`generate`).

pub mod generate;

use std::path::{Path, PathBuf};

use kinematics::collision::mesh::TriangleMesh;
use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::objects::MeshSpec;

/// The scene file format version this code reads and writes.
pub const SCENE_VERSION: u32 = 1;

pub use kinematics::workspace::Table;

/// A pose as written in a scene file: position and quaternion (x, y, z, w).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Position (m, world frame).
    pub position: [f64; 3],
    /// Unit quaternion x, y, z, w.
    pub quaternion: [f64; 4],
}

impl PoseSpec {
    /// The pose as an isometry (the quaternion normalised).
    pub fn isometry(&self) -> Isometry3<f64> {
        let [x, y, z, w] = self.quaternion;
        Isometry3::from_parts(
            Translation3::from(self.position),
            UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
        )
    }

    /// The spec of an isometry.
    pub fn from_isometry(pose: &Isometry3<f64>) -> Self {
        let q = pose.rotation.coords;
        let t = pose.translation.vector;
        Self {
            position: [t.x, t.y, t.z],
            quaternion: [q.x, q.y, q.z, q.w],
        }
    }
}

/// One object in the scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneObject {
    /// The object's id, unique in the scene.
    pub id: u32,
    /// Its shape.
    pub mesh: MeshSpec,
    /// Its pose in the world frame.
    pub pose: PoseSpec,
    /// Mass (kg).
    pub mass: f64,
    /// Coulomb friction coefficient.
    pub friction: f64,
}

/// A table with objects on it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// File format version.
    pub version: u32,
    /// The table.
    pub table: Table,
    /// The objects.
    pub objects: Vec<SceneObject>,
    /// Folder that OBJ paths are relative to (the scene file's folder).
    #[serde(skip)]
    pub base: PathBuf,
}

fn scene_error(file: &str, field: impl Into<String>, reason: impl Into<String>) -> SimError {
    SimError::Scene {
        file: file.to_string(),
        field: field.into(),
        reason: reason.into(),
    }
}

impl Scene {
    /// Parses and validates a scene from JSON text; OBJ paths resolve against `base`.
    pub fn from_json(text: &str, base: &Path, file: &str) -> Result<Scene> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let mut scene: Scene = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let field = if path == "." {
                "(document)".to_string()
            } else {
                path
            };
            scene_error(file, field, e.into_inner().to_string())
        })?;
        scene.base = base.to_path_buf();
        scene.validate(file)?;
        Ok(scene)
    }

    /// An empty default table.
    pub fn empty() -> Scene {
        Scene {
            version: SCENE_VERSION,
            table: Table::default(),
            objects: Vec::new(),
            base: PathBuf::new(),
        }
    }

    /// Reads and validates a scene file.
    pub fn load(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path).map_err(|e| SimError::Io {
            file: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        Self::from_json(&text, &base, &path.display().to_string())
    }

    /// The scene as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("scenes serialise")
    }

    /// Writes the scene to `path` atomically (a temporary file renamed into place).
    pub fn save(&self, path: &Path) -> Result<()> {
        write_atomically(path, self.to_json().as_bytes())
    }

    /// Checks every field; the error names the first bad one by its JSON path.
    pub fn validate(&self, file: &str) -> Result<()> {
        if self.version != SCENE_VERSION {
            return Err(scene_error(
                file,
                "version",
                format!(
                    "{} is not the supported version {SCENE_VERSION}",
                    self.version
                ),
            ));
        }
        let t = &self.table;
        for (k, v) in t.size.iter().enumerate() {
            if !(v.is_finite() && *v > 0.0 && *v <= 10.0) {
                return Err(scene_error(
                    file,
                    format!("table.size[{k}]"),
                    format!("{v} must lie in (0, 10] m"),
                ));
            }
        }
        for (name, v) in [
            ("table.center[0]", t.center[0]),
            ("table.center[1]", t.center[1]),
            ("table.top_height", t.top_height),
        ] {
            if !v.is_finite() || v.abs() > 10.0 {
                return Err(scene_error(
                    file,
                    name,
                    format!("{v} must be finite and within 10 m"),
                ));
            }
        }
        let mut ids = std::collections::HashSet::new();
        for (i, o) in self.objects.iter().enumerate() {
            let at = |f: &str| format!("objects[{i}].{f}");
            if !ids.insert(o.id) {
                return Err(scene_error(
                    file,
                    at("id"),
                    format!("id {} is used twice", o.id),
                ));
            }
            o.mesh
                .validate(&self.base)
                .map_err(|(f, r)| scene_error(file, at(&format!("mesh.{f}")), r))?;
            for (k, v) in o.pose.position.iter().enumerate() {
                if !v.is_finite() || v.abs() > 10.0 {
                    return Err(scene_error(
                        file,
                        at(&format!("pose.position[{k}]")),
                        format!("{v} must be finite and within 10 m"),
                    ));
                }
            }
            let q = o.pose.quaternion;
            if !q.iter().all(|v| v.is_finite()) {
                return Err(scene_error(file, at("pose.quaternion"), "must be finite"));
            }
            let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
            if (norm - 1.0).abs() > 1e-3 {
                return Err(scene_error(
                    file,
                    at("pose.quaternion"),
                    format!("has norm {norm}, not 1"),
                ));
            }
            if !(o.mass.is_finite() && o.mass > 0.0 && o.mass <= 20.0) {
                return Err(scene_error(
                    file,
                    at("mass"),
                    format!("{} must lie in (0, 20] kg", o.mass),
                ));
            }
            if !(o.friction.is_finite() && (0.0..=5.0).contains(&o.friction)) {
                return Err(scene_error(
                    file,
                    at("friction"),
                    format!("{} must lie in [0, 5]", o.friction),
                ));
            }
            let mesh = self
                .world_mesh(i)
                .map_err(|e| scene_error(file, at("mesh"), e.to_string()))?;
            let lowest = mesh
                .vertices
                .iter()
                .map(|v| v.z)
                .fold(f64::INFINITY, f64::min);
            if lowest < t.top_height - 0.002 {
                return Err(scene_error(
                    file,
                    at("pose.position"),
                    format!(
                        "the object reaches {:.4} m, below the table top at {} m",
                        lowest, t.top_height
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The mesh of object `i` in its own frame.
    pub fn object_mesh(&self, i: usize) -> Result<TriangleMesh> {
        self.objects[i].mesh.mesh(&self.base)
    }

    /// The mesh of object `i` placed in the world.
    pub fn world_mesh(&self, i: usize) -> Result<TriangleMesh> {
        let mut mesh = self.object_mesh(i)?;
        let pose = self.objects[i].pose.isometry();
        for v in &mut mesh.vertices {
            *v = pose * *v;
        }
        Ok(mesh)
    }

    /// Index of the object with `id`.
    pub fn index_of(&self, id: u32) -> Option<usize> {
        self.objects.iter().position(|o| o.id == id)
    }

    /// The scene moved onto `table`: every object shifted by the offset between the tables'
    /// centres and tops, so that each stands where it stood relative to its table. An error
    /// when an object would then stand off the new table.
    pub fn placed_on(&self, table: &Table) -> Result<Scene> {
        let old = &self.table;
        let shift = [
            table.center[0] - old.center[0],
            table.center[1] - old.center[1],
            table.top_height - old.top_height,
        ];
        let mut moved = self.clone();
        moved.table = table.clone();
        for o in &mut moved.objects {
            for (p, d) in o.pose.position.iter_mut().zip(shift) {
                *p += d;
            }
        }
        for (i, o) in moved.objects.iter().enumerate() {
            let c = moved.object_centre(i)?;
            let inside = (c.x - table.center[0]).abs() < 0.5 * table.size[0]
                && (c.y - table.center[1]).abs() < 0.5 * table.size[1];
            if !inside {
                return Err(scene_error(
                    "(moved onto the cell's table)",
                    format!("objects[{i}] (id {})", o.id),
                    format!(
                        "stands at ({:.3}, {:.3}) m, off the table centred at ({}, {}) of {} × {} m",
                        c.x, c.y, table.center[0], table.center[1], table.size[0], table.size[1]
                    ),
                ));
            }
        }
        Ok(moved)
    }

    /// Centroid of object `i`'s world mesh vertices.
    pub fn object_centre(&self, i: usize) -> Result<Point3<f64>> {
        let mesh = self.world_mesh(i)?;
        let sum = mesh
            .vertices
            .iter()
            .fold(nalgebra::Vector3::zeros(), |a, v| a + v.coords);
        Ok(Point3::from(sum / mesh.vertices.len() as f64))
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder, so that a reader
/// never sees a half-written file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    kinematics::files::write_atomically(path, bytes).map_err(|e| SimError::Io {
        file: path.to_path_buf(),
        reason: e.to_string(),
    })
}
