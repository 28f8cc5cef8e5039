//! Numerical IK: damped least squares on the grasp frame's Jacobian, clamped to the joint
//! limits. Used to polish analytic solutions and as the fallback where the closed form finds
//! none (singular shoulder or wrist, solutions just outside a limit).

use nalgebra::{Isometry3, Matrix6, Vector6};

use crate::limits::{DOF, JointLimits, JointVector};
use crate::model::PandaModel;
use crate::pose::pose_error;

/// Settings of the damped-least-squares iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefineConfig {
    /// Iterations before giving up.
    pub max_iterations: usize,
    /// Damping λ of (J Jᵀ + λ² I).
    pub damping: f64,
    /// Largest joint step per iteration (rad, infinity norm).
    pub max_step: f64,
    /// Stop once the position error is below this (m).
    pub position_tolerance: f64,
    /// Stop once the rotation error is below this (rad).
    pub rotation_tolerance: f64,
}

impl Default for RefineConfig {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            damping: 1e-3,
            max_step: 0.2,
            position_tolerance: 1e-9,
            rotation_tolerance: 1e-8,
        }
    }
}

/// The result of a refinement: the configuration reached and its remaining error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refined {
    /// Joint configuration, inside the limits.
    pub q: JointVector,
    /// Remaining position error (m).
    pub position_error: f64,
    /// Remaining rotation error (rad).
    pub rotation_error: f64,
    /// Iterations taken.
    pub iterations: usize,
}

/// Moves `start` (clamped into the limits) towards a grasp frame at `target` by damped least
/// squares and returns where it ended, converged or not.
pub fn refine(
    model: &PandaModel,
    limits: &JointLimits,
    config: &RefineConfig,
    target: &Isometry3<f64>,
    start: &JointVector,
) -> Refined {
    let mut q: JointVector =
        std::array::from_fn(|j| start[j].clamp(limits.q_min[j], limits.q_max[j]));
    let mut iterations = 0;
    loop {
        let (pose, jac) = model.grasp_jacobian(&q);
        let (dp, dr) = pose_error(&pose, target);
        if (dp <= config.position_tolerance && dr <= config.rotation_tolerance)
            || iterations >= config.max_iterations
        {
            return Refined {
                q,
                position_error: dp,
                rotation_error: dr,
                iterations,
            };
        }
        iterations += 1;
        let dpos = target.translation.vector - pose.translation.vector;
        let drot = (target.rotation * pose.rotation.inverse()).scaled_axis();
        let err = Vector6::new(dpos.x, dpos.y, dpos.z, drot.x, drot.y, drot.z);
        let jjt = jac * jac.transpose() + Matrix6::identity() * (config.damping * config.damping);
        let Some(chol) = jjt.cholesky() else {
            return Refined {
                q,
                position_error: dp,
                rotation_error: dr,
                iterations,
            };
        };
        let dq = jac.transpose() * chol.solve(&err);
        let biggest = dq.amax();
        let scale = if biggest > config.max_step {
            config.max_step / biggest
        } else {
            1.0
        };
        for j in 0..DOF {
            q[j] = (q[j] + scale * dq[j]).clamp(limits.q_min[j], limits.q_max[j]);
        }
    }
}
