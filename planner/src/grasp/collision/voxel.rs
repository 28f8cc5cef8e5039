//! The voxel collision baseline: 100 farthest-point samples of each observed object, each a
//! 2 cm cube, and the table plane; a grasp collides when the open hand's mesh intersects any
//! of them. With or without the target's own cubes.

use kinematics::camera::LabelImage;
use kinematics::collision::ShapeObstacles;
use kinematics::gripper::{Grasp, Gripper};
use nalgebra::{Isometry3, Translation3, Unit};
use parry3d::shape::{HalfSpace, SharedShape};
use perception::cloud::LabeledCloud;
use perception::fps::farthest_point_sampling;
use perception::plane::Plane;

/// The voxel checker built from one observation.
#[derive(Debug, Clone)]
pub struct VoxelChecker {
    clutter: ShapeObstacles,
    target: ShapeObstacles,
}

/// Settings of the voxel checker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VoxelConfig {
    /// Samples per object.
    pub samples_per_object: usize,
    /// Side of each cube (m).
    pub cube: f64,
    /// Clearance kept above the table plane (m).
    pub table_clearance: f64,
    /// Seed of the sampling.
    pub seed: u64,
}

impl Default for VoxelConfig {
    fn default() -> Self {
        Self {
            samples_per_object: 100,
            cube: 0.02,
            table_clearance: 0.005,
            seed: 0,
        }
    }
}

impl VoxelChecker {
    /// Cubes on every object of `cloud` (by label) and the table below `plane` (raised by the
    /// clearance); the cubes
    /// of `target` are kept apart.
    pub fn new(cloud: &LabeledCloud, target: u16, plane: &Plane, config: &VoxelConfig) -> Self {
        let mut clutter = ShapeObstacles::new();
        let mut target_cubes = ShapeObstacles::new();
        push_table(&mut clutter, plane, config.table_clearance);
        let mut labels: Vec<u16> = cloud
            .labels
            .iter()
            .copied()
            .filter(|l| LabelImage::object_index(*l).is_some())
            .collect();
        labels.sort_unstable();
        labels.dedup();
        let half = 0.5 * config.cube;
        for label in labels {
            let points = cloud.with_label(label);
            for i in farthest_point_sampling(
                &points,
                config.samples_per_object.min(points.len()),
                config.seed,
            ) {
                let p = points[i].cast::<f64>();
                let cube = SharedShape::cuboid(half, half, half);
                let pose = Isometry3::translation(p.x, p.y, p.z);
                if label == target {
                    target_cubes.push(pose, cube);
                } else {
                    clutter.push(pose, cube);
                }
            }
        }
        Self {
            clutter,
            target: target_cubes,
        }
    }

    /// 1 when the open hand at `grasp` touches a cube (of the target too if
    /// `include_target`) or the table, else 0.
    pub fn collision(&self, gripper: &Gripper, grasp: &Grasp, include_target: bool) -> f64 {
        let hit = gripper.collides(grasp, &self.clutter)
            || (include_target && gripper.collides(grasp, &self.target));
        if hit { 1.0 } else { 0.0 }
    }
}

/// Adds the table under `plane`, its top raised by `clearance` (m), to `obstacles` as a
/// half-space.
pub fn push_table(obstacles: &mut ShapeObstacles, plane: &Plane, clearance: f64) {
    let n = plane.normal.cast::<f64>();
    let on_plane = n * (plane.d as f64 + clearance);
    // parry's half-space keeps its inside below the plane (normal pointing out of it).
    obstacles.push(
        Isometry3::from_parts(
            Translation3::from(on_plane),
            nalgebra::UnitQuaternion::identity(),
        ),
        SharedShape::new(HalfSpace::new(Unit::new_normalize(n))),
    );
}
