//! Franka's published joint and Cartesian limits, and the safety scale applied to them.
//!
//! Source: Franka's control parameters for the Panda (FER), as listed in docs/REFERENCE.md.

use crate::error::{KinematicsError, Result};

/// Number of arm joints.
pub const DOF: usize = 7;

/// A configuration of the seven arm joints, in radians.
pub type JointVector = [f64; DOF];

/// Per-joint limits: position, velocity, acceleration, jerk and torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    /// Lower position limit (rad).
    pub q_min: JointVector,
    /// Upper position limit (rad).
    pub q_max: JointVector,
    /// Velocity limit (rad/s).
    pub dq_max: JointVector,
    /// Acceleration limit (rad/s²).
    pub ddq_max: JointVector,
    /// Jerk limit (rad/s³).
    pub dddq_max: JointVector,
    /// Torque limit (Nm).
    pub tau_max: JointVector,
}

/// Franka's published limits for the Panda, unscaled.
pub const FRANKA_LIMITS: JointLimits = JointLimits {
    q_min: [
        -2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973,
    ],
    q_max: [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973],
    dq_max: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61],
    ddq_max: [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0],
    dddq_max: [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0],
    tau_max: [87.0, 87.0, 87.0, 87.0, 12.0, 12.0, 12.0],
};

impl JointLimits {
    /// The limits that keep within both `self` and `other`: the narrower range and the
    /// smaller bound of each.
    pub fn within(&self, other: &JointLimits) -> JointLimits {
        let min = |a: &JointVector, b: &JointVector| std::array::from_fn(|j| a[j].min(b[j]));
        let max = |a: &JointVector, b: &JointVector| std::array::from_fn(|j| a[j].max(b[j]));
        JointLimits {
            q_min: max(&self.q_min, &other.q_min),
            q_max: min(&self.q_max, &other.q_max),
            dq_max: min(&self.dq_max, &other.dq_max),
            ddq_max: min(&self.ddq_max, &other.ddq_max),
            dddq_max: min(&self.dddq_max, &other.dddq_max),
            tau_max: min(&self.tau_max, &other.tau_max),
        }
    }
}

/// Franka's Cartesian limits for the flange.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CartesianLimits {
    /// Translational velocity (m/s).
    pub velocity: f64,
    /// Translational acceleration (m/s²).
    pub acceleration: f64,
    /// Translational jerk (m/s³).
    pub jerk: f64,
    /// Rotational velocity (rad/s).
    pub angular_velocity: f64,
    /// Rotational acceleration (rad/s²).
    pub angular_acceleration: f64,
    /// Rotational jerk (rad/s³).
    pub angular_jerk: f64,
}

/// Franka's published Cartesian limits.
pub const FRANKA_CARTESIAN_LIMITS: CartesianLimits = CartesianLimits {
    velocity: 1.7,
    acceleration: 13.0,
    jerk: 6500.0,
    angular_velocity: 2.5,
    angular_acceleration: 25.0,
    angular_jerk: 12500.0,
};

/// Fractions of Franka's limits that the controller plans with.
///
/// The default is conservative: full velocity, a quarter of the accelerations (as MoveIt's
/// Panda configuration does), a quarter of the jerks, full torque, and a 1 mrad margin
/// inside the position limits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetyScale {
    /// Fraction of the velocity limits, in (0, 1].
    pub velocity: f64,
    /// Fraction of the acceleration limits, in (0, 1].
    pub acceleration: f64,
    /// Fraction of the jerk limits, in (0, 1].
    pub jerk: f64,
    /// Fraction of the torque limits, in (0, 1].
    pub torque: f64,
    /// Margin kept inside each position limit (rad), ≥ 0.
    pub position_margin: f64,
}

impl Default for SafetyScale {
    fn default() -> Self {
        Self {
            velocity: 1.0,
            acceleration: 0.25,
            jerk: 0.25,
            torque: 1.0,
            position_margin: 0.001,
        }
    }
}

impl SafetyScale {
    /// No scaling at all: Franka's limits as published.
    pub const FULL: SafetyScale = SafetyScale {
        velocity: 1.0,
        acceleration: 1.0,
        jerk: 1.0,
        torque: 1.0,
        position_margin: 0.0,
    };
}

