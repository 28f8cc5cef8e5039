//! The Franka Hand in rapier: the palm a kinematic body placed where the arm puts it, each
//! finger a dynamic body on a prismatic joint driven by a force-limited position motor, so
//! that closing on an object squeezes it with the commanded force. While they squeeze, the
//! fingers are held symmetric about the palm, as the real hand's rack holds them, by a
//! spring on the difference of their travels. Grasp trials and the simulated robot build the
//! same hand.

use kinematics::Link;
use kinematics::frames::grasp_from_hand;
use kinematics::gripper::{Grasp, Gripper};
use nalgebra::{Isometry3, Point3, Translation3, Unit, Vector3};
use rapier3d::prelude::*;

/// Mass of each finger (kg).
const FINGER_MASS: f64 = 0.05;

/// Stiffness (N/m) and damping (N·s/m) of the finger motors.
const MOTOR_STIFFNESS: f64 = 2000.0;
const MOTOR_DAMPING: f64 = 50.0;

/// Stiffness (N/m) and damping (N·s/m) of the spring that holds squeezing fingers symmetric
/// about the palm, applied as a force each step (explicitly: stiffer would not be stable with
/// 50 g fingers at 240 Hz). A 5 N load along the closing axis moves the pair 2.5 mm.
const CENTRING_STIFFNESS: f64 = 1000.0;
const CENTRING_DAMPING: f64 = 5.0;

/// How the fingers start: opening, pad friction and the motors' force limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerSetup {
    /// Opening (m).
    pub width: f64,
    /// Friction of the finger pads.
    pub friction: f64,
    /// Force limit of each finger's motor (N).
    pub force: f64,
}

/// The hand's bodies and the fingers' joints.
#[derive(Debug, Clone, Copy)]
pub struct PhysicalHand {
    /// The palm (kinematic).
    pub palm: RigidBodyHandle,
    /// Left and right finger bodies.
    pub fingers: [RigidBodyHandle; 2],
    joints: [ImpulseJointHandle; 2],
    /// Each finger's pose at zero travel in the palm frame and its opening axis.
    slides: [(Isometry3<f64>, Unit<Vector3<f64>>); 2],
    /// Largest travel of a finger (m).
    max_travel: f64,
    /// Finger separation of the bodies' origins when fully closed (m).
    closed_gap: f64,
    /// Whether the fingers are closing to squeeze (and so held centred), not driven to an
    /// opening.
    squeezing: bool,
}

