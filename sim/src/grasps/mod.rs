//! Ground-truth grasps: candidates sampled on an object's mesh, labelled by physics trials,
//! with hard negatives, cached per mesh; and their collision labels in a scene.

pub mod label;
pub mod physics;
pub mod sampler;
pub mod scene_labels;

use kinematics::collision::mesh::{DecompositionParams, TriangleMesh, convex_decomposition};

use physics::PhysicalObject;

impl PhysicalObject {
    /// The object as convex pieces of its mesh (V-HACD, enclosing the surface).
    pub fn from_mesh(mesh: &TriangleMesh, mass: f64, friction: f64) -> Self {
        Self {
            pieces: convex_decomposition(mesh, &DecompositionParams::default()),
            mass,
            friction,
        }
    }
}
