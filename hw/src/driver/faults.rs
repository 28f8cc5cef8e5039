//! The fault schedule both drivers play for the executive's fault tests: an emergency stop,
//! a reflex, a lost link or a frozen driver at a given cycle.

use super::arm::FollowingArm;
use crate::messages::errors;

/// A fault a driver plays at a given cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// The emergency stop is pressed.
    EmergencyStop,
    /// A reflex (as on an external collision).
    Reflex,
    /// The link to the controller drops (`communication_constraints_violation`, as after
    /// 20 lost packets in a row).
    LinkLost,
    /// The driver stops producing new states.
    Frozen,
}

/// Faults and the cycles they happen at.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FaultSchedule {
    faults: Vec<(u64, Fault)>,
    frozen: bool,
}

impl FaultSchedule {
    /// The schedule of `faults` (cycle, fault).
    pub fn new(faults: Vec<(u64, Fault)>) -> Self {
        Self {
            faults,
            frozen: false,
        }
    }

    /// Plays the faults due at `cycle` on `arm`.
    pub fn play(&mut self, cycle: u64, arm: &mut FollowingArm) {
        // Indexed, not collected: the 1 kHz cycle allocates nothing.
        for k in 0..self.faults.len() {
            let (at, fault) = self.faults[k];
            if at != cycle {
                continue;
            }
            match fault {
                Fault::EmergencyStop => arm.stop(errors::EMERGENCY_STOP),
                Fault::Reflex => arm.reflex(errors::JOINT_REFLEX),
                Fault::LinkLost => arm.reflex(errors::COMMUNICATION_CONSTRAINTS),
                Fault::Frozen => self.frozen = true,
            }
        }
    }

    /// True once a `Frozen` fault has played: the driver sends no more states.
    pub fn frozen(&self) -> bool {
        self.frozen
    }

    /// Starts a driver cycle: counts it in `cycle` and plays its faults on `arm`; false when
    /// the driver is (now) frozen and the cycle must send no state.
    pub fn begin_cycle(&mut self, cycle: &mut u64, arm: &mut FollowingArm) -> bool {
        if self.frozen {
            return false;
        }
        *cycle += 1;
        self.play(*cycle, arm);
        !self.frozen
    }

    /// The error flags the schedule adds to a state (`driver_frozen`).
    pub fn errors(&self) -> u64 {
        if self.frozen {
            errors::DRIVER_FROZEN
        } else {
            0
        }
    }
}
