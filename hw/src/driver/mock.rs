//! The mock Franka driver for hardware-in-the-loop tests without a robot: the arm follows the
//! commands as a Panda does ([`FollowingArm`]), with Franka-like link timing (latency, jitter
//! and packet loss, seeded), a gripper that takes the time its speed allows, and a fault
//! schedule (emergency stop, reflex, lost link, frozen driver) for the executive's tests.
//! With a [`WristCamera`] it has a camera, and its fingers stop on the object they close on.

use kinematics::JointVector;
use kinematics::franka_rules::CONTROL_PERIOD;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::Driver;
use super::JointCommand;
use super::arm::FollowingArm;
pub use super::faults::Fault;
use super::faults::FaultSchedule;
use super::wrist_camera::WristCamera;
use crate::messages::{GripperAction, GripperRequest, GripperResponse, RobotState};

/// Franka-like timing of the link between the adapter and the robot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkTiming {
    /// Cycles a command takes to reach the robot.
    pub latency_cycles: u32,
    /// A late command takes up to this many more cycles …
    pub jitter_cycles: u32,
    /// … and a command is late with this probability.
    pub jitter_probability: f64,
    /// Probability that a command is lost.
    pub packet_loss: f64,
    /// Seed of the draws.
    pub seed: u64,
}

impl Default for LinkTiming {
    fn default() -> Self {
        Self {
            latency_cycles: 0,
            jitter_cycles: 0,
            jitter_probability: 0.0,
            packet_loss: 0.0,
            seed: 1,
        }
    }
}

/// Settings of the mock driver.
#[derive(Debug, Clone, PartialEq)]
pub struct MockConfig {
    /// Where the arm starts, at rest.
    pub start: JointVector,
    /// Faults and the cycle each happens at.
    pub faults: Vec<(u64, Fault)>,
    /// Timing of the link to the robot.
    pub timing: LinkTiming,
    /// Width of a pretend object between the fingers (m): a grasp stops there; `None`: the
    /// fingers close on nothing.
    pub held_width: Option<f64>,
}

impl Default for MockConfig {
    fn default() -> Self {
        Self {
            start: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785],
            faults: Vec::new(),
            timing: LinkTiming::default(),
            held_width: None,
        }
    }
}

/// Commands on their way to the robot, at most this many at once.
const IN_FLIGHT: usize = 32;

/// A gripper motion in progress.
#[derive(Debug, Clone, Copy)]
struct FingerMotion {
    cycles_left: u64,
    response: GripperResponse,
}

/// The mock driver's state.
pub struct MockDriver {
    config: MockConfig,
    arm: FollowingArm,
    rng: ChaCha8Rng,
    cycle: u64,
    in_flight: [(u64, Option<JointCommand>); IN_FLIGHT],
    faults: FaultSchedule,
    width: f64,
    finger: Option<FingerMotion>,
    camera: Option<Box<dyn WristCamera>>,
}

impl MockDriver {
    /// A mock arm at rest at `config.start`, hand open.
    pub fn new(config: MockConfig) -> Self {
        Self {
            arm: FollowingArm::new(config.start),
            rng: ChaCha8Rng::seed_from_u64(config.timing.seed),
            faults: FaultSchedule::new(config.faults.clone()),
            config,
            cycle: 0,
            in_flight: [(0, None); IN_FLIGHT],
            width: 0.08,
            finger: None,
            camera: None,
        }
    }

    /// The driver with a wrist camera on a scene file: frames on request, and a grasp stops
    /// where the fingers meet the scene's object between them (not at `held_width`).
    pub fn with_camera(self, camera: impl WristCamera + 'static) -> Self {
        Self {
            camera: Some(Box::new(camera)),
            ..self
        }
    }

    /// The sequence number of the last setpoint the arm applied (the link may have delayed
    /// or lost later ones).
    pub fn last_applied(&self) -> u64 {
        self.arm.last_command()
    }

