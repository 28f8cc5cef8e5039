//! What the pick sequence reports: its stages, each transition, how a pick ended and the
//! motions it ran.

/// Where the executive is (on the operator's wire as its index in [`Stage::ALL`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Waiting for an order.
    Idle,
    /// At the observation pose, taking a frame.
    Observe,
    /// Planning grasps and the pick motion.
    Plan,
    /// Every grasp of the target collides: ranking the objects in the way.
    RankBlockers,
    /// Transit to the pre-grasp and the straight approach.
    Approach,
    /// Closing the fingers.
    Grasp,
    /// The straight lift.
    Lift,
    /// To the drop zone, opening the hand.
    Place,
    /// Back to the observation pose.
    Retreat,
    /// Looking whether the target is gone.
    Verify,
    /// The order is done.
    Done,
    /// Stopped by a fault.
    Fault,
}

impl Stage {
    /// Every stage, in the order of their wire index.
    pub const ALL: [Stage; 12] = [
        Stage::Idle,
        Stage::Observe,
        Stage::Plan,
        Stage::RankBlockers,
        Stage::Approach,
        Stage::Grasp,
        Stage::Lift,
        Stage::Place,
        Stage::Retreat,
        Stage::Verify,
        Stage::Done,
        Stage::Fault,
    ];

    /// The stage of a wire index.
    pub fn from_index(i: u32) -> Option<Stage> {
        Self::ALL.get(i as usize).copied()
    }
}

/// One logged transition.
#[derive(Debug, Clone)]
pub struct Transition {
    /// From this stage …
    pub from: Stage,
    /// … to this one …
    pub to: Stage,
    /// … because.
    pub reason: String,
    /// Seconds since the executive started.
    pub at: f64,
    /// Instance label of the pick's target, if a pick runs.
    pub target: Option<u16>,
}

/// How a pick ended.
#[derive(Debug, Clone, PartialEq)]
pub enum PickResult {
    /// The target left the table in the hand.
    Picked,
    /// No collision-free grasp the arm can reach.
    NoGrasp,
    /// The grasps closed on nothing, or the target is still on the table.
    Missed,
    /// A fault stopped the robot.
    Fault(String),
    /// The operator aborted it; the arm was braked to a stop.
    Aborted,
}

impl std::fmt::Display for PickResult {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PickResult::Picked => f.write_str("picked"),
            PickResult::NoGrasp => f.write_str("no grasp"),
            PickResult::Missed => f.write_str("missed"),
            PickResult::Fault(e) => write!(f, "fault: {e}"),
            PickResult::Aborted => f.write_str("aborted by the operator"),
        }
    }
}

/// What one pick did.
#[derive(Debug, Clone)]
pub struct PickReport {
    /// The target's instance label.
    pub target: u16,
    /// Grasp attempts made.
    pub attempts: u32,
    /// Score of the last grasp tried.
    pub score: f64,
    /// How it ended.
    pub result: PickResult,
    /// Seconds spent per stage.
    pub stage_seconds: Vec<(Stage, f64)>,
    /// Objects picked out of the way first, with how each of those picks ended.
    pub blockers: Vec<(u16, PickResult)>,
}

/// How many motions the robot executed to their goal.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MotionCount {
    /// Motions that ended at their goal.
    pub finished: usize,
    /// Motions that went on after the link to the robot failed part-way.
    pub resumed: usize,
}
