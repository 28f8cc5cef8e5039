//! Perception's error type.

/// Everything that can go wrong turning an observation into clouds.
#[derive(Debug, thiserror::Error)]
pub enum PerceptionError {
    /// Image sizes or camera parameters do not fit together.
    #[error("observation: {reason}")]
    Observation {
        /// What does not fit.
        reason: String,
    },
    /// No table plane could be found.
    #[error("table plane: {reason}")]
    NoTable {
        /// Why.
        reason: String,
    },
    /// The target has no points.
    #[error("target label {label}: {reason}")]
    Target {
        /// The target's label.
        label: u16,
        /// Why.
        reason: String,
    },
    /// A parameter outside its valid range.
    #[error("{what}: {reason}")]
    InvalidParameter {
        /// Which parameter.
        what: String,
        /// Why.
        reason: String,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, PerceptionError>;
