//! Franka's rules for a joint-position command stream at 1 kHz, checked the way the robot
//! checks them: velocity, acceleration and jerk by finite differences of consecutive
//! commands, the position limits, and the first command against the measured pose. Each
//! violation carries the name of the error libfranka reports for it.
//!
//! The planner tests its motions with this checker and the mock driver applies it to what it
//! receives, so both sides agree on what the robot would accept.

use crate::limits::{DOF, JointLimits, JointVector};

/// The control period of the Franka Control Interface (s).
pub const CONTROL_PERIOD: f64 = 1e-3;

/// How far (rad) the first command may be from the measured configuration.
pub const START_POSE_TOLERANCE: f64 = 1e-4;

/// Relative slack on the velocity, acceleration and jerk limits for rounding in the finite
/// differences.
const SLACK: f64 = 1e-6;

/// Which of Franka's rules a command broke.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ViolationKind {
    /// The first command is not the measured configuration.
    StartPoseInvalid,
    /// A commanded position lies outside the joint limits.
    PositionLimits,
    /// The implied velocity exceeds the limit.
    VelocityLimits,
    /// The implied acceleration exceeds the limit: the velocity jumped.
    VelocityDiscontinuity,
    /// The implied jerk exceeds the limit: the acceleration jumped.
    AccelerationDiscontinuity,
    /// A command contained NaN or infinity.
    NotFinite,
}

impl ViolationKind {
    /// The error's name as libfranka reports it.
    pub fn franka_name(self) -> &'static str {
        match self {
            ViolationKind::StartPoseInvalid => "joint_position_motion_generator_start_pose_invalid",
            ViolationKind::PositionLimits => "joint_motion_generator_position_limits_violation",
            ViolationKind::VelocityLimits => "joint_motion_generator_velocity_limits_violation",
            ViolationKind::VelocityDiscontinuity => "joint_motion_generator_velocity_discontinuity",
            ViolationKind::AccelerationDiscontinuity => {
                "joint_motion_generator_acceleration_discontinuity"
            }
            // libfranka has no name for this; the robot would reject the packet.
            ViolationKind::NotFinite => "command_not_finite",
        }
    }
}

/// One broken rule: which, where in the stream, on which joint, and by how much.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Violation {
    /// The rule.
    pub kind: ViolationKind,
    /// Index of the offending command in the stream (0 = first).
    pub cycle: u64,
    /// 1-based joint number.
    pub joint: usize,
    /// The offending value (rad, rad/s, rad/s², rad/s³).
    pub value: f64,
    /// The limit it broke.
    pub limit: f64,
}

impl std::fmt::Display for Violation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} at cycle {}: joint {} at {:.6} (limit {:.6})",
            self.kind.franka_name(),
            self.cycle,
            self.joint,
            self.value,
            self.limit
        )
    }
}

impl std::error::Error for Violation {}

/// Checks a stream of joint-position commands one cycle at a time, without allocation.
#[derive(Debug, Clone)]
pub struct StreamChecker {
    limits: JointLimits,
    dt: f64,
    cycle: u64,
    q: JointVector,
    dq: JointVector,
    ddq: JointVector,
    started: bool,
}

impl StreamChecker {
    /// A checker for `limits` at the 1 kHz control period, for a robot at rest at `measured`.
    pub fn new(limits: JointLimits, measured: JointVector) -> Self {
        Self {
            limits,
            dt: CONTROL_PERIOD,
            cycle: 0,
            q: measured,
            dq: [0.0; DOF],
            ddq: [0.0; DOF],
            started: false,
        }
    }

    /// Number of commands accepted so far.
    pub fn cycles(&self) -> u64 {
        self.cycle
    }

    /// The last accepted command.
    pub fn last(&self) -> &JointVector {
        &self.q
    }

    /// Checks the next command; on a violation the checker's state is left unchanged.
    pub fn push(&mut self, q: &JointVector) -> Result<(), Violation> {
        let violation = |kind, j: usize, value, limit| Violation {
            kind,
            cycle: self.cycle,
            joint: j + 1,
            value,
            limit,
        };
        let (lo, hi) = (&self.limits.q_min, &self.limits.q_max);
        let mut bad = false;
        for j in 0..DOF {
            let v = q[j];
            bad |= !v.is_finite()
                | (!self.started & ((v - self.q[j]).abs() > START_POSE_TOLERANCE))
                | (v < lo[j])
                | (v > hi[j]);
        }
        if bad {
            for (j, &v) in q.iter().enumerate() {
                if !v.is_finite() {
                    return Err(violation(ViolationKind::NotFinite, j, v, 0.0));
                }
                if !self.started && (v - self.q[j]).abs() > START_POSE_TOLERANCE {
                    return Err(violation(
                        ViolationKind::StartPoseInvalid,
                        j,
                        v - self.q[j],
                        START_POSE_TOLERANCE,
                    ));
                }
                if v < lo[j] || v > hi[j] {
                    let limit = if v < lo[j] { lo[j] } else { hi[j] };
                    return Err(violation(ViolationKind::PositionLimits, j, v, limit));
                }
            }
        }
        if !self.started {
            // The robot is at rest at the first command.
            self.started = true;
            self.q = *q;
            self.cycle += 1;
            return Ok(());
        }
        // Every joint's differences first, then one test of them all without a branch; the
        // first violation, joint by joint, is looked for only when there is one.
        let (mut dq, mut ddq, mut dddq) = ([0.0; DOF], [0.0; DOF], [0.0; DOF]);
        for j in 0..DOF {
            dq[j] = (q[j] - self.q[j]) / self.dt;
            ddq[j] = (dq[j] - self.dq[j]) / self.dt;
            dddq[j] = (ddq[j] - self.ddq[j]) / self.dt;
        }
        let l = &self.limits;
        let over = |value: f64, limit: f64| value.abs() > limit * (1.0 + SLACK) + 1e-9;
        let mut any = false;
        for j in 0..DOF {
            any |= over(dq[j], l.dq_max[j])
                | over(ddq[j], l.ddq_max[j])
                | over(dddq[j], l.dddq_max[j]);
        }
        if any {
            for j in 0..DOF {
                let checks = [
                    (ViolationKind::VelocityLimits, dq[j], l.dq_max[j]),
                    (ViolationKind::VelocityDiscontinuity, ddq[j], l.ddq_max[j]),
                    (
                        ViolationKind::AccelerationDiscontinuity,
                        dddq[j],
                        l.dddq_max[j],
                    ),
                ];
                if let Some((kind, value, limit)) = checks.into_iter().find(|c| over(c.1, c.2)) {
                    return Err(violation(kind, j, value, limit));
                }
            }
        }
        self.q = *q;
        self.dq = dq;
        self.ddq = ddq;
        self.cycle += 1;
        Ok(())
    }

    /// Checks a whole stream that starts with the robot at rest at `measured`.
    pub fn check_stream<'a>(
        limits: JointLimits,
        measured: JointVector,
        stream: impl IntoIterator<Item = &'a JointVector>,
    ) -> Result<u64, Violation> {
        let mut checker = Self::new(limits, measured);
        for q in stream {
            checker.push(q)?;
        }
        Ok(checker.cycles())
    }
}
