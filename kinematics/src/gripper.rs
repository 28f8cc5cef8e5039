//! The Franka Hand as a grasp: its pose (the grasp frame: approach +z, fingers closing along
//! x, origin at the palm) and opening, its six control points, and its collision geometry
//! (the hand's and both fingers' convex pieces) placed at a grasp.

use std::f64::consts::PI;

use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::shape::{ConvexPolyhedron, Shape};

use crate::collision::{ArmCollision, Obstacle, PosedPiece};
use crate::frames;
use crate::model::{Link, PandaModel};

/// The gripper control points of 6-DOF GraspNet in the grasp frame (m): palm (twice), the
/// finger bases and the fingertips. Used for the sampler's loss and as the gripper's points.
pub const CONTROL_POINTS: [[f64; 3]; 6] = [
    [0.0, 0.0, 0.0],
    [0.0, 0.0, 0.0],
    [0.05268743, -0.00005996, 0.07527314],
    [-0.05268743, 0.00005996, 0.07527314],
    [0.05268743, -0.00005996, 0.10527314],
    [-0.05268743, 0.00005996, 0.10527314],
];

/// A grasp: the grasp-frame pose in the world and the opening of the hand (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grasp {
    /// World ← grasp frame.
    pub pose: Isometry3<f64>,
    /// Opening between the fingers (m), 0 to 0.08.
    pub width: f64,
}

impl Grasp {
    /// The control points in the world.
    pub fn control_points(&self) -> [Point3<f64>; 6] {
        CONTROL_POINTS.map(|c| self.pose * Point3::from(c))
    }

    /// The point midway between the fingertips (the TCP at `panda_grasptarget`'s depth).
    pub fn tcp(&self, tcp_depth: f64) -> Point3<f64> {
        self.pose * Point3::new(0.0, 0.0, tcp_depth)
    }

    /// How far apart two grasps are (m): the mean distance between their control points,
    /// the smaller of the two ways the hand, symmetric under a half turn about its approach
    /// axis, can be turned.
    pub fn distance(&self, other: &Grasp) -> f64 {
        let mine = self.control_points();
        let turned = Grasp {
            pose: other.pose * nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), PI),
            ..*other
        };
        [other.control_points(), turned.control_points()]
            .iter()
            .map(|theirs| {
                mine.iter()
                    .zip(theirs)
                    .map(|(a, b)| (a - b).norm())
                    .sum::<f64>()
                    / mine.len() as f64
            })
            .fold(f64::INFINITY, f64::min)
    }
}

/// The hand's collision geometry, placeable at any grasp.
#[derive(Debug, Clone)]
pub struct Gripper {
    pieces: Vec<(Link, ConvexPolyhedron)>,
    /// Grasp frame → hand frame.
    hand_in_grasp: Isometry3<f64>,
    /// Finger poses at zero travel in the hand frame, with their opening axes.
    fingers: [(Isometry3<f64>, nalgebra::Unit<nalgebra::Vector3<f64>>); 2],
    /// Depth of the TCP along the approach axis (m).
    pub tcp_depth: f64,
    /// Widest opening (m).
    pub max_width: f64,
}

impl Gripper {
    /// The hand of `model`, its collision pieces decomposed with the default parameters.
    pub fn load(model: &PandaModel) -> crate::error::Result<Self> {
        let arm = ArmCollision::load(
            model,
            &crate::collision::mesh::DecompositionParams::default(),
        )?;
        Ok(Self::new(model, &arm))
    }

    /// The hand and finger pieces of the arm's collision model.
    pub fn new(model: &PandaModel, arm: &ArmCollision) -> Self {
        let pieces = arm
            .pieces()
            .iter()
            .filter(|p| matches!(p.link, Link::Hand | Link::LeftFinger | Link::RightFinger))
            .map(|p| (p.link, p.shape.clone()))
            .collect();
        Self {
            pieces,
            hand_in_grasp: frames::grasp_in_hand().inverse(),
            fingers: [
                (model.fingers[0].origin, model.fingers[0].axis),
                (model.fingers[1].origin, model.fingers[1].axis),
            ],
            tcp_depth: model.grasp_target.translation.z,
            max_width: model.max_opening(),
        }
    }

    /// World pose of each link of the hand at `grasp`: hand, left finger, right finger.
    pub fn link_poses(&self, grasp: &Grasp) -> [(Link, Isometry3<f64>); 3] {
        let hand = grasp.pose * self.hand_in_grasp;
        let finger = |k: usize| {
            let (origin, axis) = &self.fingers[k];
            hand * origin * Translation3::from(axis.into_inner() * (0.5 * grasp.width))
        };
        [
            (Link::Hand, hand),
            (Link::LeftFinger, finger(0)),
            (Link::RightFinger, finger(1)),
        ]
    }

