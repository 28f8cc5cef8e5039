//! The simulated robot: the arm follows the setpoints kinematically as a position-controlled
//! Panda does ([`FollowingArm`]); the hand, its force-limited fingers and the scene's objects
//! are physical (rapier3d, [`SimWorld`]), so closing on an object grasps it, lifting carries
//! it and a link that sweeps into an object pushes it. Camera frames are rendered on request
//! from the current arm pose by a worker thread, which publishes them zero-copy. It plays the
//! same fault schedule as the mock driver.

use kinematics::fk::LinkPoses;
use kinematics::frames::CameraMount;
use kinematics::franka_rules::CONTROL_PERIOD;
use kinematics::gripper::Gripper;
use kinematics::{ArmCollision, JointVector, Link, PandaModel};
use sim::Scene;
use sim::world::SimWorld;

use super::Driver;
use super::JointCommand;
use super::arm::FollowingArm;
use super::camera::CameraWorker;
use super::faults::{Fault, FaultSchedule};
use super::wrist_camera::CameraSetup;
use crate::error::HwError;
use crate::messages::{GripperAction, GripperRequest, GripperResponse, RobotState};

/// Settings of the simulated robot.
#[derive(Debug, Clone)]
pub struct SimConfig {
    /// The scene on the table.
    pub scene: Scene,
    /// Where the arm starts, at rest.
    pub start: JointVector,
    /// One physics step every this many 1 kHz cycles.
    pub physics_every: u32,
    /// Add the depth camera's noise to rendered frames.
    pub camera_noise: bool,
    /// Send the rendered instance masks with each frame (else every label is `NONE`).
    pub camera_masks: bool,
    /// The wrist camera: intrinsics and mount on the hand.
    pub camera: CameraSetup,
    /// Faults to play, at their cycles.
    pub faults: Vec<(u64, Fault)>,
}

/// A grasp or move of the fingers in progress.
#[derive(Debug, Clone, Copy)]
struct FingerTask {
    action: GripperAction,
    /// Where the fingers head (m).
    goal: f64,
    /// The motors' target now, ramped towards `goal` at the commanded speed (m).
    target: f64,
    speed: f64,
    force: f64,
    request: GripperRequest,
    /// Physics steps the fingers have stood still since the target reached the goal.
    still: u32,
    /// Physics steps left before the task ends wherever the fingers are.
    steps_left: u32,
}

/// The fingers count as still below this opening rate (m/s) …
const STILL_RATE: f64 = 0.002;
/// … for this long (s).
const STILL_TIME: f64 = 0.05;
/// A move is done within this of its goal (m).
const MOVE_TOLERANCE: f64 = 0.001;
/// Force of a plain move (N).
const MOVE_FORCE: f64 = 70.0;
/// A finger task ends this long (s) after its motion should have, still or not (an object
/// that keeps sliding between the fingers).
const FINGER_GRACE: f64 = 1.0;

/// The simulated robot.
pub struct SimDriver {
    arm: FollowingArm,
    model: PandaModel,
    world: SimWorld,
    physics_every: u32,
    cycle: u64,
    finger: Option<FingerTask>,
    finished: Option<GripperResponse>,
    camera: CameraWorker,
    mount: CameraMount,
    faults: FaultSchedule,
    /// Height below which an object has left the table (m).
    floor: f64,
    /// The scene's ids, in scene order, of the objects not yet seen leaving the table.
    on_table: Vec<Option<u32>>,
}

/// An object whose centre is this far below the table top has left it (m).
const BELOW_TABLE: f64 = 0.05;

impl SimDriver {
    /// Loads the Panda, builds the scene's world with the arm at `config.start` (hand open)
    /// and starts the camera worker.
    pub fn new(config: SimConfig) -> Result<Self, HwError> {
        let model = PandaModel::load_default().map_err(|e| HwError::Config(e.to_string()))?;
        let arm = ArmCollision::load(&model, &Default::default())
            .map_err(|e| HwError::Config(e.to_string()))?;
        let gripper = Gripper::new(&model, &arm);
        let width = gripper.max_width;
        let poses = model.link_poses(&config.start, width);
        let dt = CONTROL_PERIOD * f64::from(config.physics_every.max(1));
        let world = SimWorld::new(&config.scene, &arm, &gripper, &poses, width, dt)
            .map_err(|e| HwError::Config(e.to_string()))?;
        let camera = CameraWorker::start(
            &config.scene,
            config.camera.intrinsics,
            config.camera_noise,
            config.camera_masks,
        )?;
        Ok(Self {
            arm: FollowingArm::new(config.start),
            model,
            world,
            physics_every: config.physics_every.max(1),
            cycle: 0,
            finger: None,
            finished: None,
            camera,
            mount: config.camera.mount,
            faults: FaultSchedule::new(config.faults),
            floor: config.scene.table.top_height - BELOW_TABLE,
            on_table: config.scene.objects.iter().map(|o| Some(o.id)).collect(),
        })
    }

