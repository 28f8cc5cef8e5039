//! The adapter's iceoryx2 ports, opened on the contract's services.

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::server::Server;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;

use crate::error::{HwError, ipc};
use crate::messages::{
    AdapterRequest, AdapterResponse, GripperRequest, GripperResponse, JointCommand, RobotState,
    services,
};
use crate::service::{self, COMMAND_BUFFER};

/// Everything the adapter loop reads and writes.
pub struct AdapterPorts {
    /// Joint commands from the executive.
    pub commands: Subscriber<ipc::Service, JointCommand, ()>,
    /// Wakes the loop when a command was published (or its window timer fired).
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
        Ok(Self {
            commands: service::commands(node)?
                .subscriber_builder()
                .buffer_size(COMMAND_BUFFER)
                .create()
                .map_err(ipc("joint command subscriber"))?,
            command_events: service::events(node, services::JOINT_COMMAND_EVENT)?
                .listener_builder()
                .create()
                .map_err(ipc("joint command listener"))?,
            states: service::states(node)?
                .publisher_builder()
                .create()
                .map_err(ipc("robot state publisher"))?,
            state_events: service::events(node, services::ROBOT_STATE_EVENT)?
                .notifier_builder()
                .create()
                .map_err(ipc("robot state notifier"))?,
            adapter: service::adapter(node)?
                .server_builder()
                .create()
                .map_err(ipc("adapter server"))?,
            gripper: service::gripper(node)?
                .server_builder()
                .create()
                .map_err(ipc("gripper server"))?,
        })
    }
}
