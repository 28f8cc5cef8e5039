//! Collision geometry of the arm and hand: convex pieces of each link's collision mesh, posed
//! by forward kinematics, checked against each other (self-collision, adjacent links
//! ignored) and against obstacles (shapes, a voxel grid, or a point cloud with a margin).

pub mod mesh;
mod obj_text;
pub mod obstacles;
mod pieces;

use nalgebra::Vector3;
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::Isometry;
use parry3d::query;
use parry3d::shape::ConvexPolyhedron;
use std::cell::OnceCell;
use std::ops::Range;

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
    /// Each piece's box in its link frame: centre and half extents.
    local: Vec<(Vector3<f64>, Vector3<f64>)>,
    /// The pieces of one link lie side by side: each link's first piece and the end.
    spans: Vec<(Link, Range<usize>)>,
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
        let local = pieces
            .iter()
            .map(|p| {
                let b = p.shape.local_aabb();
                (b.center().coords, b.half_extents())
            })
            .collect();
        let mut spans: Vec<(Link, Range<usize>)> = Vec::new();
        for (i, p) in pieces.iter().enumerate() {
            match spans.last_mut() {
                Some((link, span)) if *link == p.link => span.end = i + 1,
                _ => spans.push((p.link, i..i + 1)),
            }
        }
        Ok(Self {
            pieces,
            local,
            spans,
            ignored,
        })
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
        let bounds: Vec<Aabb> = self
            .pieces
            .iter()
            .zip(&self.local)
            .map(|(p, (centre, half))| turned_box(poses.get(p.link), centre, half))
            .collect();
        let mut links = [Aabb::new_invalid(); Link::COUNT];
        for (p, b) in self.pieces.iter().zip(&bounds) {
            links[p.link.index()].merge(b);
        }
        PlacedArm {
            arm: self,
            poses,
            tight: vec![OnceCell::new(); bounds.len()],
            bounds,
            links,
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
        self.place(poses).obstacle_collision(links, obstacle)
    }
}

/// The arm's pieces placed at one configuration. Each piece's exact bounding box (its
/// vertices turned) is worked out only where a cheaper box around it, its link-frame box
/// turned, may touch an obstacle or meets another link's box: far from everything most pieces
/// never need it, and the answers are those of the exact boxes.
#[derive(Debug, Clone)]
pub struct PlacedArm<'a> {
    arm: &'a ArmCollision,
    poses: &'a LinkPoses,
    /// Each piece's link-frame box turned into the world: it holds the exact box.
    bounds: Vec<Aabb>,
    /// Each link's pieces' `bounds` merged.
    links: [Aabb; Link::COUNT],
    tight: Vec<OnceCell<Aabb>>,
}

impl PlacedArm<'_> {
    /// Piece `i` placed, with its exact box.
    fn piece(&self, i: usize) -> PosedPiece<'_> {
        let p = &self.arm.pieces[i];
        let pose = *self.poses.get(p.link);
        PosedPiece {
            link: p.link,
            shape: &p.shape,
            aabb: *self.tight[i].get_or_init(|| world_aabb(&p.shape, &pose)),
            pose,
        }
    }

    /// The first pair of non-adjacent links that intersect, if any: the pairs of pieces in
    /// the order of [`ArmCollision::pieces`], those whose links' boxes or own boxes miss
    /// each other passed over.
    pub fn self_collision(&self) -> Option<(Link, Link)> {
        let arm = self.arm;
        for (i, a) in arm.pieces.iter().enumerate() {
            let la = &self.links[a.link.index()];
            for (link, span) in &arm.spans {
                if span.end <= i + 1
                    || arm.is_ignored(a.link, *link)
                    || !la.intersects(&self.links[link.index()])
                {
                    continue;
                }
                for j in span.start.max(i + 1)..span.end {
                    if !self.bounds[i].intersects(&self.bounds[j]) {
                        continue;
                    }
                    let (pa, pb) = (self.piece(i), self.piece(j));
                    if pa.aabb.intersects(&pb.aabb)
                        && query::intersection_test(&pa.pose, pa.shape, &pb.pose, pb.shape)
                            .unwrap_or(true)
                    {
                        return Some((a.link, *link));
                    }
                }
            }
        }
        None
    }

    /// The first link of `links` that touches `obstacle`, if any (pieces in order, those out
    /// that cannot touch the obstacle passed over).
    pub fn obstacle_collision(&self, links: LinkSet, obstacle: &dyn Obstacle) -> Option<Link> {
        (0..self.arm.pieces.len())
            .filter(|&i| links.contains(self.arm.pieces[i].link))
            .filter(|&i| obstacle.may_touch(&self.bounds[i]))
            .find(|&i| obstacle.intersects(&self.piece(i)))
            .map(|i| self.arm.pieces[i].link)
    }
}

/// The world box around the link-frame box (`centre`, `half` extents) at `pose`, a
/// nanometre wider than rounding could make it: it holds the turned vertices' box.
fn turned_box(pose: &Isometry<f64>, centre: &Vector3<f64>, half: &Vector3<f64>) -> Aabb {
    let r = pose.rotation.to_rotation_matrix();
    let c = r * centre + pose.translation.vector;
    let h = r.matrix().abs() * half + Vector3::repeat(1e-9);
    Aabb::new((c - h).into(), (c + h).into())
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
