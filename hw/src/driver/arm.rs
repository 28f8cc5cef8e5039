//! The arm as a position-controlled Panda behaves at 1 kHz, shared by the mock and the sim
//! drivers: it follows each accepted command exactly, applies Franka's stream rules (a reflex
//! with Franka's error name on a violation), extrapolates a lost packet at constant
//! acceleration and stops after 20 in a row, and brakes to rest on a jerk-limited profile when
//! stopped.

use kinematics::franka_rules::{CONTROL_PERIOD, StreamChecker, ViolationKind};
use kinematics::{DOF, FRANKA_LIMITS, JointLimits, JointVector};

use super::JointCommand;
use crate::messages::{RobotMode, RobotState, errors};

/// Packets lost in a row before Franka stops with `communication_constraints_violation`.
pub const MAX_LOST_PACKETS: u32 = 20;

/// A kinematic arm following joint-position commands.
#[derive(Debug, Clone)]
pub struct FollowingArm {
    q: JointVector,
    dq: JointVector,
    ddq: JointVector,
    mode: RobotMode,
    errors: u64,
    checker: Option<StreamChecker>,
    lost: u32,
    last_command: u64,
    /// The sequence number this cycle's command should have (later ones are fine: the
    /// sender skipped ahead; earlier ones are stale).
    expected: u64,
    braking: bool,
}

fn flag_of(kind: ViolationKind) -> u64 {
    match kind {
        ViolationKind::StartPoseInvalid => errors::START_POSE_INVALID,
        ViolationKind::PositionLimits => errors::POSITION_LIMITS,
        ViolationKind::VelocityLimits => errors::VELOCITY_LIMITS,
        ViolationKind::VelocityDiscontinuity => errors::VELOCITY_DISCONTINUITY,
        ViolationKind::AccelerationDiscontinuity => errors::ACCELERATION_DISCONTINUITY,
        ViolationKind::NotFinite => errors::INVALID_COMMAND,
    }
}

impl FollowingArm {
    /// An idle arm at rest at `q`.
    pub fn new(q: JointVector) -> Self {
        Self {
            q,
            dq: [0.0; DOF],
            ddq: [0.0; DOF],
            mode: RobotMode::Idle,
            errors: 0,
            checker: None,
            lost: 0,
            last_command: 0,
            expected: 0,
            braking: false,
        }
    }

    /// Measured joint positions.
    pub fn q(&self) -> &JointVector {
        &self.q
    }

    /// Measured joint velocities.
    pub fn dq(&self) -> &JointVector {
        &self.dq
    }

    /// What the arm is doing.
    pub fn mode(&self) -> RobotMode {
        self.mode
    }

    /// Error flags raised so far.
    pub fn errors(&self) -> u64 {
        self.errors
    }

    /// Sequence number of the last command applied.
    pub fn last_command(&self) -> u64 {
        self.last_command
    }

    /// The arm's part of a robot state, with `extra_errors` added to its own.
    pub fn state(&self, extra_errors: u64) -> RobotState {
        RobotState {
            q: self.q,
            dq: self.dq,
            errors: self.errors | extra_errors,
            mode: self.mode as u32,
            ..RobotState::zeroed()
        }
    }

    /// Stops with a fault: `flag` is raised, the arm brakes and ignores commands until
    /// recovered.
    pub fn reflex(&mut self, flag: u64) {
        self.errors |= flag;
        self.mode = RobotMode::Reflex;
        self.checker = None;
        self.braking = true;
    }

    /// Stops without a fault (a stop request, or the emergency stop with its flag `flag`).
    pub fn stop(&mut self, flag: u64) {
        self.errors |= flag;
        if self.mode == RobotMode::Moving || !self.at_rest() {
            self.braking = true;
        }
        self.mode = RobotMode::Stopped;
        self.checker = None;
    }

    /// Clears a reflex or stop once the arm is at rest; false while it still moves.
    pub fn recover(&mut self) -> bool {
        if !self.at_rest() {
            return false;
        }
        self.errors = 0;
        self.mode = RobotMode::Idle;
        self.lost = 0;
        true
    }

