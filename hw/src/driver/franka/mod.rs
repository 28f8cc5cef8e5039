//! The Franka driver: a real Panda (FCI v5) or FR3 (FCI v10) over Franka's own protocol with
//! franka-rs. Each cycle blocks on the robot's next state, so the robot's clock paces the
//! adapter's loop. A trajectory's setpoints go out as one joint-position motion (joint
//! impedance), opened at its first setpoint and finished after its last; a stop brakes on the
//! same jerk-limited profile as the other drivers and then finishes the motion. Franka's
//! errors are mapped onto the contract's names, the Franka Hand runs on a thread of its own,
//! and the connected robot's joint limits (from the URDF it serves) bound every trajectory.

use std::sync::mpsc::TryRecvError;

use franka::robot::ActiveMotionGenerator;
use franka::{
    FciVersion, FrankaError, JointPositions, MoveControllerMode, RealtimeConfig, Robot,
    RobotMode as FrankaMode, RobotState as FrankaState, motion_finished,
};
use kinematics::{DOF, FRANKA_LIMITS, JointLimits, JointVector};

mod hand;
mod limits;

pub use limits::served_limits;

use super::arm::brake_step;
use super::wrist_camera::WristCamera;
use super::{Driver, JointCommand};
use crate::error::HwError;
use crate::messages::{
    GripperAction, GripperRequest, GripperResponse, RobotMode, RobotState, errors,
};
use hand::HandWorker;
use limits::error_bits;

/// Where the limits that bound every trajectory come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitsFrom {
    /// The URDF the robot serves (FCI v10); the Panda's published limits on FCI v5, which
    /// serves none.
    Robot,
    /// The Panda's published limits, whatever the robot says (for a cell whose integrator
    /// vouches for them).
    Panda,
}

/// Settings of the Franka driver.
#[derive(Debug, Clone, PartialEq)]
pub struct FrankaConfig {
    /// The robot's address (`HOST` or `HOST:PORT`; FCI's port 1337 by default).
    pub host: String,
    /// Where the joint limits come from.
    pub limits: LimitsFrom,
    /// Connect the Franka Hand (its server on port 1338 of the same host) and home it.
    pub gripper: bool,
}

/// How far a trajectory may start from the measured position, and a Panda's held one from
/// it (rad): a real arm's joint impedance ends a motion a few milliradians off its last
/// setpoint (franka-sim's up to about 5), which is where the executive plans the next one from;
/// as much as the executive lets a motion end from its goal.
const HELD_TOLERANCE: f64 = 1e-2;

/// The braking that ends a stopped motion: from the last setpoint, one jerk-limited step a
/// cycle.
#[derive(Debug, Clone, Copy)]
struct Brake {
    q: JointVector,
    dq: JointVector,
    ddq: JointVector,
}

/// A Panda or an FR3 over FCI.
pub struct FrankaDriver {
    robot: &'static Robot,
    motion: Option<ActiveMotionGenerator<'static, JointPositions>>,
    limits: JointLimits,
    /// What the running motion's setpoints are shifted by: on a Panda, the robot's held
    /// position (`q_d`) less the trajectory's start, so that the motion opens where it holds.
    offset: JointVector,
    /// Whether the robot's position-dependent velocity limits bound trajectories (with the
    /// robot's own limits; not when told to trust the Panda's).
    envelope: bool,
    last: Option<JointCommand>,
    brake: Option<Brake>,
    stopped: bool,
    /// Errors the driver saw itself (the link lost), beside the robot's own.
    own_errors: u64,
    state: RobotState,
    /// The robot's clock at the last state (ms), and the cycles the last exchange spanned.
    time_ms: u64,
    elapsed: u64,
    hand: Option<HandWorker>,
    camera: Option<Box<dyn WristCamera>>,
    gripping: Option<GripperAction>,
}

