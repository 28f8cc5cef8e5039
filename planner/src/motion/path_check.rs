//! Path collision checks: the arm and hand swept densely along a motion against the scene
//! (the table, the clutter's voxel grid, the target), with the target allowed to touch the
//! fingers while they close in on it and lift it, and swept with the hand as it is carried.

use kinematics::camera::LabelImage;
use kinematics::collision::{Obstacle, PosedPiece, ShapeObstacles, VoxelGrid};
use kinematics::{ArmCollision, JointVector, Link, LinkSet, PandaModel};
use nalgebra::{Isometry3, Point3};
use parry3d::shape::{ConvexPolyhedron, Shape};
use perception::cloud::LabeledCloud;
use perception::plane::Plane;

use super::{Motion, SegmentKind};
use crate::error::{PlannerError, Result};
use crate::grasp::collision::voxel::push_table;
use crate::threads::{cores, in_shares};
use std::sync::atomic::{AtomicUsize, Ordering};

/// What the arm may not touch.
#[derive(Debug, Clone)]
pub struct SceneObstacles {
    /// Known shapes: the table and anything else modelled exactly.
    pub table: ShapeObstacles,
    /// Occupied voxels of everything in the scene except the target.
    pub clutter: VoxelGrid,
    /// Occupied voxels of the target, if there is one.
    pub target: Option<VoxelGrid>,
    /// The target's shape where it rests, world frame: the hull of its observed points and
    /// of their drop onto the table (the unseen side under them). It moves with the hand from
    /// the grasp on, and must clear the table and the clutter while carried.
    pub held: Option<ConvexPolyhedron>,
}

/// Most of the target's points the held object's hull is built from.
const HELD_POINTS: usize = 400;

impl SceneObstacles {
    /// The scene as one observation shows it: the table under `plane`, and voxels of
    /// `voxel` metres over the observed points of the other objects and of `target`.
    pub fn observed(cloud: &LabeledCloud, plane: &Plane, target: u16, voxel: f64) -> Result<Self> {
        let mut table = ShapeObstacles::new();
        push_table(&mut table, plane, 0.0);
        let own = labelled_points(cloud, &|l| l == target);
        Ok(Self {
            table,
            clutter: clutter(cloud, target, None, voxel)?,
            target: Some(VoxelGrid::from_points(&own, voxel)?),
            held: resting_hull(&own, plane),
        })
    }

    /// This scene (observed in `cloud` with `target` as the target) with the object labelled
    /// `removed` gone: the scene as it would be once that object is picked out of the way.
    /// Only the clutter is rebuilt.
    pub fn without(
        &self,
        cloud: &LabeledCloud,
        target: u16,
        removed: u16,
        voxel: f64,
    ) -> Result<Self> {
        Ok(Self {
            clutter: clutter(cloud, target, Some(removed), voxel)?,
            ..self.clone()
        })
    }
}

/// The points of `cloud` whose label `keep` accepts.
fn labelled_points(cloud: &LabeledCloud, keep: &dyn Fn(u16) -> bool) -> Vec<Point3<f64>> {
    cloud
        .points
        .iter()
        .zip(&cloud.labels)
        .filter(|(_, l)| keep(**l))
        .map(|(p, _)| p.cast::<f64>())
        .collect()
}

/// Voxels of `voxel` m over the objects of `cloud` other than `target` and `removed`.
fn clutter(
    cloud: &LabeledCloud,
    target: u16,
    removed: Option<u16>,
    voxel: f64,
) -> Result<VoxelGrid> {
    let others = labelled_points(cloud, &|l| {
        l != target && Some(l) != removed && LabelImage::object_index(l).is_some()
    });
    Ok(VoxelGrid::from_points(&others, voxel)?)
}

/// The hull of (at most [`HELD_POINTS`] of) `points` and of their projections onto `plane`;
/// None for points with no volume.
fn resting_hull(points: &[Point3<f64>], plane: &Plane) -> Option<ConvexPolyhedron> {
    let step = points.len().div_ceil(HELD_POINTS).max(1);
    let n = plane.normal.cast::<f64>();
    let hull: Vec<Point3<f64>> = points
        .iter()
        .step_by(step)
        .flat_map(|p| {
            let height = n.dot(&p.coords) - f64::from(plane.d);
            [*p, p - n * height]
        })
        .collect();
    ConvexPolyhedron::from_convex_hull(&hull)
}

/// Sweeps a motion through the scene.
#[derive(Debug, Clone, Copy)]
pub struct PathChecker<'a> {
    model: &'a PandaModel,
    arm: &'a ArmCollision,
    /// Largest joint displacement between checked configurations (rad).
    pub max_joint_step: f64,
}

impl<'a> PathChecker<'a> {
    /// A checker with a 0.01 rad sweep resolution (≤ 1 cm at the hand).
    pub fn new(model: &'a PandaModel, arm: &'a ArmCollision) -> Self {
        Self {
            model,
            arm,
            max_joint_step: 0.01,
        }
    }

    /// The first collision along `motion`, as an error naming segment, time and links.
    pub fn check(&self, motion: &Motion, scene: &SceneObstacles) -> Result<()> {
        self.check_from(motion, scene, 0.0)
    }

