//! The simulated world: object library, clutter scenes and files, wrist-camera rendering, grasp physics, ground-truth labels, training-data export.
//!
//! This crate's contents arrive with its issue; see docs/ARCHITECTURE.md for its place.
