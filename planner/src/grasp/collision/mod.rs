//! Collision scorers: how likely a grasp is to run the hand into the clutter.

pub mod voxel;

pub use voxel::VoxelChecker;
