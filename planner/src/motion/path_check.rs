//! Path collision checks: the arm and hand swept densely along a motion against the scene
//! (the table, the clutter's voxel grid, the target), with the target allowed to touch the
//! fingers while they close in on it and carry it.

use kinematics::camera::LabelImage;
use kinematics::collision::{Obstacle, ShapeObstacles, VoxelGrid};
use kinematics::{ArmCollision, Link, LinkSet, PandaModel};
use nalgebra::Point3;
use perception::cloud::LabeledCloud;
use perception::plane::Plane;

use super::{Motion, SegmentKind};
use crate::error::{PlannerError, Result};
use crate::grasp::collision::voxel::push_table;

/// What the arm may not touch.
#[derive(Debug, Clone)]
pub struct SceneObstacles {
    /// Known shapes: the table and anything else modelled exactly.
    pub table: ShapeObstacles,
    /// Occupied voxels of everything in the scene except the target.
    pub clutter: VoxelGrid,
    /// Occupied voxels of the target, if there is one.
    pub target: Option<VoxelGrid>,
}

impl SceneObstacles {
    /// The scene as one observation shows it: the table under `plane`, and voxels of
    /// `voxel` metres over the observed points of the other objects and of `target`.
    pub fn observed(cloud: &LabeledCloud, plane: &Plane, target: u16, voxel: f64) -> Result<Self> {
        Self::observed_without(cloud, plane, target, None, voxel)
    }

    /// As [`SceneObstacles::observed`], with the object labelled `removed` (if any) gone:
    /// the scene as it would be once that object is picked out of the way.
    pub fn observed_without(
        cloud: &LabeledCloud,
        plane: &Plane,
        target: u16,
        removed: Option<u16>,
        voxel: f64,
    ) -> Result<Self> {
        let points = |keep: &dyn Fn(u16) -> bool| -> Vec<Point3<f64>> {
            cloud
                .points
                .iter()
                .zip(&cloud.labels)
                .filter(|(_, l)| keep(**l))
                .map(|(p, _)| p.cast::<f64>())
                .collect()
        };
        let mut table = ShapeObstacles::new();
        push_table(&mut table, plane, 0.0);
        let others =
            points(&|l| l != target && Some(l) != removed && LabelImage::object_index(l).is_some());
        Ok(Self {
            table,
            clutter: VoxelGrid::from_points(&others, voxel)?,
            target: Some(VoxelGrid::from_points(&points(&|l| l == target), voxel)?),
        })
    }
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
        // The base stands on the table; everything else must clear it.
        let above_base = LinkSet::ALL.without(LinkSet::of(Link::Link0));
        let mut t = 0.0;
        loop {
            let sp = motion.sample(t);
            let index = motion.segment_at(t).unwrap_or(0);
            let segment = motion.segments().get(index);
            let kind = segment.map_or(SegmentKind::Transit, |s| s.kind);
            let opening = segment.map_or(0.08, |s| s.opening);
            let poses = self.model.link_poses(&sp.q, opening);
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
            if let Some(target) = &scene.target {
                let links = match kind {
                    SegmentKind::Approach | SegmentKind::Lift => {
                        LinkSet::ALL.without(LinkSet::fingers())
                    }
                    SegmentKind::Transit | SegmentKind::Retreat => LinkSet::ALL,
                };
                if let Some(l) = placed.obstacle_collision(links, target) {
                    return Err(collide(format!("{} touches the target", l.urdf_name())));
                }
            }
            if t >= motion.duration() {
                return Ok(());
            }
            let speed = sp.dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let dt = if speed > 1e-9 {
                (self.max_joint_step / speed).min(0.02)
            } else {
                0.002
            };
            t = (t + dt.max(1e-4)).min(motion.duration());
        }
    }
}