    /// One 1 kHz cycle with the command that reached the robot in it, if any.
    pub fn cycle(&mut self, command: Option<&JointCommand>) {
        if self.braking {
            self.brake();
            return;
        }
        if matches!(self.mode, RobotMode::Idle | RobotMode::Moving) {
            match command {
                // A command for a cycle already extrapolated comes too late: dropped.
                Some(c) if self.mode == RobotMode::Moving && c.sequence < self.expected => {
                    self.lose_packet()
                }
                Some(c) => self.apply(c),
                None => self.lose_packet(),
            }
        }
    }

    /// True when no joint moves or accelerates.
    pub fn at_rest(&self) -> bool {
        self.dq.iter().chain(&self.ddq).all(|v| v.abs() < 1e-9)
    }

    /// One cycle of braking ([`brake_step`]); done braking once at rest.
    fn brake(&mut self) {
        if !brake_step(&FRANKA_LIMITS, &mut self.q, &mut self.dq, &mut self.ddq) {
            self.braking = false;
        }
    }

    fn apply(&mut self, c: &JointCommand) {
        if c.validate().is_err() {
            self.reflex(errors::INVALID_COMMAND);
            return;
        }
        let checker = match (self.mode, self.checker.as_mut()) {
            (RobotMode::Moving, Some(checker)) => checker,
            _ => {
                self.mode = RobotMode::Moving;
                self.checker
                    .insert(StreamChecker::new(FRANKA_LIMITS, self.q))
            }
        };
        match checker.push(&c.q) {
            Ok(()) => {
                self.ddq = c.ddq;
                self.dq = c.dq;
                self.q = c.q;
                self.lost = 0;
                self.last_command = c.sequence;
                self.expected = c.sequence + 1;
            }
            Err(v) => self.reflex(flag_of(v.kind)),
        }
    }

    fn lose_packet(&mut self) {
        if self.mode != RobotMode::Moving {
            return;
        }
        if self.at_rest() {
            // The motion ended at rest: back to idle, ready for the next.
            self.mode = RobotMode::Idle;
            self.checker = None;
            return;
        }
        self.lost += 1;
        self.expected += 1;
        if self.lost >= MAX_LOST_PACKETS {
            self.reflex(errors::COMMUNICATION_CONSTRAINTS);
            return;
        }
        // Franka extrapolates a lost packet at constant acceleration.
        let dt = CONTROL_PERIOD;
        let mut q = self.q;
        for ((q, dq), ddq) in q.iter_mut().zip(self.dq.iter_mut()).zip(&self.ddq) {
            *q += *dq * dt + 0.5 * ddq * dt * dt;
            *dq += ddq * dt;
        }
        if let Some(checker) = self.checker.as_mut()
            && let Err(v) = checker.push(&q)
        {
            self.reflex(flag_of(v.kind));
            return;
        }
        self.q = q;
    }
}

/// One cycle of braking on a smooth profile from positions `q`, velocities `dq` and
/// accelerations `ddq`, updated in place: each joint's acceleration turns against its velocity
/// at half the jerk limit of `limits`, up to half its acceleration limit, and eases back to zero as the
/// velocity does, so that the joint comes to rest without a jump in either. False once every
/// joint is at rest.
pub fn brake_step(
    limits: &JointLimits,
    q: &mut JointVector,
    dq: &mut JointVector,
    ddq: &mut JointVector,
) -> bool {
    let dt = CONTROL_PERIOD;
    let mut moving = false;
    for j in 0..DOF {
        let (limit, jerk) = (limits.ddq_max[j] * 0.5, limits.dddq_max[j] * 0.5);
        let (v, a) = (dq[j], ddq[j]);
        if v == 0.0 && a == 0.0 {
            continue;
        }
        let direction = if v != 0.0 { v.signum() } else { a.signum() };
        // Easing the acceleration to zero at the jerk limit takes off a²/2J of speed.
        let easing = a * direction < 0.0 && v.abs() <= a * a / (2.0 * jerk);
        let target = if easing { 0.0 } else { -direction * limit };
        let mut na = a + (target - a).clamp(-jerk * dt, jerk * dt);
        let mut nv = v + 0.5 * (a + na) * dt;
        if nv * direction <= 0.0 || (easing && na.abs() <= jerk * dt) {
            // At rest within this cycle.
            (nv, na) = (0.0, 0.0);
        }
        q[j] += 0.5 * (v + nv) * dt;
        dq[j] = nv;
        ddq[j] = na;
        moving |= nv != 0.0 || na != 0.0;
    }
    moving
}
