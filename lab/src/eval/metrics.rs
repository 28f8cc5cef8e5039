//! Success–coverage curves and their area, as the paper measures grasp planners.
//!
//! For a score threshold t, the selected grasps are those scoring ≥ t. Success is the share
//! of them that lift the target in physics without touching anything else; coverage is the
//! share of the target's ground-truth collision-free positives that have a selected grasp
//! within 2 cm (translation). Sweeping t traces the curve; its area is the AUC.

use nalgebra::Point3;
use serde::Serialize;
use sim::grasps::physics::TrialOutcome;

/// One evaluated proposal: its score, its outcome, and where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluated {
    /// The planner's score.
    pub score: f64,
    /// What the physics trial of it gave.
    pub outcome: TrialOutcome,
    /// Grasp-frame origin (world).
    pub position: Point3<f64>,
}

/// One target's proposals and ground truth.
#[derive(Debug, Clone, Default)]
pub struct TargetResult {
    /// Every proposal with a positive score.
    pub proposals: Vec<Evaluated>,
    /// Origins of the ground-truth collision-free positives.
    pub ground_truth: Vec<Point3<f64>>,
    /// The target's shape kind (`box`, `mug`, …).
    pub shape: &'static str,
    /// True when the target's family is held out of training.
    pub held_out: bool,
    /// What came of the grasp the executive chooses ([`executive::pick_motion::first_pick`]: the
    /// best-scoring grasp with a clear pick motion).
    pub choice: Choice,
}

/// What came of the executive's choice for one target.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Choice {
    /// A grasp was chosen; its trial in the scene ended so.
    Tried(TrialOutcome),
    /// No grasp scored high enough to be tried (or the planner proposed none).
    #[default]
    NoGrasp,
    /// Grasps scored, and none has a pick motion (IK, joint limits).
    Unreachable,
    /// Every reachable grasp's pick motion meets the observed scene.
    Colliding,
}

/// Why no grasp was chosen, as shares of the targets.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Unchosen {
    /// No grasp scored high enough to be tried.
    pub no_grasp: f64,
    /// Grasps scored, none reachable.
    pub unreachable: f64,
    /// Every reachable grasp's motion meets the observed scene.
    pub colliding: f64,
}

/// Why `targets` had no grasp chosen, each reason's share of them.
pub fn unchosen(targets: &[TargetResult]) -> Unchosen {
    let share = |c: Choice| {
        let n = targets.iter().filter(|t| t.choice == c).count();
        n as f64 / targets.len().max(1) as f64
    };
    Unchosen {
        no_grasp: share(Choice::NoGrasp),
        unreachable: share(Choice::Unreachable),
        colliding: share(Choice::Colliding),
    }
}

/// A point of the curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CurvePoint {
    /// Score threshold.
    pub threshold: f64,
    /// Success rate of the grasps at or above it.
    pub success: f64,
    /// Coverage of the ground truth by them.
    pub coverage: f64,
    /// Grasps selected.
    pub selected: usize,
}

/// Coverage radius (m).
pub const COVERAGE_RADIUS: f64 = 0.02;

/// The pooled curve over `targets` at `steps` thresholds evenly in (0, 1].
pub fn curve(targets: &[TargetResult], steps: usize) -> Vec<CurvePoint> {
    let total_truth: usize = targets.iter().map(|t| t.ground_truth.len()).sum();
    (0..steps)
        .map(|k| {
            let threshold = (k as f64 + 1.0) / steps as f64 - 1e-9;
            let (mut selected, mut successes, mut covered) = (0usize, 0usize, 0usize);
            for t in targets {
                let chosen: Vec<&Evaluated> = t
                    .proposals
                    .iter()
                    .filter(|p| p.score >= threshold)
                    .collect();
                selected += chosen.len();
                successes += chosen
                    .iter()
                    .filter(|p| p.outcome == TrialOutcome::Success)
                    .count();
                covered += t
                    .ground_truth
                    .iter()
                    .filter(|g| {
                        chosen
                            .iter()
                            .any(|p| (p.position - *g).norm() <= COVERAGE_RADIUS)
                    })
                    .count();
            }
            CurvePoint {
                threshold: threshold.max(0.0),
                success: if selected > 0 {
                    successes as f64 / selected as f64
                } else {
                    0.0
                },
                coverage: if total_truth > 0 {
                    covered as f64 / total_truth as f64
                } else {
                    0.0
                },
                selected,
            }
        })
        .collect()
}

/// The point of `points` with the highest success among those covering at least `coverage`:
/// the method's best operating point at another's coverage (None when it never covers as
/// much).
pub fn best_success_covering(points: &[CurvePoint], coverage: f64) -> Option<CurvePoint> {
    best_where(points, |p| p.coverage >= coverage, |p| p.success)
}

/// The point of `points` with the highest coverage among those succeeding at least as often
/// as `success`: the method's widest operating point at another's success (None when it
/// never succeeds as often).
pub fn best_coverage_succeeding(points: &[CurvePoint], success: f64) -> Option<CurvePoint> {
    best_where(points, |p| p.success >= success, |p| p.coverage)
}

/// The point of `points` that selects something, passes `keep` and has the largest `value`
/// (the lowest threshold among equals).
fn best_where(
    points: &[CurvePoint],
    keep: impl Fn(&CurvePoint) -> bool,
    value: impl Fn(&CurvePoint) -> f64,
) -> Option<CurvePoint> {
    points
        .iter()
        .filter(|p| p.selected > 0 && keep(p))
        .copied()
        .reduce(|best, p| if value(&p) > value(&best) { p } else { best })
}

