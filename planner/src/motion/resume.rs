//! Going on with a motion that stopped part-way (the arm braked when its setpoints stopped
//! arriving): the segment it stopped in is planned again from where the arm is, of the same
//! kind and to the same goal, and the segments after it are kept where they still join it
//! (planned again the same way where they do not).

use kinematics::{IkSolver, JointVector};

use super::cartesian::{CartesianPath, LineSampling};
use super::joint::JointTrajectory;
use super::limits::MotionLimits;
use super::{Motion, Segment, SegmentPath};
use crate::error::Result;

/// A stop this close to a segment's goal finishes the segment (rad, as [`Motion::push`]
/// joins segments).
const AT_GOAL: f64 = 1e-9;

/// The rest of a straight line shorter than this (m, rad) is made up in joint space.
const SHORT_LINE: (f64, f64) = (1e-4, 1e-3);

impl Motion {
    /// The rest of this motion from `q`, where the arm came to rest after stopping `t`
    /// seconds into it: the segment playing at `t` again from `q` (a joint trajectory for a
    /// joint segment, a straight line to the same pose for a Cartesian one), then the
    /// segments after it — unchanged where they still start where the rest ends, planned
    /// again the same way where they do not (a straight line planned again may reach its pose
    /// in another configuration of the redundant arm). Empty when `q` is the goal already.
    /// `resumed(0.0, q, …)` is the whole motion from `q`.
    pub fn resumed(
        &self,
        t: f64,
        q: &JointVector,
        ik: &IkSolver,
        limits: &MotionLimits,
        sampling: &LineSampling,
    ) -> Result<Motion> {
        let mut rest = Motion::new(*q);
        let Some(first) = self.segment_at(t) else {
            return Ok(rest);
        };
        for segment in &self.segments[first..] {
            let from = *rest.goal();
            if kinematics::ik::distance(&from, &segment.sample(0.0).q) <= AT_GOAL {
                rest.push(segment.clone())?;
            } else if kinematics::ik::distance(&from, segment.goal()) > AT_GOAL {
                let path = planned_from(segment, &from, ik, limits, sampling)?;
                rest.push(Segment {
                    path,
                    ..segment.clone()
                })?;
            }
        }
        Ok(rest)
    }
}

/// `segment` planned again from `q`, of the same kind and to the same goal: a joint
/// trajectory for a joint segment, a straight line to the same pose for a Cartesian one (in
/// joint space when the line left is too short to plan).
fn planned_from(
    segment: &Segment,
    q: &JointVector,
    ik: &IkSolver,
    limits: &MotionLimits,
    sampling: &LineSampling,
) -> Result<SegmentPath> {
    let joint = || JointTrajectory::plan(q, segment.goal(), limits).map(SegmentPath::Joint);
    match &segment.path {
        SegmentPath::Cartesian(line) => {
            let now = ik.model().grasp_pose(q);
            let end = line.end_pose();
            let length = (end.translation.vector - now.translation.vector).norm();
            if length < SHORT_LINE.0 && now.rotation.angle_to(&end.rotation) < SHORT_LINE.1 {
                joint()
            } else {
                Ok(SegmentPath::Cartesian(CartesianPath::plan(
                    ik,
                    q,
                    end,
                    limits,
                    sampling,
                    segment.kind.name(),
                )?))
            }
        }
        SegmentPath::Joint(_) => joint(),
    }
}
