//! The trajectory the adapter plays: its own copy of the accepted setpoints (staged while
//! they are checked), handed to the driver one per cycle, and where the motion is.

use crate::driver::JointCommand;
use crate::messages::{MotionState, RobotMode, RobotState, TrajectoryPoint};

/// The motion being played (or the last one played).
#[derive(Debug)]
pub struct Player {
    id: u64,
    points: Vec<TrajectoryPoint>,
    staged: Vec<TrajectoryPoint>,
    next: usize,
    state: MotionState,
    applied: u64,
}

impl Default for Player {
    fn default() -> Self {
        Self {
            id: 0,
            points: Vec::new(),
            staged: Vec::new(),
            next: 0,
            state: MotionState::None,
            applied: 0,
        }
    }
}

impl Player {
    /// True while a motion runs.
    pub fn running(&self) -> bool {
        self.state == MotionState::Running
    }

    /// Copies `points` after those staged so far for the next motion (the first call of a
    /// motion with `fresh`); the motion being played, if any, is left alone.
    pub fn stage(&mut self, points: &[TrajectoryPoint], fresh: bool) {
        if fresh {
            self.staged.clear();
        }
        self.staged.extend_from_slice(points);
    }

    /// Starts motion `id` with the setpoints staged for it.
    pub fn start(&mut self, id: u64) {
        std::mem::swap(&mut self.points, &mut self.staged);
        self.staged.clear();
        self.id = id;
        self.next = 0;
        self.state = MotionState::Running;
    }

    /// Starts motion `id` with a copy of `points`.
    #[cfg(test)]
    fn start_with(&mut self, id: u64, points: &[TrajectoryPoint]) {
        self.stage(points, true);
        self.start(id);
    }

    /// The setpoint for this cycle, if a motion runs and has one left.
    pub fn next(&mut self) -> Option<JointCommand> {
        if !self.running() {
            return None;
        }
        let point = self.points.get(self.next)?;
        let command = JointCommand::of(self.next as u64, point);
        self.next += 1;
        self.applied += 1;
        Some(command)
    }

    /// Passes over `n` setpoints the robot's time has gone past (it extrapolated those
    /// cycles), never past the last, which brings the arm to rest at the goal.
    pub fn skip(&mut self, n: u64) {
        if self.running() && self.next < self.points.len() {
            self.next = (self.next + n as usize).min(self.points.len() - 1);
        }
    }

    /// Ends the motion on a stop request: the rest is not played.
    pub fn stop(&mut self) {
        if self.running() {
            self.state = MotionState::Stopped;
        }
    }

    /// Follows the arm after a cycle in `mode`: a reflex fails the motion, a stop ends it,
    /// and an arm back at rest after the last setpoint has finished it.
    pub fn settle(&mut self, mode: Option<RobotMode>) {
        if !self.running() {
            return;
        }
        self.state = match mode {
            Some(RobotMode::Reflex) => MotionState::Failed,
            Some(RobotMode::Stopped) => MotionState::Stopped,
            Some(RobotMode::Idle) if self.next == self.points.len() => MotionState::Finished,
            _ => MotionState::Running,
        };
    }

    /// `state` with the motion's progress filled in.
    pub fn stamp(&self, state: &mut RobotState) {
        state.motion_id = self.id;
        state.motion_index = self.next as u64;
        state.applied = self.applied;
        state.motion_state = self.state as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points(n: usize) -> Vec<TrajectoryPoint> {
        vec![
            TrajectoryPoint {
                q: [0.0; 7],
                dq: [0.0; 7],
                ddq: [0.0; 7],
            };
            n
        ]
    }

    fn progress(p: &Player) -> (u64, u64, MotionState) {
        let mut s = RobotState::zeroed();
        p.stamp(&mut s);
        (
            s.motion_id,
            s.motion_index,
            MotionState::from_wire(s.motion_state).unwrap(),
        )
    }

    #[test]
    fn every_setpoint_is_handed_out_once_and_the_motion_finishes_at_rest() {
        let mut p = Player::default();
        assert_eq!(progress(&p), (0, 0, MotionState::None));
        p.start_with(7, &points(3));
        let sequences: Vec<u64> = std::iter::from_fn(|| {
            let c = p.next();
            p.settle(Some(RobotMode::Moving));
            c.map(|c| c.sequence)
        })
        .collect();
        assert_eq!(sequences, [0, 1, 2]);
        assert_eq!(progress(&p), (7, 3, MotionState::Running));
        p.settle(Some(RobotMode::Idle));
        assert_eq!(progress(&p), (7, 3, MotionState::Finished));
        assert!(p.next().is_none());
    }

    #[test]
    fn stops_and_reflexes_end_the_motion_where_it_was() {
        let mut p = Player::default();
        p.start_with(1, &points(10));
        p.next();
        p.stop();
        assert_eq!(progress(&p), (1, 1, MotionState::Stopped));
        assert!(p.next().is_none(), "nothing more after a stop");
        p.start_with(2, &points(10));
        p.next();
        p.next();
        p.settle(Some(RobotMode::Reflex));
        assert_eq!(progress(&p), (2, 2, MotionState::Failed));
        // An arm idle part-way (at rest on a held setpoint) has not finished.
        p.start_with(3, &points(10));
        p.next();
        p.settle(Some(RobotMode::Idle));
        assert_eq!(progress(&p), (3, 1, MotionState::Running));
    }
}
