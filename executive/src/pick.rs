//! The pick sequence as an explicit state machine, open loop as in the paper: for each pick
//! the arm goes to the observation pose, takes one frame, plans, then executes the whole pick
//! on kinematics alone — Observe → Plan → Approach → Grasp → Lift → Place → Retreat →
//! Verify. Every transition is logged with its reason. A pick whose object is still on the
//! table at Verify (the fingers closed on nothing, or it slipped) is tried once more from a
//! new observation, without the grasp that failed (the paper's two-attempt protocol).

use std::path::{Path, PathBuf};
use std::time::Instant;

use kinematics::camera::LabelImage;
use kinematics::gripper::Grasp;
use kinematics::observation::observation_configuration;
use kinematics::workspace::Table;
use kinematics::{JointVector, PandaModel, SafetyScale};
use nalgebra::Isometry3;
use perception::masks::{MaskConfig, MaskMaker, has_no_masks};
use planner::grasp::blockers::{Blocker, rank_blockers};
use planner::grasp::learned::{Models, default_models_dir};
use planner::grasp::pipeline::{GraspPlan, GraspPlanConfig, Method, Observation, plan_grasps};
use planner::motion::{JointTrajectory, Motion, MotionLimits, Segment, SegmentKind, SegmentPath};

use crate::operator::messages::id_of_label;
use crate::pick_motion::{
    ArmModels, ArmPlanning, Candidate, MIN_SCORE, drop_zone, first_pick, path_blockers,
    refused_summary,
};
use crate::plan_pictures::{write_blockers, write_grasps};
use crate::recording::{Recording, RecordingError};
use crate::robot::{CameraView, Robot, RobotError};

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

/// What planning found for the target.
enum Planned {
    /// The best grasp the arm reaches: its score, the object's width between the fingers
    /// (where they should stop), the pick motion and the grasp.
    Pick(f64, f64, Motion, Grasp),
    /// No grasp, and why.
    NoGrasp(String),
    /// Every grasp of positive quality collides with the clutter: the objects in the way.
    Blocked(Vec<Blocker>),
}

/// Force of the grasps (N).
const GRASP_FORCE: f64 = 20.0;
/// A grasp within this of one that failed earlier in the same pick is not tried again (m,
/// the control points' mean distance; the paper's coverage radius).
const RETRY_DISTANCE: f64 = 0.02;
/// A grasp whose collision score reaches this runs into the clutter.
const COLLIDES: f64 = 0.5;
/// Share of Franka's jerk limits the executive's motions use. When setpoints come late the
/// robot extrapolates at constant acceleration and checks the jerk the next one implies: at
/// a quarter (the default scale) three late cycles in a row at full jerk already read as
/// `joint_motion_generator_acceleration_discontinuity`; at a tenth it takes four.
const MOTION_JERK_SCALE: f64 = 0.1;
/// Share of Franka's velocity limits the executive's motions use: a transit at the full limit
/// leaves the robot's constant-acceleration extrapolation of a late setpoint no room, and
/// reads as `joint_motion_generator_velocity_limits_violation`.
const MOTION_VELOCITY_SCALE: f64 = 0.8;

/// The limits of the executive's motions: Franka's, scaled, and 10 cm/s on straight segments.
pub(crate) fn motion_limits() -> planner::Result<MotionLimits> {
    MotionLimits::new(
        SafetyScale {
            velocity: MOTION_VELOCITY_SCALE,
            jerk: MOTION_JERK_SCALE,
            ..Default::default()
        },
        0.1,
    )
}

/// How many times one motion goes on after the link to the robot failed.
const LINK_RETRIES: u32 = 3;
/// Fewest pixels of an object that count it as visible.
const MIN_VISIBLE_PIXELS: usize = 150;
/// Most blocking objects removed for one target.
const MAX_REMOVALS: usize = 2;
/// How deep removals nest: a blocker's pick removes nothing itself (as in the paper, one
/// level), so that two objects blocking each other cannot recurse.
const MAX_DEPTH: usize = 1;

/// The objects other than `target` seen `before` a pick and not `after` it, as the end of a
/// transition's reason ("" when there are none): knocked off the table, or hidden now.
fn no_longer_seen(before: &CameraView, after: &CameraView, target: u16) -> String {
    let now = Executive::visible(after);
    let gone: Vec<String> = Executive::visible(before)
        .iter()
        .filter(|(l, _)| *l != target && !now.iter().any(|(n, _)| n == l))
        .map(|(l, _)| id_of_label(*l).to_string())
        .collect();
    if gone.is_empty() {
        String::new()
    } else {
        format!("; no longer seen: object {}", gone.join(", "))
    }
}

