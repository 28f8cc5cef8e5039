//! The kinematics crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong while loading the Panda model or solving its kinematics.
#[derive(Debug, thiserror::Error)]
pub enum KinematicsError {
    /// The URDF file could not be read.
    #[error("cannot read URDF {file}: {reason}")]
    UrdfRead {
        /// The file that was asked for.
        file: PathBuf,
        /// What the file system said.
        reason: String,
    },
    /// The URDF was read but an element in it is malformed or missing.
    #[error("URDF {file}: element {element}: {reason}")]
    UrdfElement {
        /// The URDF file.
        file: PathBuf,
        /// The element at fault, e.g. `joint panda_joint4` or `link panda_hand/collision`.
        element: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A collision mesh referenced by the URDF could not be loaded.
    #[error("mesh {file}: {reason}")]
    Mesh {
        /// The mesh file.
        file: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A joint vector had the wrong number of entries.
    #[error("expected {expected} joint values, got {got}")]
    JointCount {
        /// How many were expected.
        expected: usize,
        /// How many were given.
        got: usize,
    },
    /// A number that must be finite was NaN or infinite.
    #[error("{what} is not finite ({value})")]
    NonFinite {
        /// Which input.
        what: String,
        /// The offending value.
        value: f64,
    },
    /// A joint value lies outside Franka's position limits.
    #[error("joint {joint} = {value} rad is outside its limits [{min}, {max}]")]
    OutsideLimits {
        /// 1-based joint number as Franka counts them.
        joint: usize,
        /// The value given.
        value: f64,
        /// Lower limit.
        min: f64,
        /// Upper limit.
        max: f64,
    },
    /// A gripper opening outside the Franka Hand's range.
    #[error("gripper opening {value} m is outside [0, {max}] m")]
    OpeningOutOfRange {
        /// The opening given.
        value: f64,
        /// The widest opening.
        max: f64,
    },
    /// A quaternion whose norm is not 1 (within 1e-3).
    #[error("quaternion (x,y,z,w) = ({x}, {y}, {z}, {w}) has norm {norm}, not 1")]
    NonUnitQuaternion {
        /// x component.
        x: f64,
        /// y component.
        y: f64,
        /// z component.
        z: f64,
        /// w component.
        w: f64,
        /// Its norm.
        norm: f64,
    },
    /// The pose cannot be reached by the arm inside its joint limits.
    #[error("pose unreachable: {reason}")]
    Unreachable {
        /// Why no solution exists.
        reason: String,
    },
    /// A configuration parameter outside its valid range.
    #[error("{what}: {reason}")]
    InvalidParameter {
        /// Which parameter.
        what: String,
        /// Why it is invalid.
        reason: String,
    },
    /// The URDF's chain is not shaped like a Panda, so the analytic solver does not apply.
    #[error("URDF chain does not match the Panda's structure: {reason}")]
    UnsupportedChain {
        /// What differs.
        reason: String,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, KinematicsError>;