impl JointLimits {
    /// These limits scaled by `scale`; a fraction outside (0, 1] or a negative margin is an error.
    pub fn scaled(&self, scale: &SafetyScale) -> Result<JointLimits> {
        for (name, value) in [
            ("velocity", scale.velocity),
            ("acceleration", scale.acceleration),
            ("jerk", scale.jerk),
            ("torque", scale.torque),
        ] {
            if !(value > 0.0 && value <= 1.0) {
                return Err(KinematicsError::InvalidParameter {
                    what: format!("safety scale {name}"),
                    reason: format!("{value} must lie in (0, 1]"),
                });
            }
        }
        let m = scale.position_margin;
        if !(0.0..0.1).contains(&m) {
            return Err(KinematicsError::InvalidParameter {
                what: "safety position margin".into(),
                reason: format!("{m} rad must lie in [0, 0.1)"),
            });
        }
        let mut out = *self;
        for j in 0..DOF {
            out.q_min[j] += m;
            out.q_max[j] -= m;
            out.dq_max[j] *= scale.velocity;
            out.ddq_max[j] *= scale.acceleration;
            out.dddq_max[j] *= scale.jerk;
            out.tau_max[j] *= scale.torque;
        }
        Ok(out)
    }

    /// True when every joint of `q` lies inside the position limits.
    pub fn contains(&self, q: &JointVector) -> bool {
        (0..DOF).all(|j| q[j] >= self.q_min[j] && q[j] <= self.q_max[j])
    }

    /// Checks a joint vector given as a slice: seven finite values inside the position limits.
    pub fn check_configuration(&self, q: &[f64]) -> Result<JointVector> {
        if q.len() != DOF {
            return Err(KinematicsError::JointCount {
                expected: DOF,
                got: q.len(),
            });
        }
        let mut out = [0.0; DOF];
        for (j, &v) in q.iter().enumerate() {
            if !v.is_finite() {
                return Err(KinematicsError::NonFinite {
                    what: format!("joint {}", j + 1),
                    value: v,
                });
            }
            if v < self.q_min[j] || v > self.q_max[j] {
                return Err(KinematicsError::OutsideLimits {
                    joint: j + 1,
                    value: v,
                    min: self.q_min[j],
                    max: self.q_max[j],
                });
            }
            out[j] = v;
        }
        Ok(out)
    }

    /// The middle of each joint's range.
    pub fn center(&self) -> JointVector {
        std::array::from_fn(|j| 0.5 * (self.q_min[j] + self.q_max[j]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_scale_is_a_quarter_of_the_accelerations() {
        let l = FRANKA_LIMITS.scaled(&SafetyScale::default()).unwrap();
        let moveit = [3.75, 1.875, 2.5, 3.125, 3.75, 5.0, 5.0];
        for (j, want) in moveit.iter().enumerate() {
            assert!((l.ddq_max[j] - want).abs() < 1e-12);
            assert_eq!(l.dq_max[j], FRANKA_LIMITS.dq_max[j]);
            assert!((l.q_max[j] - (FRANKA_LIMITS.q_max[j] - 0.001)).abs() < 1e-12);
        }
        assert_eq!(
            FRANKA_LIMITS.scaled(&SafetyScale::FULL).unwrap(),
            FRANKA_LIMITS
        );
    }

    #[test]
    fn invalid_scales_are_rejected() {
        for bad in [0.0, -0.5, 1.5, f64::NAN] {
            let scale = SafetyScale {
                jerk: bad,
                ..SafetyScale::default()
            };
            assert!(matches!(
                FRANKA_LIMITS.scaled(&scale),
                Err(KinematicsError::InvalidParameter { .. })
            ));
        }
        let margin = SafetyScale {
            position_margin: -0.1,
            ..SafetyScale::default()
        };
        assert!(FRANKA_LIMITS.scaled(&margin).is_err());
    }

    #[test]
    fn configuration_checks_name_the_joint() {
        let ok = [0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0];
        assert_eq!(FRANKA_LIMITS.check_configuration(&ok).unwrap(), ok);
        let mut nan = ok;
        nan[2] = f64::NAN;
        let err = FRANKA_LIMITS.check_configuration(&nan).unwrap_err();
        assert_eq!(err.to_string(), "joint 3 is not finite (NaN)");
        let mut high = ok;
        high[3] = 0.0;
        assert!(matches!(
            FRANKA_LIMITS.check_configuration(&high),
            Err(KinematicsError::OutsideLimits { joint: 4, .. })
        ));
        assert!(FRANKA_LIMITS.contains(&FRANKA_LIMITS.center()));
    }
}