/// What sees every transition.
type Watcher = Box<dyn FnMut(&Transition)>;

/// The executive's pick sequence around a robot.
pub struct Executive {
    robot: Robot,
    /// IK, collision models, motion limits and sampling, as `clutch plan` and `clutch eval`
    /// plan with them.
    arms: ArmModels,
    observe_q: JointVector,
    /// Where picked objects are let go of (grasp frame).
    drop: Isometry3<f64>,
    method: Method,
    models: Models,
    config: GraspPlanConfig,
    stage: Stage,
    log: Vec<Transition>,
    watcher: Option<Watcher>,
    target: Option<u16>,
    pictures: Option<PathBuf>,
    recording: Option<Recording>,
    plans: usize,
    started: Instant,
    /// Instance masks for frames that come without.
    masks: MaskMaker,
    /// Motions executed to their goal, and how many of them went on after a lost link.
    motions: MotionCount,
}

/// How many motions the robot executed to their goal.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MotionCount {
    /// Motions that ended at their goal.
    pub finished: usize,
    /// Motions that went on after the link to the robot failed part-way.
    pub resumed: usize,
}

impl Executive {
    /// The executive for a cell with `table`, planning grasps with `method`.
    pub fn new(
        robot: Robot,
        model: PandaModel,
        table: &Table,
        method: Method,
    ) -> Result<Self, Box<dyn std::error::Error>> {
        let arms = ArmModels::new(&model)?;
        let ik = &arms.ik;
        let intrinsics = kinematics::camera::Intrinsics::d415();
        let observe_q =
            observation_configuration(ik, &kinematics::CameraMount::default(), &intrinsics, table)?;
        let drop = drop_zone(table);
        // The drop zone must be reachable from where the arm looks.
        ik.solve_nearest(&drop, &observe_q)?;
        let models = Method::load_models(&[method], &default_models_dir())?;
        Ok(Self {
            robot,
            arms,
            observe_q,
            drop,
            method,
            models,
            config: GraspPlanConfig::default(),
            stage: Stage::Idle,
            log: Vec::new(),
            watcher: None,
            target: None,
            pictures: None,
            recording: None,
            plans: 0,
            started: Instant::now(),
            masks: MaskMaker::new(MaskConfig::default()),
            motions: MotionCount::default(),
        })
    }

    /// Every transition so far.
    pub fn log(&self) -> &[Transition] {
        &self.log
    }

    /// The motions executed so far.
    pub fn motions(&self) -> MotionCount {
        self.motions
    }

    /// Calls `watch` with every transition from now on (the operator interface publishes
    /// them as progress events).
    pub fn watch(&mut self, watch: impl FnMut(&Transition) + 'static) {
        self.watcher = Some(Box::new(watch));
    }

    fn go(&mut self, to: Stage, reason: impl Into<String>) {
        let t = Transition {
            from: self.stage,
            to,
            reason: reason.into(),
            at: self.started.elapsed().as_secs_f64(),
            target: self.target,
        };
        eprintln!("[{:8.3} s] {:?} → {:?}: {}", t.at, t.from, t.to, t.reason);
        if let Some(w) = self.watcher.as_mut() {
            w(&t);
        }
        if let Some(r) = self.recording.as_mut() {
            r.transition(&t);
        }
        self.stage = to;
        self.log.push(t);
    }