impl FrankaDriver {
    /// Connects to the robot (FCI version checked by franka-rs: v10 for an FR3, v5 for a
    /// Panda), reads its joint limits and first state, sets Franka's default collision
    /// behaviour and impedance, and connects the hand.
    pub fn connect(config: &FrankaConfig) -> Result<Self, HwError> {
        let at = &config.host;
        // franka-rs runs in the adapter's loop thread, whose scheduling the adapter sets
        // itself (`--realtime`).
        let robot = Robot::new(at, RealtimeConfig::Ignore).map_err(|e| connect_error(at, e))?;
        // The connection lives as long as the process: the motion handle borrows it.
        let robot: &'static Robot = Box::leak(Box::new(robot));
        let limits = match config.limits {
            LimitsFrom::Panda => FRANKA_LIMITS,
            LimitsFrom::Robot => match robot.fci_version() {
                FciVersion::V5 => FRANKA_LIMITS,
                FciVersion::V10 => {
                    let urdf = robot
                        .robot_model()
                        .map_err(|e| HwError::Config(format!("robot {at}: its URDF: {e}")))?;
                    served_limits(&urdf, robot.fci_version())
                        .map_err(|e| HwError::Config(format!("robot {at}: its URDF: {e}")))?
                }
            },
        };
        robot
            .set_collision_behavior(
                [20.0; 7], [20.0; 7], [10.0; 7], [10.0; 7], [20.0; 6], [20.0; 6], [10.0; 6],
                [10.0; 6],
            )
            .and_then(|()| {
                robot.set_joint_impedance([3000.0, 3000.0, 3000.0, 2500.0, 2500.0, 2000.0, 2000.0])
            })
            .map_err(|e| HwError::Config(format!("robot {at}: setting its behaviour: {e}")))?;
        let first = robot
            .read_once()
            .map_err(|e| HwError::Config(format!("robot {at}: reading its state: {e}")))?;
        let hand = if config.gripper {
            Some(HandWorker::start(at)?)
        } else {
            None
        };
        let mut driver = Self {
            robot,
            motion: None,
            limits,
            offset: [0.0; DOF],
            envelope: config.limits == LimitsFrom::Robot,
            last: None,
            brake: None,
            stopped: false,
            own_errors: 0,
            state: RobotState::zeroed(),
            time_ms: first.time.as_millis(),
            elapsed: 1,
            hand,
            camera: None,
            gripping: None,
        };
        driver.absorb(&first);
        Ok(driver)
    }

    /// The driver with a wrist camera on a scene file (the robot has none that clutch reads):
    /// frames render the scene from where the measured arm holds the camera, and an object
    /// the hand grasps rides in it.
    pub fn with_camera(self, camera: impl WristCamera + 'static) -> Self {
        Self {
            camera: Some(Box::new(camera)),
            ..self
        }
    }

    /// The robot's server version and FCI version, for the log.
    pub fn describe(&self) -> String {
        let version = match self.robot.fci_version() {
            FciVersion::V5 => "FCI v5 (Panda)",
            FciVersion::V10 => "FCI v10 (FR3)",
        };
        format!("server version {}, {version}", self.robot.server_version())
    }

    /// The setpoint of this cycle: the next braking step while stopping, else `command`.
    fn setpoint(&mut self, command: Option<&JointCommand>) -> Option<([f64; DOF], bool)> {
        if let Some(b) = self.brake.as_mut() {
            let moving = brake_step(&self.limits, &mut b.q, &mut b.dq, &mut b.ddq);
            let q = b.q;
            if !moving {
                self.brake = None;
            }
            return Some((q, !moving));
        }
        command.map(|c| {
            self.last = Some(*c);
            (c.q, false)
        })
    }

