//! Opening the contract's services with the same settings on every side (iceoryx2 refuses
//! to open a service whose settings or payload type differ from its creator's).

use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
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

/// The environment variable that gives clutch's iceoryx2 files a prefix of their own
/// (default iceoryx2's `iox2_`): processes with the same prefix see each other, and no one
/// else — two cells on one host, or a soak run beside the tests.
pub const PREFIX_VARIABLE: &str = "CLUTCH_IPC_PREFIX";

/// The prefix of this process's iceoryx2 files: `$CLUTCH_IPC_PREFIX`, else iceoryx2's own.
pub fn file_prefix() -> String {
    std::env::var_os(PREFIX_VARIABLE).map_or_else(
        || Config::global_config().global.prefix.to_string(),
        |p| p.to_string_lossy().into_owned(),
    )
}

/// iceoryx2's folder of nodes, services and event sockets (its shared memory is in
/// `/dev/shm`).
pub fn root_folder() -> PathBuf {
    PathBuf::from(Config::global_config().global.root_path().to_string())
}

/// A node of this process (`what` names it in errors), opening services with
/// [`CREATION_TIMEOUT`]; iceoryx2 is quietened first. Refused unless iceoryx2's folder is
/// this user's own and closed to other users' writes: every file iceoryx2 creates in it
/// and in shared memory is readable and writable by its owner only, so clutch's services
/// are open to the processes of the user who started them, and to no one else.
pub fn node(what: &str) -> Result<Node<ipc::Service>, HwError> {
    quiet_iceoryx2();
    check_folder_owner(&root_folder())?;
    let mut config = Config::global_config().clone();
    config.global.creation_timeout = CREATION_TIMEOUT;
    let prefix = file_prefix();
    config.global.prefix = iceoryx2::prelude::FileName::new(prefix.as_bytes()).map_err(|e| {
        HwError::Config(format!(
            "{PREFIX_VARIABLE}={prefix}: not a file name prefix ({e:?})"
        ))
    })?;
    NodeBuilder::new()
        .config(&config)
        .create::<ipc::Service>()
        .map_err(ipc(what))
}

/// Refuses `folder` (iceoryx2's) when another user owns it, or when others may write into
/// it (they could plant a service of their own there); a folder not there yet is created by
/// iceoryx2, owned by this user, open to no one else's writes.
fn check_folder_owner(folder: &Path) -> Result<(), HwError> {
    let meta = match std::fs::metadata(folder) {
        Ok(m) => m,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(HwError::Access(format!("{}: {e}", folder.display()))),
    };
    // SAFETY: geteuid has no preconditions and cannot fail.
    let me = unsafe { libc::geteuid() };
    if meta.uid() != me {
        return Err(HwError::Access(format!(
            "iceoryx2's folder {} belongs to uid {}, not to this process's uid {me}: clutch's \
             services are open to the user who started them only (docs/operator.md)",
            folder.display(),
            meta.uid()
        )));
    }
    if meta.mode() & 0o022 != 0 {
        return Err(HwError::Access(format!(
            "iceoryx2's folder {} can be written by other users (mode {:o}): with no clutch \
             process running, remove it so that it is created anew, closed to them",
            folder.display(),
            meta.mode() & 0o7777
        )));
    }
    Ok(())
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
