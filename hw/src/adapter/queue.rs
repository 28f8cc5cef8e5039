//! Which received command each cycle applies: commands wait in arrival order; a motion starts
//! with sequence 0; while moving, a command for a cycle already extrapolated is stale and
//! dropped, as Franka drops a late packet.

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

    /// The command to apply now, with its arrival time: while `moving`, the oldest not
    /// stale; otherwise the oldest that starts a motion (sequence 0).
    pub fn take(&mut self, moving: bool) -> Option<(JointCommand, u64)> {
        while let Some((c, _)) = self.waiting.front() {
            let usable = if moving {
                c.sequence >= self.expected
            } else {
                c.sequence == 0
            };
            if usable {
                break;
            }
            self.waiting.pop_front();
        }
        let taken = self.waiting.pop_front();
        if let Some((c, _)) = taken {
            self.expected = c.sequence + 1;
        }
        taken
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

    fn command(sequence: u64) -> JointCommand {
        JointCommand {
            sequence,
            timestamp_ns: 0,
            q: [0.0; 7],
            dq: [0.0; 7],
            ddq: [0.0; 7],
        }
    }

    #[test]
    fn motions_start_at_zero_and_stale_commands_are_dropped() {
        let mut q = CommandQueue::default();
        q.push(command(5), 1);
        q.push(command(0), 2);
        assert_eq!(q.take(false).map(|c| c.0.sequence), Some(0));
        q.skip(); // cycle 1 extrapolated
        q.push(command(1), 3);
        q.push(command(2), 4);
        assert_eq!(q.take(true).map(|c| c.0.sequence), Some(2));
        q.push(command(4), 5);
        assert_eq!(q.take(true), Some((command(4), 5)));
        assert_eq!(q.take(true), None);
    }
}
