//! The online controller: the pick-sequence state machine, clearing and blocker removal, the
//! robot behind `clutch-hw`, the operator's service, and the pictures and recordings of what
//! it did. It links no simulator.

pub mod adapter_process;
pub mod clear;
pub mod operator;
pub mod pick;
pub mod pick_motion;
pub mod picture;
pub mod plan_pictures;
pub mod recording;
pub mod robot;
