//! Running motions on the robot: each one watched to its end, going on after a lost link, the
//! stages of a pick motion logged as its segments begin.

use super::*;

/// How many times one motion goes on after the link to the robot failed.
const LINK_RETRIES: u32 = 3;

/// A motion whose start lies further than this from the measured configuration (rad) is
/// planned again from the measured one before it is sent: after a motion that went on from
/// where the arm stopped, the arm may hold the pose the plan expected in another
/// configuration, or short of it.
const MEASURED_GAP: f64 = 1e-6;

impl Executive {
    /// A joint move from where the arm is to `q`.
    pub(super) fn move_to(&mut self, q: &JointVector) -> Result<(), RobotError> {
        let from = self.robot.q()?;
        let path = JointTrajectory::plan(&from, q, &self.arms.limits)
            .map_err(|e| RobotError::Unfinished(e.to_string()))?;
        let mut motion = Motion::new(from);
        motion
            .push(Segment {
                kind: SegmentKind::Transit,
                opening: 0.08,
                path: SegmentPath::Joint(path),
            })
            .map_err(|e| RobotError::Unfinished(e.to_string()))?;
        self.run(motion)
    }

    /// Executes `motion`, from the measured configuration (planned again from it when the
    /// motion starts elsewhere); when the link between the adapter and the robot fails
    /// part-way (the arm stops and is recovered), goes on from where the arm came to rest,
    /// [`LINK_RETRIES`] times at most.
    pub(super) fn run(&mut self, mut motion: Motion) -> Result<(), RobotError> {
        let q = self.robot.q()?;
        if kinematics::ik::distance(&q, motion.start()) > MEASURED_GAP {
            motion = self.continued(&motion, 0.0, &q).map_err(|e| {
                RobotError::Unfinished(format!("from the measured configuration: {e}"))
            })?;
        }
        let mut retry = 0;
        loop {
            let at = self.started.elapsed().as_secs_f64();
            let result = self.robot.execute(&motion, &self.arms.limits.scale);
            if let (Ok(states), Some(r)) = (&result, self.recording.as_mut()) {
                let opening = motion.segments().first().map_or(0.08, |s| s.opening);
                r.motion(at, states, self.arms.ik.model(), opening);
            }
            match result {
                Err(RobotError::LinkLost { faults, at }) if retry < LINK_RETRIES => {
                    retry += 1;
                    if retry == 1 {
                        self.motions.resumed += 1;
                    }
                    // A transition of the stage to itself: the log, the operator's progress
                    // events and the recording all say so.
                    self.go(
                        self.stage,
                        format!(
                            "the link failed {at:.3} s into the motion ({faults}); recovered, \
                             going on from where the arm stopped ({retry} of {LINK_RETRIES})"
                        ),
                    );
                    let q = self.robot.q()?;
                    motion = self
                        .continued(&motion, at, &q)
                        .map_err(|e| RobotError::Unfinished(format!("going on: {e}")))?;
                }
                Ok(_) => {
                    self.motions.finished += 1;
                    return Ok(());
                }
                Err(e) => return Err(e),
            }
        }
    }

    /// The rest of `motion` from `q` after `at` seconds of it (`Motion::resumed`).
    fn continued(&self, motion: &Motion, at: f64, q: &JointVector) -> planner::Result<Motion> {
        motion.resumed(at, q, &self.arms.ik, &self.arms.limits, &self.arms.sampling)
    }

    /// Where an error leaves the executive: Idle after an operator's abort, else Fault with
    /// the robot stopped.
    pub(super) fn stopped_by(&mut self, e: &RobotError) {
        if matches!(e, RobotError::Aborted) {
            self.go(Stage::Idle, e.to_string());
        } else {
            self.go(Stage::Fault, e.to_string());
            let _ = self.robot.stop();
        }
    }

    pub(super) fn execute_segments(
        &mut self,
        segments: &[Segment],
        start: &JointVector,
    ) -> Result<(), RobotError> {
        let mut motion = Motion::new(*start);
        for s in segments {
            motion
                .push(s.clone())
                .map_err(|e| RobotError::Unfinished(e.to_string()))?;
        }
        self.run(motion)
    }
}
