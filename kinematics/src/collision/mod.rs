//! Collision geometry of the arm and hand: convex pieces of each link's collision mesh, posed
//! by forward kinematics, checked against each other (self-collision, adjacent links
//! ignored) and against obstacles (shapes, a voxel grid, or a point cloud with a margin).

pub mod mesh;
mod obj_text;
pub mod obstacles;
mod pieces;

use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::Isometry;
use parry3d::query;
use parry3d::shape::ConvexPolyhedron;

use crate::error::Result;
use crate::fk::LinkPoses;
use crate::model::{Link, PandaModel};
use mesh::{DecompositionParams, convex_decomposition, load_obj};
pub use obstacles::{Obstacle, PointCloudObstacle, ShapeObstacles, VoxelGrid};
pub use pieces::{ConvexPiece, PosedPiece};

/// A set of links, e.g. the ones to check against an obstacle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct LinkSet(u16);

impl LinkSet {
    /// No link.
    pub const EMPTY: LinkSet = LinkSet(0);
    /// Every link.
    pub const ALL: LinkSet = LinkSet((1 << Link::COUNT) - 1);

    /// The set holding just `link`.
    pub const fn of(link: Link) -> LinkSet {
        LinkSet(1 << link as u16)
    }

    /// The Franka Hand and both fingers.
    pub fn hand() -> LinkSet {
        Self::of(Link::Hand)
            .with(Link::LeftFinger)
            .with(Link::RightFinger)
    }

    /// The fingers alone.
    pub fn fingers() -> LinkSet {
        Self::of(Link::LeftFinger).with(Link::RightFinger)
    }

    /// This set with `link` added.
    pub const fn with(self, link: Link) -> LinkSet {
        LinkSet(self.0 | (1 << link as u16))
    }

    /// This set without the links of `other`.
    pub const fn without(self, other: LinkSet) -> LinkSet {
        LinkSet(self.0 & !other.0)
    }

    /// True when `link` is in the set.
    pub const fn contains(self, link: Link) -> bool {
        self.0 & (1 << link as u16) != 0
    }
}

/// The arm's and hand's collision geometry.
#[derive(Debug, Clone)]
pub struct ArmCollision {
    pieces: Vec<ConvexPiece>,
    ignored: [[bool; Link::COUNT]; Link::COUNT],
}

/// The link one level up the kinematic tree that has collision geometry.
fn parent(link: Link) -> Option<Link> {
    use Link::*;
    Some(match link {
        Link0 | Link8 | GraspTarget => return None,
        Link1 => Link0,
        Link2 => Link1,
        Link3 => Link2,
        Link4 => Link3,
        Link5 => Link4,
        Link6 => Link5,
        Link7 => Link6,
        // panda_link8 is a frame without geometry: the hand sits on link 7.
        Hand => Link7,
        LeftFinger | RightFinger => Hand,
    })
}

impl ArmCollision {
    /// Loads each link's collision meshes (with their URDF origin and scale) and splits them
    /// into convex pieces.
    pub fn load(model: &PandaModel, params: &DecompositionParams) -> Result<Self> {
        let mut pieces = Vec::new();
        for link in Link::ALL {
            for m in &model.collision[link.index()] {
                let mut mesh = load_obj(&m.file, m.scale.into())?;
                let origin = m.origin;
                for v in &mut mesh.vertices {
                    *v = origin * *v;
                }
                pieces.extend(
                    convex_decomposition(&mesh, params)
                        .into_iter()
                        .map(|shape| ConvexPiece { link, shape }),
                );
            }
        }
        let mut ignored = [[false; Link::COUNT]; Link::COUNT];
        for link in Link::ALL {
            ignored[link.index()][link.index()] = true;
            if let Some(p) = parent(link) {
                ignored[link.index()][p.index()] = true;
                ignored[p.index()][link.index()] = true;
            }
        }
        // The two fingers touch each other when the hand is closed; the URDF's coarse meshes
        // of link 5 overlap those of link 7 and the hand near q6 = 0, where the real arm
        // does not collide (MoveIt's Panda configuration disables the same pairs).
        for (a, b) in [
            (Link::LeftFinger, Link::RightFinger),
            (Link::Link5, Link::Link7),
            (Link::Link5, Link::Hand),
        ] {
            ignored[a.index()][b.index()] = true;
            ignored[b.index()][a.index()] = true;
        }
        Ok(Self { pieces, ignored })
    }

