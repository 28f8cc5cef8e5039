//! The convex pieces of the arm's collision geometry, in their link's frame and placed in the
//! world.

use parry3d::bounding_volume::Aabb;
use parry3d::math::Isometry;
use parry3d::shape::ConvexPolyhedron;

use crate::model::Link;

/// One convex piece of a link's collision geometry, in the link frame.
#[derive(Debug, Clone)]
pub struct ConvexPiece {
    /// The link it belongs to.
    pub link: Link,
    /// The piece, vertices in the link frame.
    pub shape: ConvexPolyhedron,
}

/// A convex piece placed in the world.
#[derive(Debug, Clone, Copy)]
pub struct PosedPiece<'a> {
    /// The link it belongs to.
    pub link: Link,
    /// The piece.
    pub shape: &'a ConvexPolyhedron,
    /// Its pose in the world.
    pub pose: Isometry<f64>,
    /// Its world-frame bounding box.
    pub aabb: Aabb,
}
