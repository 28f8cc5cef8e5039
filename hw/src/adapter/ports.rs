//! The adapter's iceoryx2 ports, opened on the contract's services.

use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::server::Server;
use iceoryx2::prelude::*;

use crate::error::{HwError, ipc};
use crate::messages::{
    AdapterRequest, AdapterResponse, GripperRequest, GripperResponse, RobotState, TrajectoryAck,
    TrajectoryHeader, TrajectoryPoint, services,
};
use crate::service;

/// Everything the adapter loop reads and writes.
pub struct AdapterPorts {
    /// Trajectories from the executive.
    pub trajectories: Server<ipc::Service, [TrajectoryPoint], TrajectoryHeader, TrajectoryAck, ()>,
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
            trajectories: service::trajectories(node)?
                .server_builder()
                .create()
                .map_err(ipc("trajectory server"))?,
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
