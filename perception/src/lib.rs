//! From one observation to the point clouds the planner needs: depth + intrinsics + camera
//! pose → a labelled cloud in the base frame, the table plane by RANSAC, the target's cloud
//! and the scene crop around it, farthest-point sampling, the scene without object j (X̂_j),
//! Euclidean clustering into instance masks for cameras without a segmentation model, and
//! what the camera could not see (space behind the surfaces it saw).

pub mod cloud;
pub mod cluster;
pub mod crop;
pub mod error;
pub mod fps;
pub mod masks;
pub mod observation;
pub mod plane;
pub mod removal;
pub mod visibility;

pub use cloud::LabeledCloud;
pub use error::{PerceptionError, Result};
pub use plane::Plane;
