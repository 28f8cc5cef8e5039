//! The simulated robot's physical world: the table, the scene's objects as dynamic bodies,
//! the arm's links as kinematic bodies that push what they touch, and the Franka Hand whose
//! force-limited fingers grasp and carry objects. The arm itself is placed kinematically each
//! step, as a position-controlled Panda follows its setpoints.

use kinematics::Link;
use kinematics::collision::ArmCollision;
use kinematics::fk::LinkPoses;
use kinematics::gripper::Gripper;
use nalgebra::Isometry3;
use rapier3d::prelude::*;

use crate::error::Result;
use crate::grasps::physics::PhysicalObject;
use crate::hand::{FingerSetup, PhysicalHand};
use crate::pipeline::{Pipeline, integration};
use crate::scene::Scene;

/// Friction of the table top.
const TABLE_FRICTION: f64 = 0.5;
/// Friction of the finger pads.
const FINGER_FRICTION: f64 = 1.0;
/// Thickness of the simulated table slab (m).
const TABLE_THICKNESS: f64 = 0.05;

/// The table, the objects, the arm and the hand in one rapier world.
pub struct SimWorld {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    joints: ImpulseJointSet,
    pipeline: Pipeline,
    params: IntegrationParameters,
    objects: Vec<RigidBodyHandle>,
    links: Vec<(Link, RigidBodyHandle)>,
    hand: PhysicalHand,
}

impl std::fmt::Debug for SimWorld {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SimWorld")
            .field("objects", &self.objects.len())
            .finish()
    }
}

impl SimWorld {
    /// Builds the world of `scene` with the arm at `poses` (its hand opened to `width`),
    /// stepping by `dt` seconds.
    pub fn new(
        scene: &Scene,
        arm: &ArmCollision,
        gripper: &Gripper,
        poses: &LinkPoses,
        width: f64,
        dt: f64,
    ) -> Result<Self> {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut joints = ImpulseJointSet::new();
        let t = &scene.table;
        colliders.insert(
            ColliderBuilder::cuboid(0.5 * t.size[0], 0.5 * t.size[1], 0.5 * TABLE_THICKNESS)
                .translation(vector![
                    t.center[0],
                    t.center[1],
                    t.top_height - 0.5 * TABLE_THICKNESS
                ])
                .friction(TABLE_FRICTION)
                .build(),
        );
        let mut objects = Vec::with_capacity(scene.objects.len());
        for o in &scene.objects {
            let physical = PhysicalObject::of(&o.mesh, &scene.base, o.mass, o.friction)?;
            let volume: f64 = physical
                .pieces
                .iter()
                .map(|p| p.mass_properties(1.0).mass())
                .sum();
            let body = bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(o.pose.isometry())
                    .ccd_enabled(true)
                    .build(),
            );
            for piece in &physical.pieces {
                let c = ColliderBuilder::convex_hull(piece.points())
                    .expect("pieces are convex hulls")
                    .density(o.mass / volume.max(1e-9))
                    .friction(o.friction)
                    .build();
                colliders.insert_with_parent(c, body, &mut bodies);
            }
            objects.push(body);
        }
        let mut links: Vec<(Link, RigidBodyHandle)> = Vec::new();
        for piece in arm.pieces() {
            if matches!(
                piece.link,
                Link::Link0 | Link::Hand | Link::LeftFinger | Link::RightFinger
            ) {
                continue;
            }
            let body = match links.iter().find(|(l, _)| *l == piece.link) {
                Some((_, b)) => *b,
                None => {
                    let b = bodies.insert(
                        RigidBodyBuilder::kinematic_position_based()
                            .pose(*poses.get(piece.link))
                            .build(),
                    );
                    links.push((piece.link, b));
                    b
                }
            };
            let c = ColliderBuilder::convex_hull(piece.shape.points())
                .expect("pieces are convex hulls")
                .build();
            colliders.insert_with_parent(c, body, &mut bodies);
        }
        let hand = PhysicalHand::build(
            &mut bodies,
            &mut colliders,
            &mut joints,
            gripper,
            poses.get(Link::Hand),
            FingerSetup {
                width,
                friction: FINGER_FRICTION,
                force: 70.0,
            },
        );
        Ok(Self {
            bodies,
            colliders,
            joints,
            pipeline: Pipeline::default(),
            params: integration(dt),
            objects,
            links,
            hand,
        })
    }

    /// Moves the arm and hand to `poses` over one step and advances the world.
    pub fn step(&mut self, poses: &LinkPoses) {
        for (link, body) in &self.links {
            self.bodies[*body].set_next_kinematic_position(*poses.get(*link));
        }
        self.hand.place(&mut self.bodies, poses.get(Link::Hand));
        self.pipeline.step(
            &self.params,
            -9.81,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.joints,
        );
    }

    /// Drives the fingers towards an opening of `width` with at most `force` newtons each.
    pub fn drive_fingers(&mut self, width: f64, force: f64) {
        self.hand.drive(&mut self.joints, width, force);
    }

    /// The fingers' opening now (m).
    pub fn finger_width(&self) -> f64 {
        self.hand.width(&self.bodies)
    }

    /// How fast the opening changes (m/s).
    pub fn finger_rate(&self) -> f64 {
        self.hand.width_rate(&self.bodies)
    }

    /// Number of objects.
    pub fn object_count(&self) -> usize {
        self.objects.len()
    }

    /// Where object `i` (scene order) is now.
    pub fn object_pose(&self, i: usize) -> Isometry3<f64> {
        *self.bodies[self.objects[i]].position()
    }
}