/// How the trials of the grasps scoring at or above a threshold ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct OutcomeCounts {
    /// Lifted the target without touching anything else.
    pub success: usize,
    /// The open hand intersected the target.
    pub colliding: usize,
    /// The open hand intersected the table or another object.
    pub blocked: usize,
    /// The fingers closed on nothing.
    pub missed: usize,
    /// The target slipped out.
    pub dropped: usize,
}

/// The outcomes of every proposal of `targets` scoring at least `threshold`.
pub fn outcomes(targets: &[TargetResult], threshold: f64) -> OutcomeCounts {
    let mut n = OutcomeCounts::default();
    for p in targets
        .iter()
        .flat_map(|t| &t.proposals)
        .filter(|p| p.score >= threshold)
    {
        *match p.outcome {
            TrialOutcome::Success => &mut n.success,
            TrialOutcome::Colliding => &mut n.colliding,
            TrialOutcome::Blocked => &mut n.blocked,
            TrialOutcome::Missed => &mut n.missed,
            TrialOutcome::Dropped => &mut n.dropped,
        } += 1;
    }
    n
}

/// The share of `targets` whose chosen grasp succeeds: what the robot picks at the first
/// try. A target without a chosen grasp counts as a failure.
pub fn first_pick(targets: &[TargetResult]) -> f64 {
    choice_share(targets, TrialOutcome::Success)
}

/// The share of `targets` whose chosen grasp's trial ended in `outcome`.
pub fn choice_share(targets: &[TargetResult], outcome: TrialOutcome) -> f64 {
    if targets.is_empty() {
        return 0.0;
    }
    let n = targets
        .iter()
        .filter(|t| t.choice == Choice::Tried(outcome))
        .count();
    n as f64 / targets.len() as f64
}

/// How the chosen grasps' trials ended, each outcome's share of the targets (the rest had
/// no grasp chosen).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct ChoiceShares {
    /// Lifted the target without touching anything else.
    pub success: f64,
    /// The open hand intersected the target.
    pub colliding: f64,
    /// The open hand intersected the table or another object.
    pub blocked: f64,
    /// The fingers closed on nothing.
    pub missed: f64,
    /// The target slipped out.
    pub dropped: f64,
}

/// Each trial outcome's share of `targets` among their chosen grasps.
pub fn choice_shares(targets: &[TargetResult]) -> ChoiceShares {
    ChoiceShares {
        success: choice_share(targets, TrialOutcome::Success),
        colliding: choice_share(targets, TrialOutcome::Colliding),
        blocked: choice_share(targets, TrialOutcome::Blocked),
        missed: choice_share(targets, TrialOutcome::Missed),
        dropped: choice_share(targets, TrialOutcome::Dropped),
    }
}

/// `targets` split into the families trained on and those held out (a split without
/// targets left out).
pub fn by_split(targets: &[TargetResult]) -> Vec<(&'static str, Vec<TargetResult>)> {
    let (held, seen): (Vec<TargetResult>, Vec<TargetResult>) =
        targets.iter().cloned().partition(|t| t.held_out);
    [("in-family", seen), ("held-out", held)]
        .into_iter()
        .filter(|(_, g)| !g.is_empty())
        .collect()
}

/// How well a planner's scores rank its own proposals: the chance that a successful proposal
/// of `targets` (pooled) scores above a failed one, ties counting half (the ROC curve's
/// area). `None` when the proposals are all successes or all failures.
pub fn ranking_auroc(targets: &[TargetResult]) -> Option<f64> {
    let mut scored: Vec<(f64, bool)> = targets
        .iter()
        .flat_map(|t| &t.proposals)
        .map(|p| (p.score, p.outcome == TrialOutcome::Success))
        .collect();
    let positives = scored.iter().filter(|s| s.1).count();
    let negatives = scored.len() - positives;
    if positives == 0 || negatives == 0 {
        return None;
    }
    scored.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Mann–Whitney: the positives' mean rank, ties given their run's mean rank.
    let mut rank_sum = 0.0;
    let mut i = 0;
    while i < scored.len() {
        let j = i + scored[i..]
            .iter()
            .take_while(|s| s.0 == scored[i].0)
            .count();
        let mean_rank = (i + j + 1) as f64 / 2.0;
        rank_sum += mean_rank * scored[i..j].iter().filter(|s| s.1).count() as f64;
        i = j;
    }
    let (p, n) = (positives as f64, negatives as f64);
    Some((rank_sum - p * (p + 1.0) / 2.0) / (p * n))
}

/// `targets` grouped by shape kind, the kinds in alphabetical order.
pub fn by_shape(targets: &[TargetResult]) -> Vec<(&'static str, Vec<TargetResult>)> {
    let mut groups = std::collections::BTreeMap::<&'static str, Vec<TargetResult>>::new();
    for t in targets {
        groups.entry(t.shape).or_default().push(t.clone());
    }
    groups.into_iter().collect()
}

/// The curve as (coverage, success) pairs sorted by coverage, thresholds that select
/// nothing left out.
pub fn traced(points: &[CurvePoint]) -> Vec<(f64, f64)> {
    let mut pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.selected > 0)
        .map(|p| (p.coverage, p.success))
        .collect();
    pts.sort_by(|a, b| a.0.total_cmp(&b.0));
    pts
}

/// Area under success over coverage (trapezoids along [`traced`], the curve held flat to
/// zero coverage).
pub fn auc(points: &[CurvePoint]) -> f64 {
    let pts = traced(points);
    let mut area = 0.0;
    let mut prev = match pts.first() {
        Some(&(c, s)) => {
            area += c * s;
            (c, s)
        }
        None => return 0.0,
    };
    for &(c, s) in &pts[1..] {
        area += (c - prev.0) * 0.5 * (s + prev.1);
        prev = (c, s);
    }
    area
}

#[cfg(test)]
mod tests;