    /// A joint move from where the arm is to `q`.
    fn move_to(&mut self, q: &JointVector) -> Result<(), RobotError> {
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

    /// Executes `motion`; when the link between the adapter and the robot fails part-way (the
    /// arm stops and is recovered), goes on from where the arm came to rest, [`LINK_RETRIES`]
    /// times at most.
    fn run(&mut self, mut motion: Motion) -> Result<(), RobotError> {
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
                    eprintln!(
                        "[{:8.3} s] {:?}: the link failed {at:.3} s into the motion ({faults}); \
                         recovered, going on from where the arm stopped ({retry} of {LINK_RETRIES})",
                        self.started.elapsed().as_secs_f64(),
                        self.stage
                    );
                    let q = self.robot.q()?;
                    motion = motion
                        .resumed(
                            at,
                            &q,
                            &self.arms.ik,
                            &self.arms.limits,
                            &self.arms.sampling,
                        )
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

    /// Goes to the observation pose and takes one frame; a robot error on the way brings the
    /// executive to Fault, stopping the robot.
    pub fn look(&mut self) -> Result<CameraView, RobotError> {
        self.observe().inspect_err(|e| self.stopped_by(e))
    }

    /// Where an error leaves the executive: Idle after an operator's abort, else Fault with
    /// the robot stopped.
    fn stopped_by(&mut self, e: &RobotError) {
        if matches!(e, RobotError::Aborted) {
            self.go(Stage::Idle, e.to_string());
        } else {
            self.go(Stage::Fault, e.to_string());
            let _ = self.robot.stop();
        }
    }

    /// The robot this executive drives.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Where the executive is now.
    pub fn stage(&self) -> Stage {
        self.stage
    }

    /// Goes to the observation pose and takes one frame; a frame without instance masks
    /// (a real depth camera's) is segmented here, each object keeping its label from frame
    /// to frame.
    fn observe(&mut self) -> Result<CameraView, RobotError> {
        self.move_to(&self.observe_q.clone())?;
        let mut view = self.robot.observe()?;
        if has_no_masks(&view.labels) {
            view.labels = self
                .masks
                .label(&view.depth, &view.intrinsics, &view.camera)?;
        }
        Ok(view)
    }

    /// The objects seen in `view`, most visible first: (label, pixels).
    pub fn visible(view: &CameraView) -> Vec<(u16, usize)> {
        let mut counts = std::collections::BTreeMap::<u16, usize>::new();
        for l in &view.labels.data {
            if *l >= LabelImage::object_label(0) {
                *counts.entry(*l).or_default() += 1;
            }
        }
        let mut seen: Vec<(u16, usize)> = counts
            .into_iter()
            .filter(|(_, n)| *n >= MIN_VISIBLE_PIXELS)
            .collect();
        seen.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
        seen
    }

    /// Picks the object labelled `target` and drops it beside the table.
    pub fn pick(&mut self, target: u16) -> PickReport {
        let mut report = PickReport {
            target,
            attempts: 0,
            score: 0.0,
            result: PickResult::Missed,
            stage_seconds: Vec::new(),
            blockers: Vec::new(),
        };
        let outcome = self.try_pick(target, &mut report, 0);
        match outcome {
            Ok(result) => {
                report.result = result;
                self.go(
                    Stage::Idle,
                    format!("pick of {} ended: {:?}", id_of_label(target), report.result),
                );
            }
            Err(e) => {
                report.result = match e {
                    RobotError::Aborted => PickResult::Aborted,
                    _ => PickResult::Fault(e.to_string()),
                };
                self.stopped_by(&e);
            }
        }
        report
    }

    fn timed<T>(
        &mut self,
        stage: Stage,
        report: &mut PickReport,
        f: impl FnOnce(&mut Self) -> Result<T, RobotError>,
    ) -> Result<T, RobotError> {
        let t = Instant::now();
        let out = f(self);
        report
            .stage_seconds
            .push((stage, t.elapsed().as_secs_f64()));
        out
    }

    /// One pick of `target` (a blocker's when `depth` > 0) with its own report.
    fn try_pick(
        &mut self,
        target: u16,
        report: &mut PickReport,
        depth: usize,
    ) -> Result<PickResult, RobotError> {
        let outer = self.target.replace(target);
        let result = self.pick_attempts(target, report, depth);
        self.target = outer;
        result
    }

    fn pick_attempts(
        &mut self,
        target: u16,
        report: &mut PickReport,
        depth: usize,
    ) -> Result<PickResult, RobotError> {
        let mut attempt = 0;
        // The grasps of this pick that failed, and why the next attempt is made.
        let mut failed: Vec<Grasp> = Vec::new();
        let mut again: Option<String> = None;
        while attempt < 2 {
            attempt += 1;
            report.attempts = attempt;
            let this = format!("attempt {attempt} on object {}", id_of_label(target));
            let why = match again.take() {
                Some(r) => format!("{r}; {this}"),
                None => this,
            };
            self.go(Stage::Observe, why);
            let view = self.timed(Stage::Observe, report, |s| s.observe())?;
            self.go(Stage::Plan, "one frame taken");
            let t = Instant::now();
            let planned = self.plan(&view, target, &failed);
            report
                .stage_seconds
                .push((Stage::Plan, t.elapsed().as_secs_f64()));
            let (score, width, pick, grasp) = match planned {
                Planned::Pick(score, width, pick, grasp) => (score, width, pick, grasp),
                Planned::NoGrasp(why) => {
                    self.go(Stage::Idle, why);
                    return Ok(PickResult::NoGrasp);
                }
                Planned::Blocked(blockers) => {
                    self.go(
                        Stage::RankBlockers,
                        format!("every grasp of object {} collides", id_of_label(target)),
                    );
                    let best = blockers.first().filter(|b| b.alpha > 0.0);
                    let Some(b) = best.copied() else {
                        self.go(Stage::Idle, "no object's removal frees a grasp");
                        return Ok(PickResult::NoGrasp);
                    };
                    let ranking: Vec<String> = blockers
                        .iter()
                        .map(|b| format!("{} α {:.3}", id_of_label(b.label), b.alpha))
                        .collect();
                    if depth >= MAX_DEPTH || report.blockers.len() >= MAX_REMOVALS {
                        self.go(
                            Stage::Idle,
                            format!(
                                "blocked by object {} and no removal left",
                                id_of_label(b.label)
                            ),
                        );
                        return Ok(PickResult::NoGrasp);
                    }
                    self.go(
                        Stage::Observe,
                        format!(
                            "removing object {} first (frees {} grasps; ranking {})",
                            id_of_label(b.label),
                            b.freed,
                            ranking.join(", ")
                        ),
                    );
                    let mut sub = PickReport {
                        target: b.label,
                        attempts: 0,
                        score: 0.0,
                        result: PickResult::Missed,
                        stage_seconds: Vec::new(),
                        blockers: Vec::new(),
                    };
                    let removed = self.try_pick(b.label, &mut sub, depth + 1)?;
                    report.stage_seconds.extend(sub.stage_seconds);
                    report.blockers.push((b.label, removed));
                    attempt -= 1; // A removal is not a grasp attempt on the target.
                    continue;
                }
            };
            report.score = score;
            let segments = pick.segments();
            self.go(
                Stage::Approach,
                format!(
                    "grasp score {score:.3}, object {width:.3} m wide between the fingers \
                     opened to {:.3} m",
                    grasp.width
                ),
            );
            self.timed(Stage::Approach, report, |s| {
                s.robot.move_fingers(grasp.width)?;
                s.execute_segments(&segments[..2], pick.start())
            })?;
            self.go(Stage::Grasp, "at the grasp");
            let closed = self.timed(Stage::Grasp, report, |s| s.robot.grasp(width, GRASP_FORCE))?;
            self.go(
                Stage::Lift,
                format!("fingers stopped at {:.3} m", closed.width),
            );
            let (lift, after) = segments[2..].split_at(1);
            self.timed(Stage::Lift, report, |s| {
                s.execute_segments(lift, segments[1].goal())
            })?;
            // Fingers that did not stop at the object's width may still hold it, or nothing:
            // either way the arm goes on along the checked carry and return (opening the hand
            // over the table instead would drop the object onto the clutter), and Verify says.
            let lifted = if closed.grasped == 0 {
                format!("lifted; the fingers did not stop at the object's {width:.3} m")
            } else {
                "lifted".into()
            };
            let back = after.partition_point(|s| s.kind == SegmentKind::Carry);
            let (carry, back) = after.split_at(back);
            self.go(Stage::Place, lifted);
            self.timed(Stage::Place, report, |s| {
                s.execute_segments(carry, lift[0].goal())?;
                s.robot.move_fingers(0.08).map(|_| ())
            })?;
            self.go(Stage::Retreat, "dropped beside the table");
            if let Some(dropped) = carry.last() {
                self.timed(Stage::Retreat, report, |s| {
                    s.execute_segments(back, dropped.goal())
                })?;
            }
            self.go(Stage::Verify, "back to look");
            let after = self.timed(Stage::Verify, report, |s| s.observe())?;
            let left = after.labels.data.iter().filter(|l| **l == target).count();
            let also = no_longer_seen(&view, &after, target);
            if left > 0 && attempt < 2 {
                failed.push(grasp);
                again = Some(format!(
                    "object {} still seen ({left} px){also}",
                    id_of_label(target)
                ));
                continue;
            }
            return Ok(if left == 0 {
                self.go(
                    Stage::Done,
                    format!(
                        "object {} is gone from the table{also}",
                        id_of_label(target)
                    ),
                );
                PickResult::Picked
            } else {
                self.go(
                    Stage::Done,
                    format!(
                        "object {} still seen ({left} px){also}",
                        id_of_label(target)
                    ),
                );
                PickResult::Missed
            });
        }
        Ok(PickResult::Missed)
    }

    /// Records the run from now on into a Rerun file at `path` (see [`Recording`]);
    /// [`Executive::finish_recording`] completes it.
    pub fn record_to(&mut self, path: &Path) -> Result<(), RecordingError> {
        self.recording = Some(Recording::create(path)?);
        Ok(())
    }

    /// Completes the Rerun recording, if one was started: the file it left.
    pub fn finish_recording(&mut self) -> Result<Option<PathBuf>, RecordingError> {
        self.recording.take().map(Recording::finish).transpose()
    }

    /// Writes a picture of each planning from now on into `dir` (created if missing): the
    /// grasps by score with the chosen one, and the blocker ranking when there is one.
    pub fn write_pictures_to(&mut self, dir: PathBuf) -> std::io::Result<()> {
        std::fs::create_dir_all(&dir)?;
        self.pictures = Some(dir);
        Ok(())
    }

    /// The best grasp of `target` the arm reaches with a planned pick motion from the
    /// observation pose; or the objects in the way when every grasp collides.
    fn plan(&mut self, view: &CameraView, target: u16, failed: &[Grasp]) -> Planned {
        let observation = Observation {
            depth: &view.depth,
            labels: &view.labels,
            intrinsics: &view.intrinsics,
            camera: view.camera,
        };
        let plan = match plan_grasps(
            &observation,
            target,
            self.method,
            &self.arms.gripper,
            &self.config,
            &self.models,
        ) {
            Ok(p) => p,
            Err(e) => return Planned::NoGrasp(format!("no grasps planned: {e}")),
        };
        let mut plan = plan;
        plan.ranked.retain(|s| {
            failed
                .iter()
                .all(|f| f.distance(&s.grasp) >= RETRY_DISTANCE)
        });
        let planned = self.choose(&plan, target);
        let chosen = match &planned {
            Planned::Pick(_, _, _, g) => Some(g),
            _ => None,
        };
        if let Some(r) = self.recording.as_mut() {
            let at = self.started.elapsed().as_secs_f64();
            let tcp = self.arms.gripper.tcp_depth;
            r.planning(at, &plan.clouds.cloud, target, &plan.ranked, chosen, tcp);
        }
        if let Some(dir) = &self.pictures {
            self.plans += 1;
            let name = format!("plan-{:03}-object-{}", self.plans, id_of_label(target));
            let cloud = &plan.clouds.cloud;
            let tcp = self.arms.gripper.tcp_depth;
            let mut written = write_grasps(
                &dir.join(format!("{name}-grasps.png")),
                cloud,
                target,
                &plan.ranked,
                chosen,
                tcp,
            );
            if let Planned::Blocked(blockers) = &planned {
                written = written.and(write_blockers(
                    &dir.join(format!("{name}-blockers.png")),
                    cloud,
                    target,
                    blockers,
                ));
            }
            if let Err(e) = written {
                eprintln!("warning: planning picture not written: {e}");
            }
        }
        planned
    }

    /// The best candidate of `plan` the arm reaches without running into the scene, or why
    /// there is none.
    fn choose(&self, plan: &GraspPlan, target: u16) -> Planned {
        let arm = ArmPlanning {
            ik: &self.arms.ik,
            arm: &self.arms.arm,
            limits: &self.arms.limits,
            sampling: &self.arms.sampling,
            start: self.observe_q,
            quality: &self.config.quality,
            drop: self.drop,
        };
        match first_pick(plan, target, &arm) {
            Candidate::Found(score, width, motion, grasp) => {
                return Planned::Pick(score, width, motion, grasp);
            }
            Candidate::NoScene(e) => {
                return Planned::NoGrasp(format!("no scene for the path check: {e}"));
            }
            Candidate::Colliding(refused) => {
                // The path check is the collision judgement the executive acts on: the
                // objects whose removal lets refused motions through are the blockers.
                let why = refused_summary(&refused);
                return match path_blockers(plan, target, &refused, &arm) {
                    Ok(blockers) if blockers.first().is_some_and(|b| b.alpha > 0.0) => {
                        Planned::Blocked(blockers)
                    }
                    Ok(_) => Planned::NoGrasp(why),
                    Err(e) => Planned::NoGrasp(format!("{why}; blockers not ranked: {e}")),
                };
            }
            Candidate::Unreachable => {}
        }
        // Good grasps exist, and the clutter is what rules each of them out: of the grasps
        // whose collision was scored, not those the evaluator already dropped.
        let floor = MIN_SCORE.max(self.config.collision_scored_from(self.method));
        let mut good = plan.ranked.iter().filter(|s| s.quality >= floor);
        if good.clone().next().is_some() && good.all(|s| s.collision >= COLLIDES) {
            let net = self.models.collision_net.as_ref();
            return match rank_blockers(plan, target, &self.arms.gripper, &self.config, net) {
                Ok(blockers) => Planned::Blocked(blockers),
                Err(e) => Planned::NoGrasp(format!("blockers not ranked: {e}")),
            };
        }
        Planned::NoGrasp(format!(
            "none of {} grasps is collision-free and reachable",
            plan.ranked.len()
        ))
    }

    fn execute_segments(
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
