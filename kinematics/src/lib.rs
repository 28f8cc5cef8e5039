//! Everything clutch knows about the Franka Panda's geometry: the model loaded from its URDF,
//! forward kinematics of every link, Franka's limits, inverse kinematics for the grasp frame,
//! and the collision geometry of the arm and hand.

pub mod camera;
pub mod camera_images;
pub mod cell;
pub mod collision;
pub mod error;
pub mod files;
pub mod fk;
pub mod frames;
pub mod franka_rules;
pub mod gripper;
pub mod ik;
pub mod limits;
pub mod model;
pub mod observation;
pub mod pose;
pub mod stable_hash;
mod urdf_check;
pub mod workspace;

pub use collision::{ArmCollision, LinkSet};
pub use error::{KinematicsError, Result};
pub use fk::{Jacobian, LinkPoses};
pub use frames::CameraMount;
pub use ik::{IkConfig, IkMethod, IkSolution, IkSolver, Q7Choice};
pub use limits::{DOF, FRANKA_LIMITS, JointLimits, JointVector, SafetyScale};
pub use model::{Link, PandaModel};