    /// One exchange with the robot: `setpoint` (and whether it is the motion's last) sent
    /// when a motion runs or starts, the motion finished when none comes, and the next state.
    fn exchange(
        &mut self,
        setpoint: Option<([f64; DOF], bool)>,
    ) -> Result<FrankaState, FrankaError> {
        let shift = |offset: &JointVector, q: [f64; DOF]| -> JointPositions {
            JointPositions::new(std::array::from_fn(|j| q[j] + offset[j]))
        };
        match (self.motion.as_mut(), setpoint) {
            (None, None) => self.robot.read_once(),
            (None, Some((q, _))) => {
                let motion = self.motion.insert(
                    self.robot
                        .start_joint_position_control(MoveControllerMode::JointImpedance)?,
                );
                let (opening, _) = motion.read_once()?;
                // A Panda (FCI v5) opens a motion from the position it holds (`q_d`), as
                // libfranka's examples do; an FR3 (v10) from the measured one, where the
                // trajectory starts (within the start tolerance).
                self.offset = match self.robot.fci_version() {
                    FciVersion::V5 => std::array::from_fn(|j| opening.q_d[j] - q[j]),
                    FciVersion::V10 => [0.0; DOF],
                };
                if self.offset.iter().any(|d| d.abs() > HELD_TOLERANCE) {
                    self.offset = [0.0; DOF];
                }
                motion.write_once(&shift(&self.offset, q), None)?;
                Ok(motion.read_once()?.0)
            }
            (Some(motion), Some((q, false))) => {
                motion.write_once(&shift(&self.offset, q), None)?;
                Ok(motion.read_once()?.0)
            }
            // The motion's last setpoint, or none after it: finished there.
            (Some(motion), last) => {
                let q = last.map_or_else(|| self.last.map_or(self.state.q, |c| c.q), |(q, _)| q);
                motion.write_once(&motion_finished(shift(&self.offset, q)), None)?;
                self.motion = None;
                self.robot.read_once()
            }
        }
    }

    /// The contract's state of the robot's `s`.
    fn absorb(&mut self, s: &FrankaState) {
        let mut bits = self.own_errors | error_bits(&s.current_errors.names());
        if s.robot_mode == FrankaMode::Reflex {
            bits |= error_bits(&s.last_motion_errors.names());
        }
        let mode = match s.robot_mode {
            FrankaMode::Reflex | FrankaMode::AutomaticErrorRecovery => RobotMode::Reflex,
            FrankaMode::UserStopped => {
                bits |= errors::EMERGENCY_STOP;
                RobotMode::Stopped
            }
            _ if self.own_errors != 0 => RobotMode::Reflex,
            _ if self.stopped => RobotMode::Stopped,
            FrankaMode::Move => RobotMode::Moving,
            FrankaMode::Idle => RobotMode::Idle,
            FrankaMode::Guiding | FrankaMode::Other => RobotMode::Stopped,
        };
        self.state = RobotState {
            q: s.q,
            dq: s.dq,
            tau: s.tau_J,
            errors: bits,
            mode: mode as u32,
            ..RobotState::zeroed()
        };
    }

    /// A failed exchange: the motion is over; the robot's state says why (a reflex), or the
    /// link is gone.
    fn failed(&mut self, e: &FrankaError) {
        eprintln!("clutch-hw: franka: {e}");
        self.motion = None;
        self.brake = None;
        match e {
            FrankaError::Network(_) => self.own_errors |= errors::COMMUNICATION_CONSTRAINTS,
            FrankaError::InvalidArgument(_) => self.own_errors |= errors::INVALID_COMMAND,
            _ => {}
        }
        match self.robot.read_once() {
            Ok(s) => self.absorb(&s),
            Err(read) => {
                eprintln!("clutch-hw: franka: no state after the failure: {read}");
                self.own_errors |= errors::COMMUNICATION_CONSTRAINTS;
                self.state.errors |= self.own_errors;
                self.state.mode = RobotMode::Reflex as u32;
            }
        }
    }
}

/// A connection error in words an integrator can act on.
fn connect_error(at: &str, e: FrankaError) -> HwError {
    let hint = match &e {
        FrankaError::Network(_) => {
            " (is the robot on and FCI activated in Desk, and this host on its network?)"
        }
        _ => "",
    };
    HwError::Config(format!("cannot connect to the robot at {at}: {e}{hint}"))
}

