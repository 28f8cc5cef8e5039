//! The work cell's table: where the objects stand, the robot's workspace above it.

use serde::{Deserialize, Serialize};

/// The table: an axis-aligned slab whose top is at `top_height`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table {
    /// Centre of the top face in x, y (m, world frame).
    pub center: [f64; 2],
    /// Extent along x and y (m).
    pub size: [f64; 2],
    /// Height of the top face (m).
    pub top_height: f64,
}

impl Default for Table {
    /// The simulated cell's table (cells/sim.toml): 0.6 × 0.8 m in front of the robot, top
    /// level with the robot's base.
    fn default() -> Self {
        crate::cell::Cell::sim()
            .table()
            .expect("cells/sim.toml gives its table (checked by kinematics' tests)")
    }
}