    /// Every convex piece, in the link frames.
    pub fn pieces(&self) -> &[ConvexPiece] {
        &self.pieces
    }

    /// True when the pair is never checked for self-collision (same or adjacent links, and
    /// the pairs listed in [`ArmCollision::load`]).
    pub fn is_ignored(&self, a: Link, b: Link) -> bool {
        self.ignored[a.index()][b.index()]
    }

    /// The pieces placed at `poses`, restricted to `links`.
    pub fn posed<'a>(
        &'a self,
        poses: &'a LinkPoses,
        links: LinkSet,
    ) -> impl Iterator<Item = PosedPiece<'a>> + 'a {
        self.pieces
            .iter()
            .filter(move |p| links.contains(p.link))
            .map(move |p| {
                let pose = *poses.get(p.link);
                PosedPiece {
                    link: p.link,
                    shape: &p.shape,
                    aabb: world_aabb(&p.shape, &pose),
                    pose,
                }
            })
    }

    /// Every piece placed at `poses`, for several checks of the one configuration.
    pub fn place<'a>(&'a self, poses: &'a LinkPoses) -> PlacedArm<'a> {
        PlacedArm {
            arm: self,
            pieces: self.posed(poses, LinkSet::ALL).collect(),
        }
    }

    /// The first pair of non-adjacent links that intersect, if any.
    pub fn self_collision(&self, poses: &LinkPoses) -> Option<(Link, Link)> {
        self.place(poses).self_collision()
    }

    /// The first link of `links` that touches `obstacle`, if any.
    pub fn obstacle_collision(
        &self,
        poses: &LinkPoses,
        links: LinkSet,
        obstacle: &dyn Obstacle,
    ) -> Option<Link> {
        self.posed(poses, links)
            .find(|p| obstacle.intersects(p))
            .map(|p| p.link)
    }
}

/// The arm's pieces placed at one configuration, their bounding boxes computed once.
#[derive(Debug, Clone)]
pub struct PlacedArm<'a> {
    arm: &'a ArmCollision,
    pieces: Vec<PosedPiece<'a>>,
}

impl PlacedArm<'_> {
    /// The first pair of non-adjacent links that intersect, if any.
    pub fn self_collision(&self) -> Option<(Link, Link)> {
        for (i, a) in self.pieces.iter().enumerate() {
            for b in &self.pieces[i + 1..] {
                if self.arm.is_ignored(a.link, b.link) || !a.aabb.intersects(&b.aabb) {
                    continue;
                }
                if query::intersection_test(&a.pose, a.shape, &b.pose, b.shape).unwrap_or(true) {
                    return Some((a.link, b.link));
                }
            }
        }
        None
    }

    /// The first link of `links` that touches `obstacle`, if any.
    pub fn obstacle_collision(&self, links: LinkSet, obstacle: &dyn Obstacle) -> Option<Link> {
        self.pieces
            .iter()
            .filter(|p| links.contains(p.link))
            .find(|p| obstacle.intersects(p))
            .map(|p| p.link)
    }
}

/// The world-frame bounding box of `shape` at `pose`: its vertices turned by the rotation
/// matrix (cheaper per vertex than the quaternion parry turns them by).
fn world_aabb(shape: &ConvexPolyhedron, pose: &Isometry<f64>) -> Aabb {
    let r = pose.rotation.to_rotation_matrix();
    let r = r.matrix();
    let mut lo = nalgebra::Vector3::repeat(f64::INFINITY);
    let mut hi = nalgebra::Vector3::repeat(f64::NEG_INFINITY);
    for v in shape.points() {
        let w = r * v.coords;
        lo = lo.inf(&w);
        hi = hi.sup(&w);
    }
    let t = pose.translation.vector;
    Aabb::new((lo + t).into(), (hi + t).into())
}
