//! Scene labels Ψ(g, x): each object's ground-truth grasps placed where the object stands
//! and marked colliding or not against the full scene state (every other object's true mesh
//! and the table).

use kinematics::collision::ShapeObstacles;
use kinematics::gripper::{Grasp, Gripper};
use nalgebra::Isometry3;
use parry3d::shape::SharedShape;

use super::label::{LabeledGrasp, ObjectGrasps, Outcome};
use crate::error::{Result, SimError};
use crate::scene::Scene;

/// Thickness of the table slab used for collision checks (m).
const TABLE_THICKNESS: f64 = 0.05;

/// One object's grasp in the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneGrasp {
    /// The grasp in the world.
    pub grasp: Grasp,
    /// Its label on the isolated object.
    pub outcome: Outcome,
    /// A perturbed positive that failed.
    pub hard_negative: bool,
    /// The open hand touches the table or another object.
    pub collides: bool,
}

impl SceneGrasp {
    /// A ground-truth positive that is reachable in this scene.
    pub fn is_free_positive(&self) -> bool {
        self.outcome == Outcome::Success && !self.collides
    }
}

/// The table and every object as exact shapes, optionally leaving one object out.
pub fn scene_obstacles(scene: &Scene, leave_out: Option<usize>) -> Result<ShapeObstacles> {
    let mut obstacles = ShapeObstacles::new();
    let t = &scene.table;
    obstacles.push(
        Isometry3::translation(
            t.center[0],
            t.center[1],
            t.top_height - 0.5 * TABLE_THICKNESS,
        ),
        SharedShape::cuboid(0.5 * t.size[0], 0.5 * t.size[1], 0.5 * TABLE_THICKNESS),
    );
    for i in 0..scene.objects.len() {
        if Some(i) == leave_out {
            continue;
        }
        let m = scene.world_mesh(i)?;
        let shape =
            SharedShape::trimesh(m.vertices, m.triangles).map_err(|e| SimError::Object {
                reason: format!("object {}: {e}", scene.objects[i].id),
            })?;
        obstacles.push(Isometry3::identity(), shape);
    }
    Ok(obstacles)
}

/// Places `labels` (of object `index`) in `scene` and checks each against the rest of it.
pub fn label_in_scene(
    scene: &Scene,
    index: usize,
    labels: &ObjectGrasps,
    gripper: &Gripper,
) -> Result<Vec<SceneGrasp>> {
    let others = scene_obstacles(scene, Some(index))?;
    let pose = scene.objects[index].pose.isometry();
    Ok(labels
        .grasps
        .iter()
        .map(|g: &LabeledGrasp| {
            let grasp = g.in_world(&pose);
            SceneGrasp {
                grasp,
                outcome: g.outcome,
                hard_negative: g.hard_negative,
                collides: gripper.collides(&grasp, &others),
            }
        })
        .collect())
}

/// A grasp tried on object `index` where it stands: a collision of the open hand with the
/// table or another object fails it outright; otherwise the object is lifted and shaken in
/// physics. Success means lifted without touching anything else.
pub fn trial_in_scene(
    scene: &Scene,
    index: usize,
    grasp: &Grasp,
    gripper: &Gripper,
    config: &super::physics::TrialConfig,
) -> Result<super::physics::TrialOutcome> {
    let others = scene_obstacles(scene, Some(index))?;
    if gripper.collides(grasp, &others) {
        return Ok(super::physics::TrialOutcome::Blocked);
    }
    trial_on_table(scene, index, grasp, gripper, config)
}

/// A grasp tried on object `index` standing alone on the scene's table where it stands in
/// the scene (the other objects left out): lifted and shaken in physics.
pub fn trial_on_table(
    scene: &Scene,
    index: usize,
    grasp: &Grasp,
    gripper: &Gripper,
    config: &super::physics::TrialConfig,
) -> Result<super::physics::TrialOutcome> {
    let o = &scene.objects[index];
    let object = super::physics::PhysicalObject::of(&o.mesh, &scene.base, o.mass, o.friction)?;
    let t = &scene.table;
    let support = super::physics::Support::Table {
        center: t.center,
        size: t.size,
        top_height: t.top_height,
    };
    Ok(super::physics::run_trial(
        &object,
        &o.pose.isometry(),
        gripper,
        grasp,
        config,
        &support,
    ))
}
