//! Settling placed objects on the table in rapier3d, into the scene at rest.

use nalgebra::{Isometry3, Point3, Translation3};
use rapier3d::prelude::*;

use super::super::{PoseSpec, SCENE_VERSION, Scene, SceneObject, Table};
use super::candidate::{Candidate, Placed};
use super::config::GenerateConfig;
use crate::error::{Result, SimError};

/// Drops the candidates at their body poses onto the table `t` in rapier3d until they rest
/// (or four seconds pass); each one's body pose then (its pieces carry the candidate's
/// rotation, the body the rest).
pub(super) fn drop_onto_table(
    t: &Table,
    placed: &[(&Candidate, Isometry3<f64>)],
) -> Result<Vec<Isometry3<f64>>> {
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let table = ColliderBuilder::cuboid(0.5 * t.size[0], 0.5 * t.size[1], 0.05)
        .translation(vector![t.center[0], t.center[1], t.top_height - 0.05])
        .friction(0.8)
        .build();
    colliders.insert(table);
    let mut handles = Vec::with_capacity(placed.len());
    for (c, pose) in placed {
        // The pieces are turned into the candidate's rotation; the body carries the pose.
        let body = RigidBodyBuilder::dynamic().pose(*pose).build();
        let h = bodies.insert(body);
        let volume: f64 = c.pieces.iter().map(|p| p.mass_properties(1.0).mass()).sum();
        let density = c.mass / volume.max(1e-12);
        for piece in &c.pieces {
            let turned: Vec<Point3<f64>> = piece.points().iter().map(|p| c.rotation * p).collect();
            let collider = ColliderBuilder::convex_hull(&turned)
                .ok_or_else(|| SimError::Object {
                    reason: "convex hull failed".into(),
                })?
                .density(density)
                .friction(c.friction)
                .build();
            colliders.insert_with_parent(collider, h, &mut bodies);
        }
        handles.push(h);
    }
    let params = IntegrationParameters {
        dt: 1.0 / 240.0,
        ..Default::default()
    };
    let mut pipeline = PhysicsPipeline::new();
    let mut islands = IslandManager::new();
    let mut broad = DefaultBroadPhase::new();
    let mut narrow = NarrowPhase::new();
    let mut impulse = ImpulseJointSet::new();
    let mut multibody = MultibodyJointSet::new();
    let mut ccd = CCDSolver::new();
    let gravity = vector![0.0, 0.0, -9.81];
    for step in 0..960 {
        pipeline.step(
            &gravity,
            &params,
            &mut islands,
            &mut broad,
            &mut narrow,
            &mut bodies,
            &mut colliders,
            &mut impulse,
            &mut multibody,
            &mut ccd,
            &(),
            &(),
        );
        if step > 60
            && handles.iter().all(|h| {
                bodies[*h].is_sleeping()
                    || bodies[*h].linvel().norm() < 1e-3 && bodies[*h].angvel().norm() < 1e-2
            })
        {
            break;
        }
    }
    Ok(handles.iter().map(|h| *bodies[*h].position()).collect())
}

/// Drops the objects onto the table in rapier3d and returns the scene at rest, or `None`
/// when an object ends up off the table.
pub(super) fn settle(config: &GenerateConfig, placed: Placed) -> Result<Option<Scene>> {
    let t = &config.table;
    let refs: Vec<(&Candidate, Isometry3<f64>)> = placed.iter().map(|(c, p)| (c, *p)).collect();
    let rest = drop_onto_table(t, &refs)?;
    let mut objects = Vec::with_capacity(placed.len());
    for (i, ((c, _), body)) in placed.into_iter().zip(&rest).enumerate() {
        let pose = Isometry3::from_parts(body.translation, body.rotation * c.rotation);
        // Lift out of any contact penetration so the lowest point is on the table.
        let lowest = c
            .mesh
            .vertices
            .iter()
            .map(|v| (pose * v).z)
            .fold(f64::INFINITY, f64::min);
        let pose = Translation3::new(0.0, 0.0, (t.top_height - lowest).max(0.0)) * pose;
        let p = pose.translation.vector;
        let on_table = (p.x - t.center[0]).abs() < 0.5 * t.size[0]
            && (p.y - t.center[1]).abs() < 0.5 * t.size[1]
            && lowest > t.top_height - 0.01;
        if !on_table {
            return Ok(None);
        }
        objects.push(SceneObject {
            id: i as u32 + 1,
            mesh: c.spec,
            pose: PoseSpec::from_isometry(&pose),
            mass: c.mass,
            friction: c.friction,
        });
    }
    let scene = Scene {
        version: SCENE_VERSION,
        table: t.clone(),
        objects,
        base: std::path::PathBuf::from("."),
    };
    Ok(Some(scene))
}