    /// Where object `i` (scene order) is now.
    pub fn object_pose(&self, i: usize) -> nalgebra::Isometry3<f64> {
        self.world.object_pose(i)
    }

    /// Says on stderr, once per object, when one falls below the table top: dropped in the
    /// drop zone, or knocked off — where the hand was then tells which.
    fn report_objects_off_the_table(&mut self, poses: &LinkPoses) {
        let floor = self.floor;
        for (i, slot) in self.on_table.iter_mut().enumerate() {
            let Some(id) = *slot else { continue };
            let at = self.world.object_pose(i).translation.vector;
            if at.z < floor {
                *slot = None;
                let hand = poses.get(Link::Hand).translation.vector;
                eprintln!(
                    "clutch-hw: object {id} left the table at {:.2} s, at ({:.2}, {:.2}, {:.2}) m; \
                     hand at ({:.2}, {:.2}, {:.2}) m, fingers {:.3} m",
                    self.cycle as f64 * CONTROL_PERIOD,
                    at.x,
                    at.y,
                    at.z,
                    hand.x,
                    hand.y,
                    hand.z,
                    self.world.finger_width()
                );
            }
        }
    }

    /// The pose of every link now.
    pub fn link_poses(&self) -> LinkPoses {
        self.model
            .link_poses(self.arm.q(), self.world.finger_width())
    }

    /// One physics step: the fingers' task advances, the arm's links and hand move to
    /// where the arm is.
    fn step_physics(&mut self) {
        let dt = CONTROL_PERIOD * f64::from(self.physics_every);
        if let Some(task) = self.finger.as_mut() {
            let step = task.speed * dt;
            task.target = if task.target > task.goal {
                (task.target - step).max(task.goal)
            } else {
                (task.target + step).min(task.goal)
            };
            self.world.drive_fingers(task.target, task.force);
        }
        let poses = self.link_poses();
        self.world.step(&poses);
        self.report_objects_off_the_table(&poses);
        let width = self.world.finger_width();
        let Some(task) = self.finger.as_mut() else {
            return;
        };
        if task.target == task.goal && self.world.finger_rate().abs() < STILL_RATE {
            task.still += 1;
        } else {
            task.still = 0;
        }
        let still = f64::from(task.still) * dt >= STILL_TIME;
        task.steps_left = task.steps_left.saturating_sub(1);
        let done = task.steps_left == 0
            || match task.action {
                GripperAction::Move => (width - task.goal).abs() <= MOVE_TOLERANCE || still,
                GripperAction::Grasp | GripperAction::Stop => still,
            };
        if done {
            let r = task.request;
            let grasped = task.action == GripperAction::Grasp
                && width >= r.width - r.epsilon_inner
                && width <= r.width + r.epsilon_outer;
            self.finished = Some(GripperResponse {
                accepted: 1,
                grasped: u32::from(grasped),
                width,
            });
            self.finger = None;
        }
    }
}

impl Driver for SimDriver {
    fn cycle(&mut self, command: Option<&JointCommand>) -> Option<RobotState> {
        if !self.faults.begin_cycle(&mut self.cycle, &mut self.arm) {
            return None;
        }
        self.arm.cycle(command);
        if self.cycle.is_multiple_of(u64::from(self.physics_every)) {
            self.step_physics();
        }
        Some(self.state())
    }

    fn gripper_start(&mut self, request: &GripperRequest) -> Result<(), String> {
        request.validate()?;
        let action = GripperAction::from_wire(request.action).expect("validated");
        let width = self.world.finger_width();
        let (goal, speed, force) = match action {
            GripperAction::Move => (request.width, request.speed, MOVE_FORCE),
            // A grasp closes until the fingers stand still on the object (or meet), pressing
            // with the commanded force.
            GripperAction::Grasp => (0.0, request.speed, request.force),
            GripperAction::Stop => (width, 0.1, MOVE_FORCE),
        };
        self.finished = None;
        let seconds = (goal - width).abs() / speed.max(1e-3) + FINGER_GRACE;
        let dt = CONTROL_PERIOD * f64::from(self.physics_every);
        self.finger = Some(FingerTask {
            action,
            goal,
            target: width,
            speed,
            force,
            request: *request,
            still: 0,
            steps_left: (seconds / dt).ceil() as u32,
        });
        Ok(())
    }

    fn gripper_done(&mut self) -> Option<GripperResponse> {
        self.finished.take()
    }

    fn gripper_width(&self) -> f64 {
        self.world.finger_width()
    }

    fn capture_frame(&mut self) -> Result<u64, String> {
        if self.faults.loses_frame(self.cycle) {
            return Ok(self.camera.lose());
        }
        let hand = *self.link_poses().get(Link::Hand);
        let camera = self.mount.camera_pose(&hand);
        let objects = (0..self.world.object_count())
            .map(|i| self.world.object_pose(i))
            .collect();
        self.camera.request(camera, objects)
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
