//! The fault schedule both drivers play for the executive's fault tests: an emergency stop,
//! a reflex, a collision, a lost link, a frozen driver or a camera frame that never comes, at a given
//! cycle.

use super::arm::FollowingArm;
use crate::messages::{RobotMode, errors};

/// A fault a driver plays at a given cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// The emergency stop is pressed.
    EmergencyStop,
    /// A reflex (as on an external collision), at its cycle whatever the arm does.
    Reflex,
    /// A collision: a reflex at the first moving cycle from its cycle on.
    Collision,
    /// The link to the robot drops (`communication_constraints_violation`, as after 20 lost
    /// packets in a row), at the first moving cycle from its cycle on.
    LinkLost,
    /// The driver stops producing new states.
    Frozen,
    /// The first camera frame asked for from its cycle on is never published.
    FrameLost,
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
                Fault::LinkLost | Fault::Collision => {
                    at <= cycle && arm.mode() == RobotMode::Moving
                }
                Fault::FrameLost => false, // Due at a capture: `loses_frame`.
                _ => at == cycle,
            };
            if played || !due {
                continue;
            }
            self.faults[k].2 = true;
            match fault {
                Fault::EmergencyStop => arm.stop(errors::EMERGENCY_STOP),
                Fault::Reflex | Fault::Collision => arm.reflex(errors::JOINT_REFLEX),
                Fault::LinkLost => arm.reflex(errors::COMMUNICATION_CONSTRAINTS),
                Fault::Frozen => self.frozen = true,
                Fault::FrameLost => {}
            }
        }
    }

    /// True when the frame asked for at `cycle` is to be lost: a `FrameLost` due (from its
    /// cycle on) and not yet played, which this plays.
    pub fn loses_frame(&mut self, cycle: u64) -> bool {
        let due = self
            .faults
            .iter_mut()
            .find(|(at, f, played)| *f == Fault::FrameLost && !*played && *at <= cycle);
        match due {
            Some(f) => {
                f.2 = true;
                true
            }
            None => false,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lost_frame_is_the_first_asked_for_from_its_cycle_on_and_only_one() {
        let mut s = FaultSchedule::new(vec![(100, Fault::FrameLost), (300, Fault::FrameLost)]);
        assert!(!s.loses_frame(99));
        assert!(s.loses_frame(250));
        assert!(!s.loses_frame(251));
        assert!(!s.loses_frame(299));
        assert!(s.loses_frame(1000));
        assert!(!s.loses_frame(1001));
        // It plays nothing on the arm and freezes nothing.
        assert!(!s.frozen() && s.errors() == 0);
    }
}