impl PhysicalHand {
    /// Builds the hand at `hand_pose` (world ← panda_hand) with its fingers as `setup`
    /// says, the motors holding that opening.
    pub fn build(
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        joints: &mut ImpulseJointSet,
        gripper: &Gripper,
        hand_pose: &Isometry3<f64>,
        setup: FingerSetup,
    ) -> Self {
        let FingerSetup {
            width,
            friction,
            force,
        } = setup;
        let grasp = Grasp {
            pose: grasp_from_hand(hand_pose),
            width,
        };
        let poses = gripper.link_poses(&grasp);
        let palm = bodies.insert(
            RigidBodyBuilder::kinematic_position_based()
                .pose(poses[0].1)
                .build(),
        );
        let mut fingers = [palm; 2];
        let mut handles = Vec::with_capacity(2);
        for (k, (link, finger_pose)) in poses[1..].iter().enumerate() {
            // Never asleep: a sleeping finger is not carried along by the moving palm's joint,
            // nor does a new motor target always wake it.
            let body = bodies.insert(
                RigidBodyBuilder::dynamic()
                    .pose(*finger_pose)
                    .ccd_enabled(true)
                    .can_sleep(false)
                    .build(),
            );
            // The finger's mass spread over its pieces, so that it has an angular inertia: a
            // body without one cannot turn (rapier locks its rotation), and the fingers kept
            // their orientation while the palm turned under them.
            let volume: f64 = gripper
                .pieces()
                .iter()
                .filter(|(l, _)| l == link)
                .map(|(_, piece)| piece.mass_properties(1.0).mass())
                .sum();
            for (l, piece) in gripper.pieces() {
                if l == link {
                    let c = ColliderBuilder::convex_hull(piece.points())
                        .expect("pieces are convex hulls")
                        .density(FINGER_MASS / volume)
                        .friction(friction)
                        .build();
                    colliders.insert_with_parent(c, body, bodies);
                }
            }
            // The finger slides along its opening axis, driven with a limited force: the
            // motor's gains are a force per metre of error and per m/s (rapier's default
            // scales them by the finger's mass, and the fingers squeezed with 2 N, not 20).
            let (origin, axis) = gripper.finger_axis(*link);
            let joint = PrismaticJointBuilder::new(axis)
                .local_anchor1(Point3::from(origin.translation.vector))
                .local_anchor2(Point3::origin())
                .limits([0.0, 0.5 * gripper.max_width])
                .motor_model(MotorModel::ForceBased)
                .motor_position(0.5 * width, MOTOR_STIFFNESS, MOTOR_DAMPING)
                .motor_max_force(force)
                .contacts_enabled(false);
            handles.push(joints.insert(palm, body, joint, true));
            fingers[k] = body;
        }
        for (l, piece) in gripper.pieces() {
            if *l == Link::Hand {
                let c = ColliderBuilder::convex_hull(piece.points())
                    .expect("pieces are convex hulls")
                    .build();
                colliders.insert_with_parent(c, palm, bodies);
            }
        }
        let closed = gripper.link_poses(&Grasp {
            pose: Isometry3::identity(),
            width: 0.0,
        });
        Self {
            palm,
            fingers,
            joints: [handles[0], handles[1]],
            slides: [
                gripper.finger_axis(Link::LeftFinger),
                gripper.finger_axis(Link::RightFinger),
            ],
            max_travel: 0.5 * gripper.max_width,
            closed_gap: (closed[1].1.translation.vector - closed[2].1.translation.vector).norm(),
            squeezing: false,
        }
    }

    /// Drives both fingers towards an opening of `width` with at most `force` each, or, with
    /// `width` 0, closes them to squeeze what is between them with `force`. Closing aims past
    /// the closed stop, so that fingers stopped by an object press on it with the whole
    /// `force`, however thin it is (a spring towards the stop alone would press a 6 mm wall
    /// with 6 N). Each motor then presses with its limit, so alone they leave the pair and what
    /// it holds free to slide along the closing axis (an object carried by the simulated arm
    /// slid 1.4 cm in the hand): [`PhysicalHand::place`] centres them.
    pub fn drive(&mut self, joints: &mut ImpulseJointSet, width: f64, force: f64) {
        let target = if width <= 0.0 {
            -force / MOTOR_STIFFNESS
        } else {
            0.5 * width
        };
        self.squeezing = width <= 0.0;
        for handle in self.joints {
            if let Some(joint) = joints.get_mut(handle, true) {
                joint
                    .data
                    .set_motor_position(JointAxis::LinX, target, MOTOR_STIFFNESS, MOTOR_DAMPING)
                    .set_motor_max_force(JointAxis::LinX, force);
            }
        }
    }

    /// Moves the palm to `hand_pose` over the next step; call it before every step. First
    /// each finger is put back on its slide, at its travel along it: rapier's joints correct
    /// a finger's drift softly, and not at all once it lags half a turn behind a turning
    /// wrist (the angular error vanishes there), so the fingers' constrained coordinates are
    /// set, not corrected. Then, while squeezing, each finger is pushed towards the pair's
    /// mean travel and speed.
    pub fn place(&self, bodies: &mut RigidBodySet, hand_pose: &Isometry3<f64>) {
        let palm = *bodies[self.palm].position();
        let mut slid = [(0.0, 0.0, Vector3::zeros()); 2];
        for (k, finger) in self.fingers.iter().enumerate() {
            let (origin, axis) = self.slides[k];
            let zero = palm * origin;
            let axis = zero.rotation * axis.into_inner();
            let travel = (bodies[*finger].translation() - zero.translation.vector)
                .dot(&axis)
                .clamp(0.0, self.max_travel);
            let on_slide = Translation3::from(axis * travel) * zero;
            bodies[*finger].set_position(on_slide, true);
            let at = Point3::from(on_slide.translation.vector);
            let speed =
                (bodies[*finger].linvel() - bodies[self.palm].velocity_at_point(&at)).dot(&axis);
            slid[k] = (travel, speed, axis);
        }
        let mean_travel = 0.5 * (slid[0].0 + slid[1].0);
        let mean_speed = 0.5 * (slid[0].1 + slid[1].1);
        for (k, finger) in self.fingers.iter().enumerate() {
            let (travel, speed, axis) = slid[k];
            let body = &mut bodies[*finger];
            body.reset_forces(false);
            if self.squeezing {
                let push = -CENTRING_STIFFNESS * (travel - mean_travel)
                    - CENTRING_DAMPING * (speed - mean_speed);
                body.add_force(axis * push, true);
            }
        }
        bodies[self.palm].set_next_kinematic_position(*hand_pose);
    }

