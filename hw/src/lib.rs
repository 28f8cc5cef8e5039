//! The hardware side of clutch: the iceoryx2 message contract (`messages`), the driver trait
//! with the mock Franka driver (`driver`), and the adapter loop (`adapter`) that the
//! `clutch-hw` process runs. The simulated robot driver arrives with the rest of issue 6.

pub mod adapter;
pub mod driver;
pub mod error;
pub mod messages;

pub use error::HwError;
