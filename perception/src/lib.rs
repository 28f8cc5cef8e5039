//! Depth images to point clouds: table plane, instance masks, target crop, farthest-point sampling, the scene without object j, mask-free segmentation.
//!
//! This crate's contents arrive with its issue; see docs/ARCHITECTURE.md for its place.
