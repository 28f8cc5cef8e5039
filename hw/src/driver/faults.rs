//! The fault schedule both drivers play for the executive's fault tests: an emergency stop,
//! a reflex, a lost link or a frozen driver at a given cycle.

use super::arm::FollowingArm;
use crate::messages::{RobotMode, errors};

/// A fault a driver plays at a given cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// The emergency stop is pressed.
    EmergencyStop,
    /// A reflex (as on an external collision).
    Reflex,
    /// The link to the robot drops (`communication_constraints_violation`, as after 20 lost
    /// packets in a row), at the first moving cycle from its cycle on.
    LinkLost,
    /// The driver stops producing new states.
    Frozen,
}

/// Faults and the cycles they happen at.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FaultSchedule {
    /// Each fault with its cycle, and whether it has played.
    faults: Vec<(u64, Fault, bool)>,
    frozen: bool,
}

impl FaultSchedule {
    /// The schedule of `faults` (cycle, fault).
    pub fn new(faults: Vec<(u64, Fault)>) -> Self {
        Self {
            faults: faults.into_iter().map(|(at, f)| (at, f, false)).collect(),
            frozen: false,
        }
    }

    /// Plays the faults due at `cycle` on `arm`. A lost link is due from its cycle on, at
    /// the first cycle the arm moves: the link to the robot carries setpoints only then.
    pub fn play(&mut self, cycle: u64, arm: &mut FollowingArm) {
        // Indexed, not collected: the 1 kHz cycle allocates nothing.
        for k in 0..self.faults.len() {
            let (at, fault, played) = self.faults[k];
            let due = match fault {
                Fault::LinkLost => at <= cycle && arm.mode() == RobotMode::Moving,
                _ => at == cycle,
            };
            if played || !due {
                continue;
            }
            self.faults[k].2 = true;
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
