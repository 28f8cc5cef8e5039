//! The hardware side of clutch: the iceoryx2 message contract (`messages`), and — arriving
//! with issue 6 — the `clutch-hw` adapter, the driver trait, and the sim and mock drivers.

pub mod driver;
pub mod messages;
