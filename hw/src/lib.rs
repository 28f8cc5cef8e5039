//! The hardware side of clutch: the iceoryx2 message contract (`messages`), the client the
//! executive talks through (`client`), the driver trait with the mock Franka driver and the
//! simulated robot (`driver`), and the adapter loop (`adapter`) that the `clutch-hw` process
//! runs.

pub mod adapter;
pub mod client;
pub mod clock;
pub mod config;
pub mod driver;
pub mod error;
pub mod messages;
pub mod service;
pub mod worker;

pub use error::HwError;
