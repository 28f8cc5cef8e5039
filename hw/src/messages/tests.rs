use super::*;

#[test]
fn layouts_are_as_documented() {
    assert_eq!(std::mem::size_of::<TrajectoryPoint>(), 168);
    assert_eq!(std::mem::size_of::<TrajectoryHeader>(), 96);
    assert_eq!(std::mem::size_of::<TrajectoryAck>(), 40);
    assert_eq!(std::mem::size_of::<RobotState>(), 248);
    assert_eq!(std::mem::size_of::<GripperRequest>(), 48);
    assert_eq!(std::mem::size_of::<GripperResponse>(), 16);
    assert_eq!(std::mem::size_of::<AdapterRequest>(), 4);
    assert_eq!(std::mem::size_of::<AdapterResponse>(), 24);
    assert!(std::mem::size_of::<CameraFrame>() > 1_800_000);
    assert!(services::TRAJECTORY.contains(&format!("v{CONTRACT_VERSION}")));
}

#[test]
fn bad_messages_are_named() {
    let g = GripperRequest {
        action: GripperAction::Grasp as u32,
        width: 0.2,
        speed: 0.1,
        force: 20.0,
        epsilon_inner: 0.005,
        epsilon_outer: 0.005,
    };
    assert!(g.validate().unwrap_err().contains("width"));
    let g = GripperRequest {
        width: 0.03,
        force: 100.0,
        ..g
    };
    assert!(g.validate().unwrap_err().contains("force"));
    let bad = GripperRequest { action: 9, ..g };
    assert!(bad.validate().unwrap_err().contains("unknown action"));
    assert_eq!(RobotMode::from_wire(2), Some(RobotMode::Reflex));
    assert_eq!(
        errors::names(errors::JOINT_REFLEX | errors::VELOCITY_DISCONTINUITY),
        [
            "joint_motion_generator_velocity_discontinuity",
            "joint_reflex"
        ]
    );
    let ack = TrajectoryAck {
        id: 3,
        refusal: Refusal::VelocityLimits as u32,
        joint: 4,
        index: 120,
        value: 2.5,
        limit: 2.175,
    };
    assert_eq!(
        ack.reason(),
        "joint_motion_generator_velocity_limits_violation at setpoint 120: joint 4 at \
         2.500000 (limit 2.175000)"
    );
    let busy = TrajectoryAck {
        refusal: Refusal::Busy as u32,
        joint: 0,
        ..ack
    };
    assert_eq!(busy.reason(), "busy_with_another_motion");
}
