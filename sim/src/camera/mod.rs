//! The wrist camera: ray-cast depth and instance masks of a scene, a depth-noise model,
//! the paper's corrupted masks, the default observation pose, and the files a render writes.

pub mod files;
pub mod masks;
pub mod noise;
pub mod observation;
pub mod render;

pub use render::{Frame, RenderScene};