    /// As [`PathChecker::check`], from `t` (s) into `motion` on: the rest of a motion whose
    /// beginning passed already.
    pub fn check_from(&self, motion: &Motion, scene: &SceneObstacles, from: f64) -> Result<()> {
        let samples = samples(motion, from, self.max_joint_step);
        // The hand at the grasp: the held object keeps its pose relative to it.
        let grasp_hand = motion
            .segments()
            .iter()
            .rfind(|s| s.kind == SegmentKind::Approach)
            .map(|s| self.model.hand_pose(s.goal()));
        // The samples checked on the cores, a stretch of the motion each; the earliest
        // collision is the one reported, as a check from start to end finds it, and a stretch
        // stops as soon as an earlier one has found a collision.
        let earliest = AtomicUsize::new(usize::MAX);
        let found = in_shares(
            &samples,
            cores(),
            MIN_SHARE,
            "the path check",
            |first, part| {
                for (t, q) in part {
                    if earliest.load(Ordering::Relaxed) < first {
                        return Ok(None);
                    }
                    if let Err(e) = self.collision_at(motion, scene, *t, q, grasp_hand.as_ref()) {
                        earliest.fetch_min(first, Ordering::Relaxed);
                        return Ok(Some(e));
                    }
                }
                Ok(None)
            },
        )?;
        match found.into_iter().flatten().next() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }

    /// The arm at `q`, time `t` of `motion`, against `scene` (the hand at the grasp
    /// `grasp_hand`, if the motion has one): the first collision found.
    fn collision_at(
        &self,
        motion: &Motion,
        scene: &SceneObstacles,
        t: f64,
        q: &JointVector,
        grasp_hand: Option<&Isometry3<f64>>,
    ) -> Result<()> {
        // The base stands on the table; everything else must clear it.
        let above_base = LinkSet::ALL.without(LinkSet::of(Link::Link0));
        let index = motion.segment_at(t).unwrap_or(0);
        let segment = motion.segments().get(index);
        let kind = segment.map_or(SegmentKind::Transit, |s| s.kind);
        let opening = segment.map_or(0.08, |s| s.opening);
        let poses = self.model.link_poses(q, opening);
        let placed = self.arm.place(&poses);
        let collide = |what: String| PlannerError::Collision {
            segment: kind.name().into(),
            time: t,
            what,
        };
        if let Some((a, b)) = placed.self_collision() {
            return Err(collide(format!(
                "{} touches {}",
                a.urdf_name(),
                b.urdf_name()
            )));
        }
        let checks: [(&dyn Obstacle, LinkSet, &str); 2] = [
            (&scene.table, above_base, "the table"),
            (&scene.clutter, LinkSet::ALL, "the clutter"),
        ];
        for (obstacle, links, name) in checks {
            if let Some(l) = placed.obstacle_collision(links, obstacle) {
                return Err(collide(format!("{} touches {name}", l.urdf_name())));
            }
        }
        let target_links = match kind {
            SegmentKind::Approach | SegmentKind::Lift => {
                Some(LinkSet::ALL.without(LinkSet::fingers()))
            }
            SegmentKind::Transit | SegmentKind::Retreat => Some(LinkSet::ALL),
            // The target is in the hand, or gone: not where it was seen.
            SegmentKind::Carry | SegmentKind::Return => None,
        };
        if let (Some(target), Some(links)) = (&scene.target, target_links)
            && let Some(l) = placed.obstacle_collision(links, target)
        {
            return Err(collide(format!("{} touches the target", l.urdf_name())));
        }
        if let (SegmentKind::Carry, Some(held), Some(at_grasp)) = (kind, &scene.held, grasp_hand) {
            let pose = *poses.get(Link::Hand) * at_grasp.inverse();
            let piece = PosedPiece {
                link: Link::Hand,
                shape: held,
                pose,
                aabb: held.compute_aabb(&pose),
            };
            let checks: [(&dyn Obstacle, &str); 2] =
                [(&scene.table, "the table"), (&scene.clutter, "the clutter")];
            if let Some((_, name)) = checks.iter().find(|(o, _)| o.intersects(&piece)) {
                return Err(collide(format!("the held object touches {name}")));
            }
        }
        Ok(())
    }
}

/// Fewest samples worth a thread of their own.
const MIN_SHARE: usize = 64;

/// The times and configurations `motion` is checked at from `from` (s) on, densely enough
/// that no joint moves more than `max_joint_step` (rad) between two, and at its end.
fn samples(motion: &Motion, from: f64, max_joint_step: f64) -> Vec<(f64, JointVector)> {
    let mut out = Vec::new();
    let mut t = from.clamp(0.0, motion.duration());
    loop {
        let sp = motion.sample(t);
        out.push((t, sp.q));
        if t >= motion.duration() {
            return out;
        }
        let speed = sp.dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let dt = if speed > 1e-9 {
            (max_joint_step / speed).min(0.02)
        } else {
            0.002
        };
        t = (t + dt.max(1e-4)).min(motion.duration());
    }
}
