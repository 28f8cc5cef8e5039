//! Motions a real Panda accepts: joint-space trajectories, straight Cartesian segments, and
//! their concatenation into a [`Motion`] that is sampled at any time into 1 kHz setpoints.

pub mod carry;
pub mod cartesian;
pub mod joint;
pub mod limits;
pub mod path_check;
pub mod pick;
mod resume;
mod setpoint;
pub mod spline;

use kinematics::JointVector;
use kinematics::franka_rules::CONTROL_PERIOD;

pub use cartesian::{CartesianPath, LineSampling};
pub use joint::JointTrajectory;
pub use limits::MotionLimits;
pub use setpoint::Setpoint;

/// What a segment of a motion is for; path checks allow contacts by kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentKind {
    /// Free motion in joint space.
    Transit,
    /// Straight in along the gripper's +z towards the grasp: the fingers may touch the target.
    Approach,
    /// Straight up along world +z with the object in hand.
    Lift,
    /// Straight back along the gripper's −z.
    Retreat,
    /// To the drop zone with the object in hand: the held object is swept with the hand.
    Carry,
    /// Back to look with the hand empty, the target gone from where it was.
    Return,
}

impl SegmentKind {
    /// Lower-case name for messages and output.
    pub fn name(self) -> &'static str {
        match self {
            SegmentKind::Transit => "transit",
            SegmentKind::Approach => "approach",
            SegmentKind::Lift => "lift",
            SegmentKind::Retreat => "retreat",
            SegmentKind::Carry => "carry",
            SegmentKind::Return => "return",
        }
    }
}

/// The shape of a segment's path.
#[derive(Debug, Clone)]
pub enum SegmentPath {
    /// A jerk-limited joint trajectory.
    Joint(JointTrajectory),
    /// A straight line of the grasp frame.
    Cartesian(CartesianPath),
}

/// One segment of a motion, from rest to rest.
#[derive(Debug, Clone)]
pub struct Segment {
    /// What it is for.
    pub kind: SegmentKind,
    /// Gripper opening during the segment (m).
    pub opening: f64,
    /// Its path and timing.
    pub path: SegmentPath,
}

impl Segment {
    /// Duration (s).
    pub fn duration(&self) -> f64 {
        match &self.path {
            SegmentPath::Joint(t) => t.duration(),
            SegmentPath::Cartesian(c) => c.duration(),
        }
    }

    /// Final configuration.
    pub fn goal(&self) -> &JointVector {
        match &self.path {
            SegmentPath::Joint(t) => t.goal(),
            SegmentPath::Cartesian(c) => c.goal(),
        }
    }

    /// State at `t` from the segment's start.
    pub fn sample(&self, t: f64) -> Setpoint {
        if t >= self.duration() {
            return Setpoint::at_rest(*self.goal());
        }
        match &self.path {
            SegmentPath::Joint(p) => p.sample(t),
            SegmentPath::Cartesian(c) => c.sample(t),
        }
    }
}

/// Segments played one after another, each from rest to rest.
#[derive(Debug, Clone)]
pub struct Motion {
    start: JointVector,
    segments: Vec<Segment>,
    starts: Vec<f64>,
    duration: f64,
}

impl Motion {
    /// An empty motion at rest at `start`.
    pub fn new(start: JointVector) -> Self {
        Self {
            start,
            segments: Vec::new(),
            starts: Vec::new(),
            duration: 0.0,
        }
    }

    /// Appends a segment; it must start where the motion ends (within 1e-9 rad).
    pub fn push(&mut self, segment: Segment) -> crate::Result<()> {
        let end = self.goal();
        let first = segment.sample(0.0).q;
        let gap = end
            .iter()
            .zip(&first)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if gap > 1e-9 {
            return Err(crate::PlannerError::InvalidInput {
                what: format!("{} segment", segment.kind.name()),
                reason: format!("starts {gap:.3e} rad away from where the motion ends"),
            });
        }
        self.starts.push(self.duration);
        self.duration += segment.duration();
        self.segments.push(segment);
        Ok(())
    }

    /// Where the motion starts.
    pub fn start(&self) -> &JointVector {
        &self.start
    }

    /// Where the motion ends.
    pub fn goal(&self) -> &JointVector {
        self.segments.last().map_or(&self.start, |s| s.goal())
    }

    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The segments, in order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// Start time of each segment (s).
    pub fn segment_starts(&self) -> &[f64] {
        &self.starts
    }

    /// Index of the segment playing at `t`.
    pub fn segment_at(&self, t: f64) -> Option<usize> {
        if self.segments.is_empty() {
            return None;
        }
        Some(self.starts.partition_point(|&s| s <= t).saturating_sub(1))
    }

    /// The commanded state at `t` (at rest before the start and after the end); allocates
    /// nothing.
    pub fn sample(&self, t: f64) -> Setpoint {
        match self.segment_at(t) {
            _ if t >= self.duration => Setpoint::at_rest(*self.goal()),
            Some(i) if t > 0.0 => self.segments[i].sample(t - self.starts[i]),
            _ => Setpoint::at_rest(self.start),
        }
    }

    /// Number of 1 kHz cycles from the first setpoint (t = 0) to the last (at rest at the goal).
    pub fn cycles(&self) -> u64 {
        (self.duration / CONTROL_PERIOD).ceil() as u64 + 1
    }

    /// The 1 kHz setpoint stream: t = 0, 1 ms, … up to and including the first cycle at or
    /// after the end.
    pub fn stream(&self) -> impl Iterator<Item = Setpoint> + '_ {
        (0..self.cycles()).map(move |k| self.sample(k as f64 * CONTROL_PERIOD))
    }
}
