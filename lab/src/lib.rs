//! The offline laboratory beside the controller: grasp planners evaluated on held-out
//! simulated scenes, training-data export, mining the planner's own proposals, all on the
//! simulator and the controller's own libraries.

pub mod dataset;
pub mod eval;
pub mod mine;
pub mod parallel;

/// What a laboratory job fails with: the error of whichever library failed, in words.
pub type LabError = Box<dyn std::error::Error>;
