//! The planner's error type.

use kinematics::KinematicsError;

/// Everything that can go wrong while planning.
#[derive(Debug, thiserror::Error)]
pub enum PlannerError {
    /// A kinematics query failed (bad input, unreachable pose, …).
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// The trajectory generator rejected the problem.
    #[error("trajectory generation failed: {reason}")]
    Trajectory {
        /// What the generator said.
        reason: String,
    },
    /// A straight Cartesian segment could not be followed.
    #[error("Cartesian {segment} segment fails at {percent:.0}% of the way: {reason}")]
    CartesianPath {
        /// Which segment (approach, lift, retreat, …).
        segment: String,
        /// How far along the line (0–100).
        percent: f64,
        /// Why.
        reason: String,
    },
    /// The motion runs the arm into something.
    #[error("{segment} collides at t = {time:.3} s: {what}")]
    Collision {
        /// Which segment.
        segment: String,
        /// Time from the start of the motion (s).
        time: f64,
        /// What touches what.
        what: String,
    },
    /// A network file is missing, damaged or does not match its manifest.
    #[error("model {path}: {reason}")]
    Model {
        /// The file (or graph) concerned.
        path: String,
        /// What is wrong, and how to regenerate it.
        reason: String,
    },
    /// An input outside its valid range.
    #[error("{what}: {reason}")]
    InvalidInput {
        /// Which input.
        what: String,
        /// Why.
        reason: String,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = std::result::Result<T, PlannerError>;