    /// The opening between the fingers now (m): 0 when closed.
    pub fn width(&self, bodies: &RigidBodySet) -> f64 {
        let gap =
            (bodies[self.fingers[0]].translation() - bodies[self.fingers[1]].translation()).norm();
        (gap - self.closed_gap).max(0.0)
    }

    /// How fast the opening changes (m/s).
    pub fn width_rate(&self, bodies: &RigidBodySet) -> f64 {
        let (a, b) = (&bodies[self.fingers[0]], &bodies[self.fingers[1]]);
        let axis = (b.translation() - a.translation()).normalize();
        (b.linvel() - a.linvel()).dot(&axis)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::Pipeline;
    use kinematics::PandaModel;

    /// A hand at `hand_pose`, open to `width`, in a new rigid-body world.
    fn hand_at(
        hand_pose: &Isometry3<f64>,
        width: f64,
    ) -> (RigidBodySet, ColliderSet, ImpulseJointSet, PhysicalHand) {
        let gripper = Gripper::load(&PandaModel::load_default().unwrap()).unwrap();
        let (mut bodies, mut colliders, mut joints) = (
            RigidBodySet::new(),
            ColliderSet::new(),
            ImpulseJointSet::new(),
        );
        let hand = PhysicalHand::build(
            &mut bodies,
            &mut colliders,
            &mut joints,
            &gripper,
            hand_pose,
            FingerSetup {
                width,
                friction: 1.0,
                force: 20.0,
            },
        );
        (bodies, colliders, joints, hand)
    }

    /// A free box of `half` extents, `mass` and `friction` centred at `at`.
    fn free_box(
        bodies: &mut RigidBodySet,
        colliders: &mut ColliderSet,
        at: Point3<f64>,
        half: [f64; 3],
        mass: f64,
        friction: f64,
    ) -> RigidBodyHandle {
        let body = bodies.insert(RigidBodyBuilder::dynamic().translation(at.coords));
        colliders.insert_with_parent(
            ColliderBuilder::cuboid(half[0], half[1], half[2])
                .mass(mass)
                .friction(friction),
            body,
            bodies,
        );
        body
    }

    /// Closed on a fixed 3 cm block, each finger presses on it with the commanded 20 N, the
    /// force clutch grasps with (rapier's default motor model scaled the gains by the
    /// finger's mass: 2 N for 20), and with less when less is commanded (measured: 10 N
    /// presses with 10.8, 20 N with 21.7, 30 N with 32.5).
    #[test]
    fn the_fingers_squeeze_with_the_commanded_force() {
        let hand_pose = Isometry3::translation(0.0, 0.0, 0.5)
            * nalgebra::UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
        let mut pressed_with = Vec::new();
        for force in [10.0, 20.0] {
            let (mut bodies, mut colliders, mut joints, mut hand) = hand_at(&hand_pose, 0.06);
            let tcp = hand_pose * Point3::new(0.0, 0.0, 0.105);
            let block = bodies.insert(RigidBodyBuilder::fixed().translation(tcp.coords).build());
            colliders.insert_with_parent(
                ColliderBuilder::cuboid(0.015, 0.015, 0.015).build(),
                block,
                &mut bodies,
            );
            let params = crate::pipeline::integration(1.0 / 240.0);
            let mut world = Pipeline::default();
            hand.drive(&mut joints, 0.0, force);
            for _ in 0..240 {
                hand.place(&mut bodies, &hand_pose);
                world.step(&params, 0.0, &mut bodies, &mut colliders, &mut joints);
            }
            for finger in hand.fingers {
                let pressed: f64 = world
                    .narrow
                    .contact_pairs()
                    .filter(|pair| {
                        let parents =
                            [pair.collider1, pair.collider2].map(|c| colliders[c].parent());
                        parents.contains(&Some(finger)) && parents.contains(&Some(block))
                    })
                    .flat_map(|pair| pair.manifolds.iter())
                    .flat_map(|m| m.points.iter())
                    .map(|p| p.data.impulse / params.dt)
                    .sum();
                pressed_with.push(pressed);
                if force == 20.0 {
                    assert!(
                        (pressed - force).abs() < 0.1 * force,
                        "commanded {force} N, a finger pressed with {pressed:.2} N"
                    );
                }
            }
        }
        assert!(
            pressed_with[..2]
                .iter()
                .all(|light| *light < pressed_with[2] - 5.0),
            "10 N and 20 N pressed with {pressed_with:?}"
        );
    }

    /// A box squeezed on the table by a hand pointing down stays as it was gripped, and the
    /// fingers stay parallel: with rapier's default 4 solver iterations the fingers' slides
    /// gave under the squeeze (0.007 rad), the pads stopped being parallel and the box spun
    /// in the hand (0.26 rad in two seconds).
    #[test]
    fn a_squeezed_box_does_not_spin_between_the_fingers() {
        let down = nalgebra::UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
        let hand_pose = Isometry3::from_parts(Translation3::new(0.5, 0.0, 0.1534), down);
        let (mut bodies, mut colliders, mut joints, mut hand) = hand_at(&hand_pose, 0.08);
        let table = bodies.insert(RigidBodyBuilder::fixed().translation(vector![0.5, 0.0, -0.025]));
        colliders.insert_with_parent(
            ColliderBuilder::cuboid(0.3, 0.3, 0.025).friction(0.5),
            table,
            &mut bodies,
        );
        let block = free_box(
            &mut bodies,
            &mut colliders,
            Point3::new(0.5, 0.0, 0.04),
            [0.025, 0.025, 0.04],
            0.3,
            0.5,
        );
        let params = crate::pipeline::integration(1.0 / 240.0);
        let mut world = Pipeline::default();
        let mut step =
            |hand: &PhysicalHand, bodies: &mut RigidBodySet, joints: &mut ImpulseJointSet| {
                hand.place(bodies, &hand_pose);
                world.step(&params, -9.81, bodies, &mut colliders, joints);
            };
        for _ in 0..60 {
            step(&hand, &mut bodies, &mut joints);
        }
        // Closing at 5 cm/s, as `grasp` commands the hand, then squeezing for a second.
        let before = *bodies[block].position();
        for k in 0..480 {
            let width = (0.08 - 0.05 * k as f64 / 240.0).max(0.0);
            hand.drive(&mut joints, width, 20.0);
            step(&hand, &mut bodies, &mut joints);
        }
        let spun = bodies[block].rotation().angle_to(&before.rotation);
        assert!(spun < 0.02, "the box turned {spun:.3} rad in the hand");
        for finger in hand.fingers {
            let tilt = (bodies[hand.palm].rotation().inverse() * bodies[finger].rotation()).angle();
            assert!(tilt < 0.002, "a finger turned {tilt:.4} rad on its slide");
        }
        assert!((hand.width(&bodies) - 0.05).abs() < 0.003);
    }

    /// With the closing axis vertical, a held box's weight bears on the lower finger: the
    /// fingers, centred on the palm, keep it where it was grasped (without the centring the
    /// pair sank 19 mm with this box, the lower motor giving way).
    #[test]
    fn the_fingers_hold_a_load_along_the_closing_axis() {
        // The hand's opening axis (y) points up, its approach along −y.
        let hand_pose = Isometry3::translation(0.0, 0.0, 0.5)
            * nalgebra::UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0);
        let (mut bodies, mut colliders, mut joints, mut hand) = hand_at(&hand_pose, 0.06);
        let tcp = hand_pose * Point3::new(0.0, 0.0, 0.105);
        let block = free_box(&mut bodies, &mut colliders, tcp, [0.02; 3], 0.5, 1.0);
        let params = crate::pipeline::integration(1.0 / 240.0);
        let mut world = Pipeline::default();
        hand.drive(&mut joints, 0.0, 20.0);
        for _ in 0..480 {
            hand.place(&mut bodies, &hand_pose);
            world.step(&params, -9.81, &mut bodies, &mut colliders, &mut joints);
        }
        let sank = tcp.z - bodies[block].translation().z;
        assert!(
            sank.abs() < 0.003,
            "the box sank {sank:.4} m between the fingers"
        );
        assert!((hand.width(&bodies) - 0.04).abs() < 0.003);
    }