impl Driver for FrankaDriver {
    fn cycle(&mut self, command: Option<&JointCommand>) -> Option<RobotState> {
        let setpoint = self.setpoint(command);
        let moving = self.motion.is_some();
        match self.exchange(setpoint) {
            Ok(s) => {
                // Starting a motion takes the robot a few cycles of its own; once running,
                // each exchange should span one.
                let now = s.time.as_millis();
                self.elapsed = if moving {
                    now.saturating_sub(self.time_ms).max(1)
                } else {
                    1
                };
                self.time_ms = now;
                self.absorb(&s);
            }
            Err(e) => {
                self.elapsed = 1;
                self.failed(&e);
            }
        }
        Some(self.state)
    }

    fn elapsed_cycles(&self) -> u64 {
        self.elapsed
    }

    fn paced(&self) -> bool {
        true
    }

    fn limits(&self) -> JointLimits {
        self.limits
    }

    fn start_tolerance(&self) -> f64 {
        HELD_TOLERANCE
    }

    fn velocity_limits(&self, q: &JointVector) -> Option<(JointVector, JointVector)> {
        (self.envelope && self.robot.fci_version() == FciVersion::V10).then(|| {
            (
                self.robot.lower_joint_velocity_limits(q),
                self.robot.upper_joint_velocity_limits(q),
            )
        })
    }

    fn gripper_start(&mut self, request: &GripperRequest) -> Result<(), String> {
        request.validate()?;
        let hand = self
            .hand
            .as_ref()
            .ok_or("the Franka Hand is not connected (franka.gripper is off)")?;
        let action = GripperAction::from_wire(request.action).ok_or("unknown action")?;
        if let Some(camera) = self.camera.as_mut()
            && action == GripperAction::Move
            && request.width > hand.width
        {
            camera.release(&self.state.q);
        }
        hand.requests
            .send(*request)
            .map_err(|_| "the Franka Hand's thread has ended".to_string())?;
        self.gripping = Some(action);
        Ok(())
    }

    fn gripper_done(&mut self) -> Option<GripperResponse> {
        let hand = self.hand.as_mut()?;
        let (response, width) = match hand.answers.try_recv() {
            Ok(answer) => answer,
            Err(TryRecvError::Empty) => return None,
            Err(TryRecvError::Disconnected) => (
                GripperResponse {
                    accepted: 0,
                    grasped: 0,
                    width: hand.width,
                },
                hand.width,
            ),
        };
        hand.width = width;
        let grasp = self.gripping.take() == Some(GripperAction::Grasp);
        if let Some(camera) = self.camera.as_mut()
            && grasp
            && response.grasped == 1
            && let Some((object, _)) = camera.between_fingers(&self.state.q, 0.08)
        {
            camera.hold(&self.state.q, object);
        }
        Some(response)
    }

    fn gripper_width(&self) -> f64 {
        self.hand.as_ref().map_or(0.0, |h| h.width)
    }

    fn capture_frame(&mut self) -> Result<u64, String> {
        let q = self.state.q;
        match self.camera.as_mut() {
            Some(camera) => camera.capture(&q),
            None => Err(
                "the franka driver reads no camera; give it frames of a scene with --camera sim:SCENE"
                    .into(),
            ),
        }
    }

    fn stop(&mut self) {
        self.stopped = true;
        if self.motion.is_some()
            && self.brake.is_none()
            && let Some(c) = self.last
        {
            self.brake = Some(Brake {
                q: c.q,
                dq: c.dq,
                ddq: c.ddq,
            });
        }
    }

    fn recover(&mut self) -> bool {
        if self.motion.is_some() {
            return false;
        }
        let reflex = RobotMode::from_wire(self.state.mode) == Some(RobotMode::Reflex);
        if reflex
            && self.own_errors == 0
            && let Err(e) = self.robot.automatic_error_recovery()
        {
            eprintln!("clutch-hw: franka: error recovery: {e}");
            return false;
        }
        if self.own_errors != 0 {
            // A lost link stays lost: the robot must be reconnected.
            if self.robot.read_once().is_err() {
                return false;
            }
            self.own_errors = 0;
        }
        self.stopped = false;
        match self.robot.read_once() {
            Ok(s) => {
                self.absorb(&s);
                RobotMode::from_wire(self.state.mode) == Some(RobotMode::Idle)
            }
            Err(_) => false,
        }
    }

    fn state(&self) -> RobotState {
        self.state
    }
}
