//! The offline laboratory beside the controller: grasp planners evaluated on held-out
//! simulated scenes, training-data export, mining the planner's own proposals, all on the
//! simulator and the controller's own libraries.

pub mod dataset;
pub mod eval;
pub mod mine;
pub mod parallel;

/// What a laboratory job fails with: the library that failed and why, or bad input in words.
#[derive(Debug, thiserror::Error)]
pub enum LabError {
    /// The simulator failed: a scene, a render, a trial.
    #[error(transparent)]
    Sim(#[from] sim::SimError),
    /// Grasp or motion planning failed: a model, an input.
    #[error(transparent)]
    Planner(#[from] planner::PlannerError),
    /// The arm's model or kinematics failed.
    #[error(transparent)]
    Kinematics(#[from] kinematics::KinematicsError),
    /// Perception failed on a rendered frame.
    #[error(transparent)]
    Perception(#[from] perception::PerceptionError),
    /// A file could not be read or written.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// A JSON file is malformed.
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// Bad input, or a job that failed, in words.
    #[error("{0}")]
    Invalid(String),
}

impl From<String> for LabError {
    fn from(reason: String) -> Self {
        LabError::Invalid(reason)
    }
}

impl From<&str> for LabError {
    fn from(reason: &str) -> Self {
        LabError::Invalid(reason.to_string())
    }
}
