//! Which received command each cycle applies. A command that answers a state (Franka's
//! pattern) applies in the cycle that published that state, and is dropped once that cycle
//! has passed. Unsynchronised commands (`answers == 0`) apply in arrival order: a motion
//! starts with sequence 0, and while moving a command for a cycle already extrapolated is
//! stale and dropped, as Franka drops a late packet.

use std::collections::VecDeque;

use crate::messages::JointCommand;

/// Commands kept waiting at most (a client far ahead loses its oldest).
const CAPACITY: usize = 64;

/// Received commands with their arrival times.
#[derive(Debug)]
pub struct CommandQueue {
    waiting: VecDeque<(JointCommand, u64)>,
    expected: u64,
}

impl Default for CommandQueue {
    fn default() -> Self {
        Self {
            waiting: VecDeque::with_capacity(CAPACITY),
            expected: 0,
        }
    }
}

impl CommandQueue {
    /// Adds a command that arrived at `arrival_ns`.
    pub fn push(&mut self, command: JointCommand, arrival_ns: u64) {
        if self.waiting.len() == CAPACITY {
            self.waiting.pop_front();
        }
        self.waiting.push_back((command, arrival_ns));
    }

    /// The command to apply in the cycle that published state `cycle`, with its arrival
    /// time, if one has arrived.
    pub fn take(&mut self, moving: bool, cycle: u64) -> Option<(JointCommand, u64)> {
        let expected = self.expected;
        self.waiting.retain(|(c, _)| {
            if c.answers != 0 {
                c.answers >= cycle
            } else if moving {
                c.sequence >= expected
            } else {
                c.sequence == 0
            }
        });
        let position = self
            .waiting
            .iter()
            .position(|(c, _)| c.answers == cycle || c.answers == 0)?;
        let taken = self.waiting.remove(position)?;
        self.expected = taken.0.sequence + 1;
        Some(taken)
    }

    /// A moving cycle passed without a command: its sequence number is now stale.
    pub fn skip(&mut self) {
        self.expected += 1;
    }

    /// Forgets every waiting command.
    pub fn clear(&mut self) {
        self.waiting.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn command(sequence: u64, answers: u64) -> JointCommand {
        JointCommand {
            sequence,
            answers,
            timestamp_ns: 0,
            q: [0.0; 7],
            dq: [0.0; 7],
            ddq: [0.0; 7],
        }
    }

    #[test]
    fn unsynchronised_motions_start_at_zero_and_stale_commands_are_dropped() {
        let mut q = CommandQueue::default();
        q.push(command(5, 0), 1);
        q.push(command(0, 0), 2);
        assert_eq!(q.take(false, 10).map(|c| c.0.sequence), Some(0));
        q.skip(); // cycle 1 extrapolated
        q.push(command(1, 0), 3);
        q.push(command(2, 0), 4);
        assert_eq!(q.take(true, 12).map(|c| c.0.sequence), Some(2));
        q.push(command(4, 0), 5);
        assert_eq!(q.take(true, 13), Some((command(4, 0), 5)));
        assert_eq!(q.take(true, 14), None);
    }

    #[test]
    fn an_answer_applies_in_its_own_cycle_and_late_ones_are_dropped() {
        let mut q = CommandQueue::default();
        q.push(command(0, 7), 1);
        assert_eq!(q.take(false, 6), None, "not before the state it answers");
        assert_eq!(q.take(false, 7).map(|c| c.0.sequence), Some(0));
        q.push(command(1, 8), 2); // arrived after cycle 8 had passed
        assert_eq!(q.take(true, 9), None);
        q.push(command(2, 9), 3);
        assert_eq!(q.take(true, 9).map(|c| c.0.sequence), Some(2));
    }
}
