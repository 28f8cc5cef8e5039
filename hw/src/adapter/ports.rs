//! The adapter's iceoryx2 ports, opened on the contract's services.

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::server::Server;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

use crate::error::{HwError, ipc};
use crate::messages::{
    AdapterRequest, AdapterResponse, CameraFrame, GripperRequest, GripperResponse, JointCommand,
    RobotState, services,
};

/// Commands buffered per subscriber before the oldest is overwritten.
pub const COMMAND_BUFFER: usize = 64;

/// Opens the contract's service `name`.
pub fn service_name(name: &str) -> Result<ServiceName, HwError> {
    ServiceName::new(name).map_err(ipc(name))
}

/// Frames kept per camera subscriber.
const FRAME_BUFFER: usize = 2;

/// Opens (or creates) the camera frame service with the same settings on every side.
pub fn open_camera_service(
    node: &Node<ipc::Service>,
) -> Result<
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, CameraFrame, ()>,
    HwError,
> {
    node.service_builder(&service_name(services::CAMERA_FRAME)?)
        .publish_subscribe::<CameraFrame>()
        .max_subscribers(4)
        .max_publishers(1)
        .subscriber_max_buffer_size(FRAME_BUFFER)
        .history_size(0)
        .open_or_create()
        .map_err(ipc("camera frame service"))
}

/// Everything the adapter loop reads and writes.
pub struct AdapterPorts {
    /// Joint commands from the executive.
    pub commands: Subscriber<ipc::Service, JointCommand, ()>,
    /// Wakes the loop when a command was published.
    pub command_events: Listener<ipc::Service>,
    /// Robot states to the executive.
    pub states: Publisher<ipc::Service, RobotState, ()>,
    /// Tells the executive a state was published.
    pub state_events: Notifier<ipc::Service>,
    /// Adapter requests.
    pub adapter: Server<ipc::Service, AdapterRequest, (), AdapterResponse, ()>,
    /// Gripper requests.
    pub gripper: Server<ipc::Service, GripperRequest, (), GripperResponse, ()>,
}

impl AdapterPorts {
    /// Opens (or creates) every service of the contract on `node`.
    pub fn open(node: &Node<ipc::Service>) -> Result<Self, HwError> {
        let commands = node
            .service_builder(&service_name(services::JOINT_COMMAND)?)
            .publish_subscribe::<JointCommand>()
            .subscriber_max_buffer_size(COMMAND_BUFFER)
            .open_or_create()
            .map_err(ipc("joint command service"))?
            .subscriber_builder()
            .buffer_size(COMMAND_BUFFER)
            .create()
            .map_err(ipc("joint command subscriber"))?;
        let command_events = node
            .service_builder(&service_name(services::JOINT_COMMAND_EVENT)?)
            .event()
            .open_or_create()
            .map_err(ipc("joint command event"))?
            .listener_builder()
            .create()
            .map_err(ipc("joint command listener"))?;
        let states = node
            .service_builder(&service_name(services::ROBOT_STATE)?)
            .publish_subscribe::<RobotState>()
            .open_or_create()
            .map_err(ipc("robot state service"))?
            .publisher_builder()
            .create()
            .map_err(ipc("robot state publisher"))?;
        let state_events = node
            .service_builder(&service_name(services::ROBOT_STATE_EVENT)?)
            .event()
            .open_or_create()
            .map_err(ipc("robot state event"))?
            .notifier_builder()
            .create()
            .map_err(ipc("robot state notifier"))?;
        let adapter = node
            .service_builder(&service_name(services::ADAPTER)?)
            .request_response::<AdapterRequest, AdapterResponse>()
            .open_or_create()
            .map_err(ipc("adapter service"))?
            .server_builder()
            .create()
            .map_err(ipc("adapter server"))?;
        let gripper = node
            .service_builder(&service_name(services::GRIPPER)?)
            .request_response::<GripperRequest, GripperResponse>()
            .open_or_create()
            .map_err(ipc("gripper service"))?
            .server_builder()
            .create()
            .map_err(ipc("gripper server"))?;
        Ok(Self {
            commands,
            command_events,
            states,
            state_events,
            adapter,
            gripper,
        })
    }
}
