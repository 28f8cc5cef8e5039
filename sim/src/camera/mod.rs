//! The wrist camera: ray-cast depth and instance masks of a scene, a depth-noise model,
//! the paper's corrupted masks, and the files a render writes.

pub mod files;
pub mod masks;
pub mod noise;
pub mod render;

pub use render::{Frame, RenderScene};
