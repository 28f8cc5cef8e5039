//! The iceoryx2 hardware contract, the clutch-hw adapter, the driver trait, and the sim and mock drivers.
//!
//! This crate's contents arrive with its issue; see docs/ARCHITECTURE.md for its place.