    /// Sends `command` over the simulated link; returns the command that reaches the robot
    /// in this cycle (the newest of those due), if any.
    fn link(&mut self, command: Option<&JointCommand>) -> Option<JointCommand> {
        let timing = self.config.timing;
        if let Some(c) = command
            && !(timing.packet_loss > 0.0 && self.rng.random_bool(timing.packet_loss.min(1.0)))
        {
            let late = timing.jitter_cycles > 0
                && timing.jitter_probability > 0.0
                && self.rng.random_bool(timing.jitter_probability.min(1.0));
            let extra = if late {
                self.rng.random_range(1..=timing.jitter_cycles)
            } else {
                0
            };
            let delay = u64::from(timing.latency_cycles + extra);
            if let Some(slot) = self.in_flight.iter_mut().find(|s| s.1.is_none()) {
                *slot = (self.cycle + delay, Some(*c));
            }
        }
        let mut due: Option<JointCommand> = None;
        for slot in &mut self.in_flight {
            if slot.0 <= self.cycle
                && let Some(c) = slot.1.take()
                && due.is_none_or(|d| c.sequence > d.sequence)
            {
                due = Some(c);
            }
        }
        due
    }
}

impl Driver for MockDriver {
    fn cycle(&mut self, command: Option<&JointCommand>) -> Option<RobotState> {
        if !self.faults.begin_cycle(&mut self.cycle, &mut self.arm) {
            return None;
        }
        let arrived = self.link(command);
        self.arm.cycle(arrived.as_ref());
        if let Some(f) = self.finger.as_mut() {
            f.cycles_left = f.cycles_left.saturating_sub(1);
        }
        Some(self.state())
    }

    fn gripper_start(&mut self, request: &GripperRequest) -> Result<(), String> {
        request.validate()?;
        if self.faults.frozen() {
            return Err("the driver is frozen".into());
        }
        let action = GripperAction::from_wire(request.action).expect("validated");
        let q = *self.arm.q();
        let (target, grasped) = match action {
            GripperAction::Move => {
                if let Some(camera) = self.camera.as_mut()
                    && request.width > self.width
                {
                    camera.release(&q);
                }
                (request.width, false)
            }
            GripperAction::Grasp => {
                let (held, width) = match &self.camera {
                    Some(camera) => match camera.between_fingers(&q, self.width) {
                        Some((object, width)) => (Some(object), Some(width)),
                        None => (None, None),
                    },
                    None => (None, self.config.held_width),
                };
                let stop = width.unwrap_or(0.0);
                let grasped = width.is_some()
                    && stop >= request.width - request.epsilon_inner
                    && stop <= request.width + request.epsilon_outer;
                if let (Some(camera), Some(object), true) = (self.camera.as_mut(), held, grasped) {
                    camera.hold(&q, object);
                }
                (stop, grasped)
            }
            GripperAction::Stop => (self.width, false),
        };
        let seconds = (target - self.width).abs() / request.speed.max(1e-3);
        self.width = target;
        self.finger = Some(FingerMotion {
            cycles_left: (seconds / CONTROL_PERIOD).ceil() as u64,
            response: GripperResponse {
                accepted: 1,
                grasped: u32::from(grasped),
                width: target,
            },
        });
        Ok(())
    }

    fn gripper_done(&mut self) -> Option<GripperResponse> {
        match self.finger {
            Some(f) if f.cycles_left == 0 => {
                self.finger = None;
                Some(f.response)
            }
            _ => None,
        }
    }

    fn gripper_width(&self) -> f64 {
        self.width
    }

    fn capture_frame(&mut self) -> Result<u64, String> {
        let q = *self.arm.q();
        match self.camera.as_mut() {
            Some(camera) if self.faults.loses_frame(self.cycle) => Ok(camera.lose_frame()),
            Some(camera) => camera.capture(&q),
            None => {
                Err("the mock driver has no camera; give it one with --camera sim:SCENE".into())
            }
        }
    }

    fn stop(&mut self) {
        self.arm.stop(0);
    }

    fn recover(&mut self) -> bool {
        !self.faults.frozen() && self.arm.recover()
    }

    fn state(&self) -> RobotState {
        self.arm.state(self.faults.errors())
    }
}
