//! The hardware crate's error type.

/// Everything that can go wrong in the adapter or a client.
#[derive(Debug, thiserror::Error)]
pub enum HwError {
    /// An iceoryx2 call failed.
    #[error("iceoryx2: {what}: {reason}")]
    Ipc {
        /// What was being done.
        what: String,
        /// What iceoryx2 said.
        reason: String,
    },
    /// A bad argument or configuration.
    #[error("{0}")]
    Config(String),
    /// Another adapter already drives the robot (its robot state service has a publisher).
    #[error(
        "another clutch-hw is already running (the robot state service has its publisher); stop it first"
    )]
    AdapterRunning,
    /// This process may not use the services (they belong to another user).
    #[error("{0}")]
    Access(String),
    /// The other process did not answer in time.
    #[error("timeout: {0}")]
    Timeout(String),
}

/// Wraps an iceoryx2 error with what was being done.
pub fn ipc<E: std::fmt::Debug>(what: &str) -> impl FnOnce(E) -> HwError + '_ {
    move |e| HwError::Ipc {
        what: what.to_string(),
        reason: format!("{e:?}"),
    }
}
