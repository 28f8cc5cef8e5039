//! Grasp trials in rapier3d: the hand placed at a grasp around a free object, the fingers
//! closed by force-limited prismatic motors, then a lift and a shake under gravity. What
//! comes out is whether the object stayed in the hand.

use kinematics::gripper::{Grasp, Gripper};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use parry3d::bounding_volume::BoundingVolume;
use parry3d::query;
use parry3d::shape::{ConvexPolyhedron, Shape};
use rapier3d::prelude::*;

use crate::hand::{FingerSetup, PhysicalHand};
use crate::pipeline::Pipeline;

/// How a trial is run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialConfig {
    /// Simulation step (s).
    pub dt: f64,
    /// Time the fingers get to close (s).
    pub close_time: f64,
    /// Gripping force of each finger (N); Franka grasps with 5–20 N.
    pub force: f64,
    /// Friction of the finger pads.
    pub finger_friction: f64,
    /// Lift along world +z (m) and its duration (s).
    pub lift_height: f64,
    /// Duration of the lift (s).
    pub lift_time: f64,
    /// Duration of the shake (s).
    pub shake_time: f64,
    /// Shake amplitude: rotation about the approach axis (rad).
    pub shake_angle: f64,
    /// Shake amplitude: vertical translation (m).
    pub shake_height: f64,
    /// How far the object's point that was between the fingertips may slip from them and
    /// the object still count as held (m).
    pub hold_tolerance: f64,
}

impl Default for TrialConfig {
    fn default() -> Self {
        Self {
            dt: 1.0 / 240.0,
            close_time: 0.5,
            force: 20.0,
            finger_friction: 1.0,
            lift_height: 0.1,
            lift_time: 0.6,
            shake_time: 0.8,
            shake_angle: 0.3,
            shake_height: 0.02,
            hold_tolerance: 0.02,
        }
    }
}

/// The outcome of a grasp trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrialOutcome {
    /// The object stayed in the hand through the lift and the shake.
    Success,
    /// The open hand already intersects the object: the grasp cannot be reached.
    Colliding,
    /// The open hand intersects the table or another object of the scene.
    Blocked,
    /// The fingers closed on nothing.
    Missed,
    /// The object slipped out during the lift or the shake.
    Dropped,
}

/// An object as the physics sees it: convex pieces in its own frame, mass and friction.
#[derive(Debug, Clone)]
pub struct PhysicalObject {
    /// Convex pieces enclosing the mesh, object frame.
    pub pieces: Vec<ConvexPolyhedron>,
    /// Mass (kg).
    pub mass: f64,
    /// Friction coefficient.
    pub friction: f64,
}

impl PhysicalObject {
    /// True when the open hand at `grasp` intersects the object at `pose`.
    pub fn collides_with_hand(
        &self,
        pose: &Isometry3<f64>,
        gripper: &Gripper,
        grasp: &Grasp,
    ) -> bool {
        let hand = gripper.posed(grasp);
        self.pieces.iter().any(|piece| {
            let aabb = piece.compute_aabb(pose);
            hand.iter().any(|h| {
                h.aabb.intersects(&aabb)
                    && query::intersection_test(&h.pose, h.shape, pose, piece).unwrap_or(true)
            })
        })
    }
}

/// What holds the object while the fingers close.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Support {
    /// Nothing: the object floats without gravity, its motion damped as if resting, until
    /// the fingers have closed (labels of isolated objects).
    Floating,
    /// A table top at `top_height` spanning `center ± size/2`, gravity on throughout.
    Table {
        /// Centre of the top face (x, y).
        center: [f64; 2],
        /// Extent (x, y).
        size: [f64; 2],
        /// Height of the top face.
        top_height: f64,
    },
}

