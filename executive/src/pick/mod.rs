//! The pick sequence as an explicit state machine, open loop as in the paper: for each pick
//! the arm goes to the observation pose, takes one frame, plans, then executes the whole pick
//! on kinematics alone — Observe → Plan → Approach → Grasp → Lift → Place → Retreat →
//! Verify. Every transition is logged with its reason. A pick whose object is still on the
//! table at Verify (the fingers closed on nothing, or it slipped) is tried once more from a
//! new observation, without the grasp that failed (the paper's two-attempt protocol).

mod choice;
mod execution;
mod planned;
pub(crate) mod report;

use planned::Planned;
pub use report::{MotionCount, PickReport, PickResult, Stage, Transition};

use std::path::{Path, PathBuf};
use std::time::Instant;

use kinematics::camera::Intrinsics;
use kinematics::camera::LabelImage;
use kinematics::cell::{Cell, HandCell};
use kinematics::gripper::Grasp;
use kinematics::{JointVector, PandaModel};
use perception::masks::{MaskConfig, MaskMaker, has_no_masks};
use planner::grasp::blockers::rank_blockers;
use planner::grasp::learned::{Models, default_models_dir};
use planner::grasp::pipeline::{GraspPlan, GraspPlanConfig, Method, Observation, plan_grasps};
use planner::motion::{JointTrajectory, Motion, Segment, SegmentKind, SegmentPath};

use crate::operator::messages::id_of_label;
use crate::pick_motion::{
    ArmModels, Candidate, MIN_SCORE, deeper_blockers, first_pick, path_blockers, refused_summary,
};
use crate::plan_pictures::{write_blockers, write_grasps};
use crate::recording::{Recording, RecordingError};
use crate::robot::{CameraView, Robot, RobotError};
use hw::messages::{FRAME_HEIGHT, FRAME_WIDTH};

/// A grasp within this of one that failed earlier in the same pick is not tried again (m,
/// the control points' mean distance; the paper's coverage radius).
const RETRY_DISTANCE: f64 = 0.02;
/// A grasp whose collision score reaches this runs into the clutter.
const COLLIDES: f64 = 0.5;
/// Fewest pixels of an object that count it as visible.
const MIN_VISIBLE_PIXELS: usize = 150;
/// Most blocking objects removed for one target.
const MAX_REMOVALS: usize = 2;
/// How deep removals nest: a blocker's pick removes nothing itself (as in the paper, one
/// level), so that two objects blocking each other cannot recurse.
const MAX_DEPTH: usize = 1;

/// The `tracing` target of the transition log: one `info` event per transition, with its
/// time since the executive started (`at_s`), the stages (`from`, `to`) and the target's id
/// (`object`), inside a `pick` span per pick.
pub const TRANSITIONS: &str = "clutch::transition";

/// What sees every transition.
type Watcher = Box<dyn FnMut(&Transition)>;

/// The executive's pick sequence around a robot.
pub struct Executive {
    robot: Robot,
    /// IK, collision models, motion limits and sampling, as `clutch plan` and `clutch eval`
    /// plan with them.
    arms: ArmModels,
    observe_q: JointVector,
    /// The wrist camera's intrinsics (the frames' own focal lengths and centre win).
    camera: Intrinsics,
    /// How the hand grasps.
    hand: HandCell,
    method: Method,
    models: Models,
    config: GraspPlanConfig,
    stage: Stage,
    /// Transitions so far, and when the last one was (s since the executive started): a
    /// count, not a list, so that an executive serving orders for days does not grow.
    transitions: usize,
    last_transition_at: f64,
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

impl Executive {
    /// The executive for `cell`, planning grasps with `method`.
    pub fn new(
        robot: Robot,
        model: PandaModel,
        cell: &Cell,
        method: Method,
    ) -> Result<Self, Box<dyn std::error::Error>> {
        let camera = cell.intrinsics();
        let frame = (FRAME_WIDTH as u32, FRAME_HEIGHT as u32);
        if (camera.width, camera.height) != frame {
            return Err(format!(
                "the cell's camera is {}×{}; the adapter's frames are {}×{} (camera.width, camera.height)",
                camera.width, camera.height, frame.0, frame.1
            )
            .into());
        }
        let arms = ArmModels::new(&model, cell)?;
        let observe_q = cell.observation_joints(&arms.ik)?;
        // The drop zone must be reachable from where the arm looks.
        arms.ik
            .solve_nearest(&arms.drop, &observe_q)
            .map_err(|e| format!("the cell's drop zone (drop.position, drop.yaw): {e}"))?;
        let models = Method::load_models(&[method], &default_models_dir())?;
        Ok(Self {
            robot,
            arms,
            observe_q,
            camera,
            hand: cell.hand,
            method,
            models,
            config: GraspPlanConfig::default(),
            stage: Stage::Idle,
            transitions: 0,
            last_transition_at: 0.0,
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

    /// How many transitions there have been (each is logged as it happens).
    pub fn transitions(&self) -> usize {
        self.transitions
    }

    /// When the last transition was (s since the executive started; 0 before the first).
    pub fn last_transition_at(&self) -> f64 {
        self.last_transition_at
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
        tracing::info!(
            target: TRANSITIONS,
            at_s = t.at,
            from = ?t.from,
            to = ?t.to,
            object = t.target.map(id_of_label),
            "{:?} → {:?}: {}",
            t.from,
            t.to,
            t.reason
        );
        if let Some(w) = self.watcher.as_mut() {
            w(&t);
        }
        if let Some(r) = self.recording.as_mut() {
            r.transition(&t);
        }
        self.stage = to;
        self.transitions += 1;
        self.last_transition_at = t.at;
    }

    /// Goes to the observation pose and takes one frame; a robot error on the way brings the
    /// executive to Fault, stopping the robot.
    pub fn look(&mut self) -> Result<CameraView, RobotError> {
        self.observe().inspect_err(|e| self.stopped_by(e))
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
        let mut view = self.robot.observe(&self.camera)?;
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
        let _span = tracing::info_span!("pick", object = id_of_label(target)).entered();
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
                Planned::Blocked(blockers, why, weak) => {
                    self.go(Stage::RankBlockers, why);
                    let best = blockers.first().filter(|b| b.alpha > 0.0);
                    let Some(b) = best.copied() else {
                        self.go(Stage::Idle, "no object's removal frees a grasp");
                        return Ok(PickResult::NoGrasp);
                    };
                    if depth >= MAX_DEPTH || report.blockers.len() >= MAX_REMOVALS {
                        let blocked = format!(
                            "blocked by object {} and no removal left",
                            id_of_label(b.label)
                        );
                        // A weak grasp beats none: the pinch is tried as it is.
                        let Some(weak) = weak else {
                            self.go(Stage::Idle, blocked);
                            return Ok(PickResult::NoGrasp);
                        };
                        tracing::info!("{blocked}: the pinch of the target is tried as it is");
                        weak
                    } else {
                        let ranking: Vec<String> = blockers
                            .iter()
                            .map(|b| format!("{} α {:.3}", id_of_label(b.label), b.alpha))
                            .collect();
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
            let closed = self.timed(Stage::Grasp, report, |s| s.robot.grasp(width, &s.hand))?;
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
}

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
