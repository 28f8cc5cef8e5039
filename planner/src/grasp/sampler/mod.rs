//! Grasp samplers: proposals on the target's points.

pub mod surface_normal;

pub use surface_normal::SurfaceNormalSampler;
