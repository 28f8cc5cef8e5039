//! Grasp planning (samplers, evaluators, refinement, collision scorers, blocker ranking) and motion (IK choice, trajectories, Cartesian segments, path checks).
//!
//! This crate's contents arrive with its issue; see docs/ARCHITECTURE.md for its place.