    /// The convex pieces placed at `grasp`, optionally without the hand's palm.
    pub fn posed(&self, grasp: &Grasp) -> Vec<PosedPiece<'_>> {
        let poses = self.link_poses(grasp);
        self.pieces
            .iter()
            .map(|(link, shape)| {
                let pose = poses
                    .iter()
                    .find(|(l, _)| l == link)
                    .map(|(_, p)| *p)
                    .expect("hand link");
                PosedPiece {
                    link: *link,
                    shape,
                    aabb: shape.compute_aabb(&pose),
                    pose,
                }
            })
            .collect()
    }

    /// A finger's pose at zero travel in the hand frame and its opening axis.
    pub fn finger_axis(
        &self,
        finger: Link,
    ) -> (Isometry3<f64>, nalgebra::Unit<nalgebra::Vector3<f64>>) {
        match finger {
            Link::RightFinger => self.fingers[1],
            _ => self.fingers[0],
        }
    }

    /// A hash of the hand's geometry (every piece's vertices, the TCP depth and the widest
    /// opening) that stays the same across builds: caches of what the hand can do key on it.
    pub fn fingerprint(&self) -> u64 {
        let bytes: Vec<u8> = self
            .pieces
            .iter()
            .flat_map(|(link, shape)| {
                std::iter::once(link.index() as f64)
                    .chain(shape.points().iter().flat_map(|p| p.coords.iter().copied()))
            })
            .chain([self.tcp_depth, self.max_width])
            .flat_map(|x| x.to_bits().to_le_bytes())
            .collect();
        crate::stable_hash::fnv1a(&bytes)
    }

    /// The pieces in their link frames.
    pub fn pieces(&self) -> &[(Link, ConvexPolyhedron)] {
        &self.pieces
    }

    /// True when the hand at `grasp` touches `obstacle`.
    pub fn collides(&self, grasp: &Grasp, obstacle: &dyn Obstacle) -> bool {
        self.posed(grasp).iter().any(|p| obstacle.intersects(p))
    }

    /// Bounding box of the hand at `grasp`.
    pub fn aabb(&self, grasp: &Grasp) -> Aabb {
        self.posed(grasp)
            .iter()
            .fold(Aabb::new_invalid(), |acc, p| acc.merged(&p.aabb))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::mesh::DecompositionParams;

    #[test]
    fn fingers_open_along_grasp_x_and_control_points_sit_on_them() {
        let model = PandaModel::load_default().unwrap();
        let arm = ArmCollision::load(&model, &DecompositionParams::default()).unwrap();
        let g = Gripper::new(&model, &arm);
        let grasp = Grasp {
            pose: Isometry3::identity(),
            width: 0.08,
        };
        let poses = g.link_poses(&grasp);
        let (l, r) = (poses[1].1.translation.vector, poses[2].1.translation.vector);
        assert!(
            (l.x - 0.04).abs() < 1e-9 && (r.x + 0.04).abs() < 1e-9,
            "{l:?} {r:?}"
        );
        assert!((g.tcp_depth - 0.105).abs() < 1e-9);
        // The fingertip control points lie inside the open fingers' bounding boxes, give or
        // take the pads' thickness.
        let posed = g.posed(&grasp);
        for c in &CONTROL_POINTS[4..] {
            let p = Point3::from(*c);
            let near = posed
                .iter()
                .filter(|x| x.link != Link::Hand)
                .any(|x| x.aabb.loosened(0.01).contains_local_point(&p));
            assert!(near, "control point {c:?} is not at a finger");
        }
        assert!(g.pieces().iter().any(|(l, _)| *l == Link::Hand));
    }

    #[test]
    fn grasps_a_half_turn_apart_about_the_approach_are_the_same() {
        let at = |x: f64, turn: f64| Grasp {
            pose: Isometry3::from_parts(
                Translation3::new(x, 0.0, 0.0),
                nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), turn),
            ),
            width: 0.08,
        };
        assert!(at(0.0, 0.0).distance(&at(0.0, PI)) < 1e-9);
        assert!((at(0.0, 0.0).distance(&at(0.01, PI)) - 0.01).abs() < 1e-9);
        // A quarter turn moves the finger points 7.5 cm: far.
        assert!(at(0.0, 0.0).distance(&at(0.0, 0.5 * PI)) > 0.04);
    }
}
