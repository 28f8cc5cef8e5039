//! Opening the contract's services with the same settings on every side (iceoryx2 refuses
//! to open a service whose settings or payload type differ from its creator's).

use std::time::Duration;

use iceoryx2::config::Config;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, publish_subscribe, request_response};

use crate::error::{HwError, ipc};
use crate::messages::{
    AdapterRequest, AdapterResponse, CameraFrame, GripperRequest, GripperResponse, RobotState,
    TrajectoryAck, TrajectoryHeader, TrajectoryPoint, services,
};

/// States buffered per subscriber: a client descheduled for up to a second still sees each.
pub const STATE_BUFFER: usize = 1024;
/// Frames kept per camera subscriber.
const FRAME_BUFFER: usize = 2;

/// Keeps iceoryx2 to errors on stderr (it warns that it runs on its default config, which
/// is what clutch wants); `IOX2_LOG_LEVEL` still sets another level.
pub fn quiet_iceoryx2() {
    set_log_level_from_env_or(LogLevel::Error);
}

/// How long opening a service waits for another process to finish creating it. iceoryx2's
/// default of 1 s is too short when both sides start together on a loaded machine (the
/// creator descheduled mid-creation makes the opener fail with `HangsInCreation`).
pub const CREATION_TIMEOUT: Duration = Duration::from_secs(10);

/// A node of this process (`what` names it in errors), opening services with
/// [`CREATION_TIMEOUT`]; iceoryx2 is quietened first.
pub fn node(what: &str) -> Result<Node<ipc::Service>, HwError> {
    quiet_iceoryx2();
    let mut config = Config::global_config().clone();
    config.global.creation_timeout = CREATION_TIMEOUT;
    NodeBuilder::new()
        .config(&config)
        .create::<ipc::Service>()
        .map_err(ipc(what))
}

/// The iceoryx2 name of the contract's service `name`.
pub fn service_name(name: &str) -> Result<ServiceName, HwError> {
    ServiceName::new(name).map_err(ipc(name))
}

/// The trajectory service: requests of setpoints (a slice) under a [`TrajectoryHeader`],
/// each answered by one [`TrajectoryAck`].
pub fn trajectories(
    node: &Node<ipc::Service>,
) -> Result<
    request_response::PortFactory<
        ipc::Service,
        [TrajectoryPoint],
        TrajectoryHeader,
        TrajectoryAck,
        (),
    >,
    HwError,
> {
    node.service_builder(&service_name(services::TRAJECTORY)?)
        .request_response::<[TrajectoryPoint], TrajectoryAck>()
        .request_user_header::<TrajectoryHeader>()
        .open_or_create()
        .map_err(ipc("trajectory service"))
}

/// The robot state service.
pub fn states(
    node: &Node<ipc::Service>,
) -> Result<publish_subscribe::PortFactory<ipc::Service, RobotState, ()>, HwError> {
    node.service_builder(&service_name(services::ROBOT_STATE)?)
        .publish_subscribe::<RobotState>()
        .subscriber_max_buffer_size(STATE_BUFFER)
        .open_or_create()
        .map_err(ipc("robot state service"))
}

/// True when an adapter publishes robot states now. Nodes of dead processes are removed
/// first, so that an adapter killed before does not count.
pub fn adapter_running(node: &Node<ipc::Service>) -> Result<bool, HwError> {
    node.try_cleanup_dead_nodes();
    Ok(states(node)?.dynamic_config().number_of_publishers() > 0)
}

/// An event service (`services::*_EVENT`).
pub fn events(
    node: &Node<ipc::Service>,
    name: &str,
) -> Result<event::PortFactory<ipc::Service>, HwError> {
    node.service_builder(&service_name(name)?)
        .event()
        .open_or_create()
        .map_err(ipc(name))
}

/// The adapter request service.
pub fn adapter(
    node: &Node<ipc::Service>,
) -> Result<
    request_response::PortFactory<ipc::Service, AdapterRequest, (), AdapterResponse, ()>,
    HwError,
> {
    node.service_builder(&service_name(services::ADAPTER)?)
        .request_response::<AdapterRequest, AdapterResponse>()
        .open_or_create()
        .map_err(ipc("adapter service"))
}

/// The gripper request service.
pub fn gripper(
    node: &Node<ipc::Service>,
) -> Result<
    request_response::PortFactory<ipc::Service, GripperRequest, (), GripperResponse, ()>,
    HwError,
> {
    node.service_builder(&service_name(services::GRIPPER)?)
        .request_response::<GripperRequest, GripperResponse>()
        .open_or_create()
        .map_err(ipc("gripper service"))
}

/// The camera frame service.
pub fn camera(
    node: &Node<ipc::Service>,
) -> Result<publish_subscribe::PortFactory<ipc::Service, CameraFrame, ()>, HwError> {
    node.service_builder(&service_name(services::CAMERA_FRAME)?)
        .publish_subscribe::<CameraFrame>()
        .max_subscribers(4)
        .max_publishers(1)
        .subscriber_max_buffer_size(FRAME_BUFFER)
        .history_size(0)
        .open_or_create()
        .map_err(ipc("camera frame service"))
}
