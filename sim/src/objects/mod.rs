//! The object library: procedural families with seeded random shapes that the Franka Hand
//! can grasp somewhere (some width under 8 cm) — the paper's categories, superquadrics,
//! polytopes, unions of primitives, extrusions, blobs and tori — and users' own OBJ meshes.

pub mod families;
pub mod procedural;
pub mod shapes;
mod spec;
mod validate;

pub use families::Family;
pub use spec::MeshSpec;

#[cfg(test)]
mod tests;