/// Runs one trial of `grasp` on `object` at `pose`, held by `support` while the fingers
/// close; then gravity pulls during the lift and the shake.
pub fn run_trial(
    object: &PhysicalObject,
    pose: &Isometry3<f64>,
    gripper: &Gripper,
    grasp: &Grasp,
    config: &TrialConfig,
    support: &Support,
) -> TrialOutcome {
    if object.collides_with_hand(pose, gripper, grasp) {
        return TrialOutcome::Colliding;
    }
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let mut joints = ImpulseJointSet::new();

    let volume: f64 = object
        .pieces
        .iter()
        .map(|p| p.mass_properties(1.0).mass())
        .sum();
    let density = object.mass / volume.max(1e-9);
    let floating = matches!(support, Support::Floating);
    let damping = if floating { 20.0 } else { 0.0 };
    let obj = bodies.insert(
        RigidBodyBuilder::dynamic()
            .pose(*pose)
            .ccd_enabled(true)
            .linear_damping(damping)
            .angular_damping(damping)
            .build(),
    );
    if let Support::Table {
        center,
        size,
        top_height,
    } = support
    {
        let table = ColliderBuilder::cuboid(0.5 * size[0], 0.5 * size[1], 0.025)
            .translation(vector![center[0], center[1], top_height - 0.025])
            .friction(object.friction)
            .build();
        colliders.insert(table);
    }
    let closing_gravity = if floating { 0.0 } else { -9.81 };
    for piece in &object.pieces {
        let c = ColliderBuilder::convex_hull(piece.points())
            .expect("pieces are convex hulls")
            .density(density)
            .friction(object.friction)
            .build();
        colliders.insert_with_parent(c, obj, &mut bodies);
    }

    let hand_pose = gripper.link_poses(grasp)[0].1;
    let mut physical = PhysicalHand::build(
        &mut bodies,
        &mut colliders,
        &mut joints,
        gripper,
        &hand_pose,
        FingerSetup {
            width: grasp.width,
            friction: config.finger_friction,
            force: config.force,
        },
    );
    physical.drive(&mut joints, 0.0, config.force);
    let hand = physical.palm;

    let params = crate::pipeline::integration(config.dt);
    let mut world = Pipeline::default();
    let mut step = |bodies: &mut RigidBodySet,
                    colliders: &mut ColliderSet,
                    joints: &mut ImpulseJointSet,
                    gravity: f64| {
        world.step(&params, gravity, bodies, colliders, joints);
    };

    // Close.
    for _ in 0..(config.close_time / config.dt) as usize {
        physical.place(&mut bodies, &hand_pose);
        step(&mut bodies, &mut colliders, &mut joints, closing_gravity);
    }
    bodies[obj].set_linear_damping(0.0);
    bodies[obj].set_angular_damping(0.0);
    // The object's point between the fingertips, in the object's frame: after the shake it
    // must still be there (rotating about the contact axis is fine, slipping out is not).
    let tcp =
        |bodies: &RigidBodySet| bodies[hand].position() * Point3::new(0.0, 0.0, gripper.tcp_depth);
    let held_point = bodies[obj].position().inverse() * tcp(&bodies);
    // Closed on nothing: the fingers met (their pads touch at the closed stop).
    if physical.width(&bodies) <= 0.001 {
        return TrialOutcome::Missed;
    }
    // Lift, then shake about the approach axis while bobbing up and down.
    let lift_steps = (config.lift_time / config.dt) as usize;
    let shake_steps = (config.shake_time / config.dt) as usize;
    for k in 1..=lift_steps + shake_steps {
        let pose = if k <= lift_steps {
            let s = k as f64 / lift_steps as f64;
            let s = s * s * (3.0 - 2.0 * s);
            Translation3::new(0.0, 0.0, config.lift_height * s) * hand_pose
        } else {
            let t = (k - lift_steps) as f64 * config.dt;
            let phase = std::f64::consts::TAU * 2.0 * t / config.shake_time;
            let lifted = Translation3::new(
                0.0,
                0.0,
                config.lift_height + config.shake_height * phase.sin(),
            ) * hand_pose;
            lifted
                * UnitQuaternion::from_axis_angle(
                    &Vector3::z_axis(),
                    config.shake_angle * phase.sin(),
                )
        };
        physical.place(&mut bodies, &pose);
        step(&mut bodies, &mut colliders, &mut joints, -9.81);
    }
    let moved = (bodies[obj].position() * held_point - tcp(&bodies)).norm();
    if moved <= config.hold_tolerance && physical.width(&bodies) > 0.001 {
        TrialOutcome::Success
    } else {
        TrialOutcome::Dropped
    }
}
