//! Franka's errors as bits of [`super::RobotState::errors`].

/// `joint_position_motion_generator_start_pose_invalid`
pub const START_POSE_INVALID: u64 = 1 << 0;
/// `joint_motion_generator_position_limits_violation`
pub const POSITION_LIMITS: u64 = 1 << 1;
/// `joint_motion_generator_velocity_limits_violation`
pub const VELOCITY_LIMITS: u64 = 1 << 2;
/// `joint_motion_generator_velocity_discontinuity`
pub const VELOCITY_DISCONTINUITY: u64 = 1 << 3;
/// `joint_motion_generator_acceleration_discontinuity`
pub const ACCELERATION_DISCONTINUITY: u64 = 1 << 4;
/// `communication_constraints_violation`: 20 lost packets in a row.
pub const COMMUNICATION_CONSTRAINTS: u64 = 1 << 5;
/// A command that was malformed (NaN, out of range).
pub const INVALID_COMMAND: u64 = 1 << 6;
/// The emergency stop was pressed.
pub const EMERGENCY_STOP: u64 = 1 << 7;
/// The driver stopped answering.
pub const DRIVER_FROZEN: u64 = 1 << 8;
/// `joint_reflex`: a joint's torque passed its collision threshold (an external
/// collision).
pub const JOINT_REFLEX: u64 = 1 << 9;

/// `cartesian_reflex`: a Cartesian force passed its collision threshold.
pub const CARTESIAN_REFLEX: u64 = 1 << 10;
/// `joint_position_limits_violation`: a measured joint position left its range.
pub const JOINT_POSITION_LIMITS: u64 = 1 << 11;
/// `joint_velocity_violation`: a measured joint velocity passed its limit.
pub const JOINT_VELOCITY: u64 = 1 << 12;
/// `self_collision_avoidance_violation`: the arm came too close to itself.
pub const SELF_COLLISION: u64 = 1 << 13;
/// Any other of a real robot's errors (the adapter's log names it).
pub const ROBOT_ERROR: u64 = 1 << 14;

/// The flags that say the link between the adapter and the robot failed, not the
/// motion: the arm stopped because setpoints did not reach it, and may go on once
/// recovered.
pub const LINK: u64 = COMMUNICATION_CONSTRAINTS;

/// Every flag with its name.
pub const NAMES: [(u64, &str); 15] = [
    (
        START_POSE_INVALID,
        "joint_position_motion_generator_start_pose_invalid",
    ),
    (
        POSITION_LIMITS,
        "joint_motion_generator_position_limits_violation",
    ),
    (
        VELOCITY_LIMITS,
        "joint_motion_generator_velocity_limits_violation",
    ),
    (
        VELOCITY_DISCONTINUITY,
        "joint_motion_generator_velocity_discontinuity",
    ),
    (
        ACCELERATION_DISCONTINUITY,
        "joint_motion_generator_acceleration_discontinuity",
    ),
    (
        COMMUNICATION_CONSTRAINTS,
        "communication_constraints_violation",
    ),
    (INVALID_COMMAND, "invalid_command"),
    (EMERGENCY_STOP, "emergency_stop"),
    (DRIVER_FROZEN, "driver_frozen"),
    (JOINT_REFLEX, "joint_reflex"),
    (CARTESIAN_REFLEX, "cartesian_reflex"),
    (JOINT_POSITION_LIMITS, "joint_position_limits_violation"),
    (JOINT_VELOCITY, "joint_velocity_violation"),
    (SELF_COLLISION, "self_collision_avoidance_violation"),
    (ROBOT_ERROR, "robot_error"),
];

/// The names of the flags set in `bits`.
pub fn names(bits: u64) -> Vec<&'static str> {
    NAMES
        .iter()
        .filter(|(b, _)| bits & b != 0)
        .map(|(_, n)| *n)
        .collect()
}
