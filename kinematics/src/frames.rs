//! Frame conventions: the planner's grasp frame and the wrist camera's mount on the hand.
//!
//! The grasp frame is the gripper frame of 6-DOF GraspNet: origin at the hand frame's origin
//! (the palm, where the hand meets the flange), approach along +z, fingers closing along x.
//! The URDF hand frame has the same origin and approach axis but moves its fingers along y,
//! so `grasp = hand · Rz(+π/2)`: grasp x = hand y, grasp y = −hand x, grasp z = hand z.
//! [`hand_from_grasp`] and [`grasp_from_hand`] are the one place this conversion is made.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

/// The grasp frame expressed in the URDF hand frame: a rotation of +π/2 about z.
pub fn grasp_in_hand() -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::identity(),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2),
    )
}

/// The hand pose (world ← hand) that puts the grasp frame at `grasp` (world ← grasp).
pub fn hand_from_grasp(grasp: &Isometry3<f64>) -> Isometry3<f64> {
    grasp * grasp_in_hand().inverse()
}

/// The grasp-frame pose (world ← grasp) of a hand at `hand` (world ← hand).
pub fn grasp_from_hand(hand: &Isometry3<f64>) -> Isometry3<f64> {
    hand * grasp_in_hand()
}

/// Where the wrist camera's optical frame (z forward, x right, y down) sits on the hand: the
/// cell's `[camera.mount]` (cells/sim.toml clamps a D415 to the side of the Franka Hand).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraMount {
    /// The camera's optical frame expressed in the hand frame (hand ← camera).
    pub hand_from_camera: Isometry3<f64>,
}

impl CameraMount {
    /// A mount at `translation` (m) and `rotation` (hand ← camera).
    pub fn new(translation: Vector3<f64>, rotation: UnitQuaternion<f64>) -> Self {
        Self {
            hand_from_camera: Isometry3::from_parts(translation.into(), rotation),
        }
    }

    /// The camera's optical frame in the world for a hand at `hand` (world ← hand).
    pub fn camera_pose(&self, hand: &Isometry3<f64>) -> Isometry3<f64> {
        hand * self.hand_from_camera
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grasp_and_hand_conversions_are_inverse() {
        let hand = Isometry3::from_parts(
            Translation3::new(0.4, -0.1, 0.3),
            UnitQuaternion::from_euler_angles(0.3, -1.2, 2.0),
        );
        let back = hand_from_grasp(&grasp_from_hand(&hand));
        assert!((back.to_homogeneous() - hand.to_homogeneous()).norm() < 1e-12);
        // Grasp x (closing direction) is hand y (the URDF's finger axis); z is shared.
        let g = grasp_from_hand(&hand);
        assert!((g.rotation * Vector3::x() - hand.rotation * Vector3::y()).norm() < 1e-12);
        assert!((g.rotation * Vector3::z() - hand.rotation * Vector3::z()).norm() < 1e-12);
    }

    #[test]
    fn default_camera_looks_along_the_approach() {
        let mount = crate::cell::Cell::sim().mount();
        let cam = mount.camera_pose(&Isometry3::identity());
        let forward = cam.rotation * Vector3::z();
        // Optical z is within 10° of the hand's approach axis, tilted towards +x (fingers).
        assert!((forward.dot(&Vector3::z()) - 10f64.to_radians().cos()).abs() < 1e-12);
        assert!(forward.x > 0.0);
        assert!((cam.translation.vector - Vector3::new(-0.06, 0.0, 0.04)).norm() < 1e-12);
    }
}
