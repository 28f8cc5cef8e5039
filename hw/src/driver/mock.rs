//! The mock Franka driver for hardware-in-the-loop tests without a robot: the arm follows the
//! commands kinematically at 1 kHz, applies Franka's stream rules (reflexes with Franka's error
//! names), extrapolates lost packets at constant acceleration and stops after 20 in a row, and
//! plays a fault schedule (emergency stop, reflex, frozen driver) for the executive's tests.

use kinematics::franka_rules::{CONTROL_PERIOD, StreamChecker, ViolationKind};
use kinematics::{DOF, FRANKA_LIMITS, JointVector};

use super::Driver;
use crate::messages::{
    GripperAction, GripperRequest, GripperResponse, JointCommand, RobotMode, RobotState, errors,
};

/// Packets lost in a row before Franka stops with `communication_constraints_violation`.
pub const MAX_LOST_PACKETS: u32 = 20;

/// A fault the mock plays at a given cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// The emergency stop is pressed.
    EmergencyStop,
    /// A reflex (as on an external collision).
    Reflex,
    /// The driver stops producing new states.
    Frozen,
}

/// Settings of the mock driver.
#[derive(Debug, Clone, PartialEq)]
pub struct MockConfig {
    /// Where the arm starts, at rest.
    pub start: JointVector,
    /// Faults and the cycle each happens at.
    pub faults: Vec<(u64, Fault)>,
}

impl Default for MockConfig {
    fn default() -> Self {
        Self {
            start: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785],
            faults: Vec::new(),
        }
    }
}

/// The mock driver's state.
#[derive(Debug, Clone)]
pub struct MockDriver {
    config: MockConfig,
    cycle: u64,
    q: JointVector,
    dq: JointVector,
    ddq: JointVector,
    mode: RobotMode,
    errors: u64,
    checker: Option<StreamChecker>,
    lost: u32,
    last_command: u64,
    braking: bool,
    frozen: bool,
    width: f64,
    state_sequence: u64,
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

impl MockDriver {
    /// A mock arm at rest at `config.start`, hand open.
    pub fn new(config: MockConfig) -> Self {
        let q = config.start;
        Self {
            config,
            cycle: 0,
            q,
            dq: [0.0; DOF],
            ddq: [0.0; DOF],
            mode: RobotMode::Idle,
            errors: 0,
            checker: None,
            lost: 0,
            last_command: 0,
            braking: false,
            frozen: false,
            width: 0.08,
            state_sequence: 0,
        }
    }

    fn reflex(&mut self, flag: u64) {
        self.errors |= flag;
        self.mode = RobotMode::Reflex;
        self.checker = None;
        self.braking = true;
    }

    /// One cycle of braking at the acceleration limits.
    fn brake(&mut self) {
        let dt = CONTROL_PERIOD;
        let mut moving = false;
        for j in 0..DOF {
            let a = FRANKA_LIMITS.ddq_max[j] * 0.5;
            let v = self.dq[j];
            let nv = if v.abs() <= a * dt {
                0.0
            } else {
                v - v.signum() * a * dt
            };
            self.q[j] += 0.5 * (v + nv) * dt;
            self.dq[j] = nv;
            self.ddq[j] = (nv - v) / dt;
            moving |= nv != 0.0;
        }
        if !moving {
            self.braking = false;
            self.ddq = [0.0; DOF];
        }
    }

    fn at_rest(&self) -> bool {
        self.dq.iter().chain(&self.ddq).all(|v| v.abs() < 1e-9)
    }

    fn apply(&mut self, c: &JointCommand) {
        if c.validate().is_err() {
            self.reflex(errors::INVALID_COMMAND);
            return;
        }
        if self.mode == RobotMode::Idle {
            self.checker = Some(StreamChecker::new(FRANKA_LIMITS, self.q));
            self.mode = RobotMode::Moving;
        }
        let checker = self.checker.as_mut().expect("moving has a checker");
        match checker.push(&c.q) {
            Ok(()) => {
                self.ddq = c.ddq;
                self.dq = c.dq;
                self.q = c.q;
                self.lost = 0;
                self.last_command = c.sequence;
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

impl Driver for MockDriver {
    fn cycle(&mut self, command: Option<&JointCommand>) -> RobotState {
        if self.frozen {
            return self.state();
        }
        self.cycle += 1;
        // Indexed, not collected: the 1 kHz cycle allocates nothing.
        for k in 0..self.config.faults.len() {
            let (at, fault) = self.config.faults[k];
            if at != self.cycle {
                continue;
            }
            match fault {
                Fault::EmergencyStop => {
                    self.errors |= errors::EMERGENCY_STOP;
                    self.mode = RobotMode::Stopped;
                    self.checker = None;
                    self.braking = true;
                }
                Fault::Reflex => self.reflex(errors::ACCELERATION_DISCONTINUITY),
                Fault::Frozen => {
                    self.frozen = true;
                    return self.state();
                }
            }
        }
        match self.mode {
            RobotMode::Reflex | RobotMode::Stopped => {
                if self.braking {
                    self.brake();
                }
            }
            RobotMode::Idle | RobotMode::Moving => {
                if self.braking {
                    self.brake();
                } else {
                    match command {
                        Some(c) => self.apply(c),
                        None => self.lose_packet(),
                    }
                }
            }
        }
        self.state_sequence += 1;
        self.state()
    }

    fn gripper(&mut self, request: &GripperRequest) -> GripperResponse {
        if request.validate().is_err() {
            return GripperResponse {
                accepted: 0,
                grasped: 0,
                width: self.width,
            };
        }
        match GripperAction::from_wire(request.action) {
            Some(GripperAction::Move) => self.width = request.width,
            Some(GripperAction::Grasp) => self.width = request.width,
            _ => {}
        }
        // The mock has no objects: a grasp holds nothing.
        GripperResponse {
            accepted: 1,
            grasped: 0,
            width: self.width,
        }
    }

    fn stop(&mut self) {
        if self.mode == RobotMode::Moving || !self.at_rest() {
            self.braking = true;
        }
        self.mode = RobotMode::Stopped;
        self.checker = None;
    }

    fn recover(&mut self) -> bool {
        if self.frozen || !self.at_rest() {
            return false;
        }
        self.errors = 0;
        self.mode = RobotMode::Idle;
        self.lost = 0;
        true
    }

    fn state(&self) -> RobotState {
        RobotState {
            sequence: self.state_sequence,
            timestamp_ns: self.cycle * 1_000_000,
            q: self.q,
            dq: self.dq,
            tau: [0.0; DOF],
            errors: self.errors,
            last_command: self.last_command,
            received: 0,
            mode: self.mode as u32,
        }
    }
}
