//! The limits motions are planned with: Franka's joint limits under a safety scale, and the
//! Cartesian speed of straight-line segments.

use kinematics::{FRANKA_LIMITS, JointLimits, SafetyScale};

use crate::error::{PlannerError, Result};

/// Limits for planning motions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionLimits {
    /// Joint limits, already scaled.
    pub joint: JointLimits,
    /// The scale applied to Franka's limits.
    pub scale: SafetyScale,
    /// Largest TCP speed on straight-line segments (m/s).
    pub cartesian_speed: f64,
    /// Largest TCP acceleration on straight-line segments (m/s²).
    pub cartesian_acceleration: f64,
    /// Largest TCP jerk on straight-line segments (m/s³).
    pub cartesian_jerk: f64,
    /// Largest rotation speed on straight-line segments (rad/s).
    pub cartesian_angular_speed: f64,
}

impl MotionLimits {
    /// Franka's limits under `scale`, with the given straight-line TCP speed (m/s).
    pub fn new(scale: SafetyScale, cartesian_speed: f64) -> Result<Self> {
        if !(cartesian_speed.is_finite() && cartesian_speed > 0.0 && cartesian_speed <= 1.7) {
            return Err(PlannerError::InvalidInput {
                what: "Cartesian speed".into(),
                reason: format!("{cartesian_speed} m/s must lie in (0, 1.7] (Franka's limit)"),
            });
        }
        Ok(Self {
            joint: FRANKA_LIMITS.scaled(&scale)?,
            scale,
            cartesian_speed,
            cartesian_acceleration: 10.0 * cartesian_speed,
            cartesian_jerk: 100.0 * cartesian_speed,
            cartesian_angular_speed: 0.5,
        })
    }
}

impl Default for MotionLimits {
    /// The default safety scale (full velocity, quarter accelerations and jerks) and 0.1 m/s
    /// along straight lines.
    fn default() -> Self {
        Self::new(SafetyScale::default(), 0.1).expect("the default limits are valid")
    }
}
