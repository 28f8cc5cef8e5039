//! What the connected robot says about itself, in the contract's terms: its joint limits from
//! the URDF it serves, and its error flags as the contract's bits.

use franka::FciVersion;
use kinematics::{DOF, FRANKA_LIMITS, JointLimits};

use crate::messages::errors;

/// The contract's bits for Franka's error names: each the contract names as itself, any
/// other as `robot_error`.
pub fn error_bits(names: &[&str]) -> u64 {
    names
        .iter()
        .map(|name| {
            errors::NAMES
                .iter()
                .find(|(_, n)| n == name)
                .map_or(errors::ROBOT_ERROR, |(b, _)| *b)
        })
        .fold(0, |a, b| a | b)
}

/// The joint limits of the URDF a robot serves: position, velocity and torque of its joints
/// `*joint1` … `*joint7`, acceleration and jerk from Franka's rate limits for `version`.
pub fn served_limits(urdf: &str, version: FciVersion) -> Result<JointLimits, String> {
    let robot = urdf_rs::read_from_string(urdf).map_err(|e| e.to_string())?;
    let mut limits = match version {
        FciVersion::V5 => JointLimits {
            ddq_max: franka::rate_limiting::fer::MAX_JOINT_ACCELERATION,
            dddq_max: franka::rate_limiting::fer::MAX_JOINT_JERK,
            ..FRANKA_LIMITS
        },
        FciVersion::V10 => JointLimits {
            ddq_max: franka::rate_limiting::MAX_JOINT_ACCELERATION,
            dddq_max: franka::rate_limiting::MAX_JOINT_JERK,
            ..FRANKA_LIMITS
        },
    };
    for j in 0..DOF {
        let suffix = format!("joint{}", j + 1);
        let joint = robot
            .joints
            .iter()
            .find(|joint| {
                joint.name.ends_with(&suffix)
                    && !joint.name.contains("finger")
                    && matches!(joint.joint_type, urdf_rs::JointType::Revolute)
            })
            .ok_or_else(|| format!("no revolute joint named *{suffix}"))?;
        let l = &joint.limit;
        if !(l.lower < l.upper && l.velocity > 0.0 && l.effort > 0.0) {
            return Err(format!(
                "{}: limits lower {} upper {} velocity {} effort {} are not a range",
                joint.name, l.lower, l.upper, l.velocity, l.effort
            ));
        }
        limits.q_min[j] = l.lower;
        limits.q_max[j] = l.upper;
        limits.dq_max[j] = l.velocity;
        limits.tau_max[j] = l.effort;
    }
    Ok(limits)
}

#[cfg(test)]
mod tests {
    use super::*;

    const URDF: &str = r#"<robot name="fr3">
  <link name="base"/>
  <joint name="fr3_joint1" type="revolute"><parent link="base"/><child link="l1"/>
    <limit effort="87.0" lower="-2.7501" upper="2.7501" velocity="2.62"/></joint><link name="l1"/>
  <joint name="fr3_joint2" type="revolute"><parent link="l1"/><child link="l2"/>
    <limit effort="87.0" lower="-1.7918" upper="1.7918" velocity="2.62"/></joint><link name="l2"/>
  <joint name="fr3_joint3" type="revolute"><parent link="l2"/><child link="l3"/>
    <limit effort="87.0" lower="-2.9065" upper="2.9065" velocity="2.62"/></joint><link name="l3"/>
  <joint name="fr3_joint4" type="revolute"><parent link="l3"/><child link="l4"/>
    <limit effort="87.0" lower="-3.0481" upper="-0.1458" velocity="2.62"/></joint><link name="l4"/>
  <joint name="fr3_joint5" type="revolute"><parent link="l4"/><child link="l5"/>
    <limit effort="12.0" lower="-2.8101" upper="2.8101" velocity="5.26"/></joint><link name="l5"/>
  <joint name="fr3_joint6" type="revolute"><parent link="l5"/><child link="l6"/>
    <limit effort="12.0" lower="0.5409" upper="4.5205" velocity="4.18"/></joint><link name="l6"/>
  <joint name="fr3_joint7" type="revolute"><parent link="l6"/><child link="l7"/>
    <limit effort="12.0" lower="-3.0196" upper="3.0196" velocity="5.26"/></joint><link name="l7"/>
</robot>"#;

    #[test]
    fn a_served_urdf_gives_the_robots_own_limits() {
        let l = served_limits(URDF, FciVersion::V10).unwrap();
        assert_eq!(l.q_min[5], 0.5409);
        assert_eq!(l.q_max[3], -0.1458);
        assert_eq!(l.dq_max[5], 4.18);
        assert_eq!(l.tau_max[4], 12.0);
        assert!(l.ddq_max.iter().all(|&a| a < 10.0 && a > 9.9));
        assert!(l.dddq_max.iter().all(|&j| j < 5000.0 && j > 4999.0));
        let broken = URDF.replace("fr3_joint6", "fr3_wrist");
        let e = served_limits(&broken, FciVersion::V10).unwrap_err();
        assert!(e.contains("*joint6"), "{e}");
        let inverted = URDF.replace(
            r#"lower="0.5409" upper="4.5205""#,
            r#"lower="4.5" upper="0.5""#,
        );
        let e = served_limits(&inverted, FciVersion::V10).unwrap_err();
        assert!(e.contains("not a range"), "{e}");
    }

    #[test]
    fn franka_error_names_map_onto_the_contracts() {
        assert_eq!(
            error_bits(&["joint_motion_generator_position_limits_violation"]),
            errors::POSITION_LIMITS
        );
        assert_eq!(
            error_bits(&["communication_constraints_violation", "joint_reflex"]),
            errors::COMMUNICATION_CONSTRAINTS | errors::JOINT_REFLEX
        );
        assert_eq!(error_bits(&["cartesian_reflex"]), errors::CARTESIAN_REFLEX);
        assert_eq!(error_bits(&["power_limit_violation"]), errors::ROBOT_ERROR);
        assert_eq!(error_bits(&[]), 0);
    }
}
