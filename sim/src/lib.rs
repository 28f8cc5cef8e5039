//! The simulated world the controller sees: the object library, clutter scenes and their
//! files, and the wrist camera's rendering.

pub mod camera;
pub mod error;
pub mod grasps;
pub mod hand;
pub mod npy;
pub mod objects;
mod pipeline;
pub mod scene;
pub mod world;

pub use error::{Result, SimError};
pub use scene::Scene;