    /// A palm moved as a kinematic body (a grasp trial's shake) turns its fingers with it:
    /// without an angular inertia they kept their orientation.
    #[test]
    fn the_fingers_turn_with_the_palm() {
        let hand_pose = Isometry3::translation(0.0, 0.0, 0.5)
            * nalgebra::UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
        let (mut bodies, mut colliders, mut joints, hand) = hand_at(&hand_pose, 0.04);
        let params = crate::pipeline::integration(1.0 / 240.0);
        let mut world = Pipeline::default();
        let mut pose = hand_pose;
        for k in 1..=120 {
            pose = hand_pose
                * nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.0, 0.3 * k as f64 / 120.0);
            bodies[hand.palm].set_next_kinematic_position(pose);
            world.step(&params, -9.81, &mut bodies, &mut colliders, &mut joints);
        }
        for finger in hand.fingers {
            let turned = (pose.rotation.inverse() * bodies[finger].rotation()).angle();
            assert!(turned < 0.01, "a finger lags the palm by {turned:.3} rad");
        }
    }

    /// The physical fingers stand where the gripper model puts them, open and half closed.
    #[test]
    fn the_fingers_sit_where_the_gripper_model_puts_them() {
        let model = PandaModel::load_default().unwrap();
        let gripper = Gripper::load(&model).unwrap();
        let (mut bodies, mut colliders, mut joints) = (
            RigidBodySet::new(),
            ColliderSet::new(),
            ImpulseJointSet::new(),
        );
        let hand_pose = Isometry3::translation(0.5, 0.0, 0.5)
            * nalgebra::UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.3);
        let mut hand = PhysicalHand::build(
            &mut bodies,
            &mut colliders,
            &mut joints,
            &gripper,
            &hand_pose,
            FingerSetup {
                width: 0.08,
                friction: 1.0,
                force: 20.0,
            },
        );
        let params = IntegrationParameters {
            dt: 0.004,
            ..Default::default()
        };
        let mut world = Pipeline::default();
        // Still at two openings, then the wrist turning half a turn about the approach axis
        // in one second at the second (as a transit to a grasp often does).
        for (width, turn) in [(0.08, 0.0), (0.05, 0.0), (0.05, std::f64::consts::PI)] {
            hand.drive(&mut joints, width, 20.0);
            let mut pose = hand_pose;
            for k in 1..=250 {
                let wrist =
                    nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.0, turn * k as f64 / 250.0);
                pose = hand_pose * wrist;
                hand.place(&mut bodies, &pose);
                world.step(&params, -9.81, &mut bodies, &mut colliders, &mut joints);
            }
            for _ in 0..50 {
                hand.place(&mut bodies, &pose);
                world.step(&params, -9.81, &mut bodies, &mut colliders, &mut joints);
            }
            let expected = gripper.link_poses(&Grasp {
                pose: grasp_from_hand(&pose),
                width,
            });
            for (k, body) in hand.fingers.iter().enumerate() {
                let at = bodies[*body].position();
                let (link, want) = expected[k + 1];
                let off = (at.translation.vector - want.translation.vector).norm();
                let turn = at.rotation.angle_to(&want.rotation);
                assert!(
                    off < 1e-3 && turn < 1e-3,
                    "{link:?} at width {width}: {off:.4} m, {turn:.4} rad from the model"
                );
            }
            assert!((hand.width(&bodies) - width).abs() < 1e-3);
        }
    }
}
