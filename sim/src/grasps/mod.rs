//! Ground-truth grasps: candidates sampled on an object's mesh, labelled by physics trials,
//! with hard negatives, cached per mesh; and their collision labels in a scene.

pub mod closure;
pub mod label;
pub mod physics;
pub mod sampler;
pub mod scene_labels;

use std::path::Path;

use physics::PhysicalObject;

use crate::error::Result;
use crate::objects::MeshSpec;

impl PhysicalObject {
    /// The object of shape `spec` (resolved against `base`) as the physics sees it: its
    /// convex pieces ([`MeshSpec::convex_pieces`]), mass and friction.
    pub fn of(spec: &MeshSpec, base: &Path, mass: f64, friction: f64) -> Result<Self> {
        Ok(Self {
            pieces: spec.convex_pieces(base)?,
            mass,
            friction,
        })
    }
}
