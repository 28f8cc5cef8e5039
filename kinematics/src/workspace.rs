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
