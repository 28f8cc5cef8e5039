//! Forward kinematics: the pose of every link, the flange, the hand and the grasp frame, and
//! the grasp frame's geometric Jacobian.

use nalgebra::{Isometry3, SMatrix, Translation3, UnitQuaternion, Vector3};

use crate::error::Result;
use crate::frames;
use crate::limits::{DOF, JointVector};
use crate::model::{Link, PandaModel};

/// The grasp frame's geometric Jacobian: rows vx, vy, vz, ωx, ωy, ωz in the world frame.
pub type Jacobian = SMatrix<f64, 6, DOF>;

/// World poses of every link for one configuration and gripper opening.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkPoses {
    poses: [Isometry3<f64>; Link::COUNT],
}

impl LinkPoses {
    /// The world pose (world ← link) of `link`.
    pub fn get(&self, link: Link) -> &Isometry3<f64> {
        &self.poses[link.index()]
    }

    /// The grasp frame's pose (see [`frames`]).
    pub fn grasp(&self) -> Isometry3<f64> {
        frames::grasp_from_hand(self.get(Link::Hand))
    }

    /// Every pose, indexed by [`Link::index`].
    pub fn as_slice(&self) -> &[Isometry3<f64>] {
        &self.poses
    }
}

impl PandaModel {
    /// World poses of `panda_link1` … `panda_link7` (the joint frames), unchecked.
    pub fn joint_frames(&self, q: &JointVector) -> [Isometry3<f64>; DOF] {
        let mut out = [Isometry3::identity(); DOF];
        let mut t = Isometry3::identity();
        for (i, joint) in self.joints.iter().enumerate() {
            t = t * joint.origin * UnitQuaternion::from_axis_angle(&joint.axis, q[i]);
            out[i] = t;
        }
        out
    }

    /// Pose of the flange, `panda_link8`.
    pub fn flange_pose(&self, q: &JointVector) -> Isometry3<f64> {
        self.joint_frames(q)[DOF - 1] * self.flange
    }

    /// Pose of the URDF hand frame, `panda_hand`.
    pub fn hand_pose(&self, q: &JointVector) -> Isometry3<f64> {
        self.flange_pose(q) * self.hand
    }

    /// Pose of the planner's grasp frame (see [`frames`]).
    pub fn grasp_pose(&self, q: &JointVector) -> Isometry3<f64> {
        frames::grasp_from_hand(&self.hand_pose(q))
    }

    /// Pose of every link, with the fingers at `opening` (m, both fingers together).
    ///
    /// Neither `q` nor `opening` is checked; see [`PandaModel::checked_link_poses`].
    pub fn link_poses(&self, q: &JointVector, opening: f64) -> LinkPoses {
        let frames = self.joint_frames(q);
        let mut poses = [Isometry3::identity(); Link::COUNT];
        poses[1..=DOF].copy_from_slice(&frames);
        let flange = frames[DOF - 1] * self.flange;
        let hand = flange * self.hand;
        poses[Link::Link8.index()] = flange;
        poses[Link::Hand.index()] = hand;
        for (finger, link) in self
            .fingers
            .iter()
            .zip([Link::LeftFinger, Link::RightFinger])
        {
            let travel = Translation3::from(finger.axis.into_inner() * (0.5 * opening));
            poses[link.index()] = hand * finger.origin * travel;
        }
        poses[Link::GraspTarget.index()] = hand * self.grasp_target;
        LinkPoses { poses }
    }

    /// [`PandaModel::link_poses`] for user input: checks the joint count, finiteness, the
    /// position limits and the opening first.
    pub fn checked_link_poses(&self, q: &[f64], opening: f64) -> Result<LinkPoses> {
        let q = self.limits.check_configuration(q)?;
        let opening = self.check_opening(opening)?;
        Ok(self.link_poses(&q, opening))
    }

    /// The grasp frame's pose and its geometric Jacobian (world-frame twist per joint rate).
    pub fn grasp_jacobian(&self, q: &JointVector) -> (Isometry3<f64>, Jacobian) {
        let frames = self.joint_frames(q);
        let grasp = frames::grasp_from_hand(&(frames[DOF - 1] * self.flange * self.hand));
        let p = grasp.translation.vector;
        let mut jac = Jacobian::zeros();
        for (i, (frame, joint)) in frames.iter().zip(&self.joints).enumerate() {
            let axis: Vector3<f64> = frame.rotation * joint.axis.into_inner();
            let linear = axis.cross(&(p - frame.translation.vector));
            jac.fixed_view_mut::<3, 1>(0, i).copy_from(&linear);
            jac.fixed_view_mut::<3, 1>(3, i).copy_from(&axis);
        }
        (grasp, jac)
    }
}
