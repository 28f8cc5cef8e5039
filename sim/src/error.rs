//! The simulator's error type.

use std::path::PathBuf;

/// Everything that can go wrong in the simulator.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A scene file (or scene value) is malformed; `field` is its JSON path.
    #[error("scene {file}: {field}: {reason}")]
    Scene {
        /// The file, or `<memory>` for a scene built in code.
        file: String,
        /// The JSON path of the offending field, e.g. `objects[2].pose.quaternion`.
        field: String,
        /// What is wrong.
        reason: String,
    },
    /// A file could not be read or written.
    #[error("{file}: {reason}")]
    Io {
        /// The file.
        file: PathBuf,
        /// What failed.
        reason: String,
    },
    /// An object specification or mesh is unusable.
    #[error("object: {reason}")]
    Object {
        /// What is wrong.
        reason: String,
    },
    /// Scene generation could not place the objects.
    #[error("scene generation: {reason}")]
    Generation {
        /// Why.
        reason: String,
    },
    /// A kinematics query failed.
    #[error(transparent)]
    Kinematics(#[from] kinematics::KinematicsError),
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, SimError>;
