//! `clutch eval`: compare grasp planners on held-out scenes; JSON, CSV and a chart.

use std::path::PathBuf;

use clap::Args;
use planner::grasp::pipeline::{LearnedConfig, Method};
use serde::Serialize;
use sim::scene::write_atomically;

use super::common::{CliError, Setup};
use super::progress::Progress;
use lab::eval::metrics::{
    Choice, ChoiceShares, CurvePoint, OutcomeCounts, TargetResult, Unchosen, auc,
    best_coverage_succeeding, best_success_covering, by_shape, by_split, choice_shares, curve,
    first_pick, outcomes, ranking_auroc, unchosen,
};
use lab::eval::{EvalConfig, chart, evaluate};
use sim::objects::Family;

/// `clutch eval` arguments.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Number of held-out scenes.
    #[arg(long, default_value_t = 100)]
    scenes: usize,
    /// Objects per scene.
    #[arg(long, default_value_t = 6)]
    objects: usize,
    /// Families the scenes' objects are drawn from, comma-separated: names, `training`,
    /// `held-out` or `all`.
    #[arg(long, default_value = "all")]
    families: String,
    #[command(flatten)]
    layout: super::common::LayoutArgs,
    /// Comma-separated methods: cascaded, voxel, surface-normal, single-stage,
    /// instance-agnostic, geometric, geometric-target, geometric-free.
    #[arg(long, default_value = "cascaded,geometric")]
    methods: String,
    /// Offset of the scene seeds within the held-out range.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Antipodal contact pairs per object for the ground truth.
    #[arg(long, default_value_t = 12)]
    truth_pairs: usize,
    /// The learned methods drop grasps whose evaluator probability is below this (default:
    /// the planner's).
    #[arg(long)]
    quality_threshold: Option<f64>,
    /// The learned methods class grasps whose collision probability reaches this as
    /// colliding (default: the planner's).
    #[arg(long)]
    collision_threshold: Option<f64>,
    /// Most rounds of sampling the learned methods run on a target few of whose grasps
    /// their evaluator keeps (default: the planner's; 1 for one round only).
    #[arg(long)]
    sampling_rounds: Option<usize>,
    /// The method whose operating point (success and coverage at the lowest threshold) the
    /// others' curves are matched against, when it is among --methods.
    #[arg(long, default_value = "geometric")]
    reference: String,
    /// Try in physics only each target's first choice, not every scored grasp: the pick
    /// column and how the chosen grasps ended, in about a tenth of the time once the objects'
    /// ground truth is cached; success, coverage, AUC and the ranking's ROC area are not
    /// measured (`-`, null in results.json) and no curves.csv or chart.png is written.
    #[arg(long)]
    first_choice_only: bool,
    /// Output folder for results.json, curves.csv and chart.png.
    #[arg(long, default_value = "eval")]
    out: PathBuf,
}

#[derive(Serialize)]
struct MethodOut {
    method: &'static str,
    ground_truth_positives: usize,
    #[serde(flatten)]
    summary: Summary,
    auc: Option<f64>,
    /// How the trials of the grasps counted in `success` ended.
    outcomes: Option<OutcomeCounts>,
    /// The summary per target shape.
    by_shape: Vec<ShapeOut>,
    /// The summary on the families trained on and on those held out.
    by_split: Vec<ShapeOut>,
    /// The curve's best points against the reference method's operating point.
    #[serde(skip_serializing_if = "Option::is_none")]
    matched: Option<Matched>,
    curve: Vec<CurvePoint>,
}

/// A method's best operating points at the reference method's coverage and success: the
/// paper compares planners by their curves, and one curve's lowest threshold against
/// another's compares different coverages.
#[derive(Serialize)]
struct Matched {
    /// The method matched against.
    reference: &'static str,
    /// The highest success of a threshold that covers at least as much as the reference.
    at_its_coverage: Option<CurvePoint>,
    /// The widest coverage of a threshold that succeeds at least as often as the reference.
    at_its_success: Option<CurvePoint>,
}

/// Thresholds of the success–coverage curve; success is read at the lowest.
const STEPS: usize = 20;

/// The numbers of a set of targets, for a method or one shape of it.
#[derive(Serialize)]
struct Summary {
    targets: usize,
    /// The grasps scored and tried in physics (None: only the first choices were tried).
    proposals_scored: Option<usize>,
    success: Option<f64>,
    coverage: Option<f64>,
    /// Share of the targets whose chosen grasp (the executive's choice) succeeds, failed
    /// where none is chosen.
    first_pick: f64,
    /// How the chosen grasps' trials ended, as shares of the targets (`blocked`: the open
    /// hand into another object or the table).
    chosen: ChoiceShares,
    /// Share of the targets with no chosen grasp.
    none_chosen: f64,
    /// Why none was chosen, each reason's share of the targets.
    unchosen: Unchosen,
    /// How well the method's scores rank its own proposals (ROC area; null when they all
    /// succeed or all fail).
    ranking_auroc: Option<f64>,
}

impl Summary {
    /// The summary of `targets`, success and coverage read at the lowest threshold of `curve`
    /// (None where only the first choices were tried).
    fn of(targets: &[TargetResult], curve: Option<&[CurvePoint]>) -> Summary {
        Summary {
            targets: targets.len(),
            proposals_scored: curve.map(|_| targets.iter().map(|t| t.proposals.len()).sum()),
            success: curve.map(|c| c[0].success),
            coverage: curve.map(|c| c[0].coverage),
            first_pick: first_pick(targets),
            chosen: choice_shares(targets),
            none_chosen: targets
                .iter()
                .filter(|t| !matches!(t.choice, Choice::Tried(_)))
                .count() as f64
                / targets.len().max(1) as f64,
            unchosen: unchosen(targets),
            ranking_auroc: ranking_auroc(targets),
        }
    }
}

/// One method's summary on the targets of one shape (or one side of the family split).
#[derive(Serialize)]
struct ShapeOut {
    shape: &'static str,
    #[serde(flatten)]
    summary: Summary,
    auc: Option<f64>,
}

/// The success–coverage curve of `targets`, where every scored grasp was tried.
fn measured_curve(targets: &[TargetResult], every_grasp: bool) -> Option<Vec<CurvePoint>> {
    every_grasp.then(|| curve(targets, STEPS))
}

/// The summaries of groups of targets.
fn groups(groups: &[(&'static str, Vec<TargetResult>)], every_grasp: bool) -> Vec<ShapeOut> {
    groups
        .iter()
        .map(|(shape, group)| {
            let c = measured_curve(group, every_grasp);
            ShapeOut {
                shape,
                summary: Summary::of(group, c.as_deref()),
                auc: c.as_deref().map(auc),
            }
        })
        .collect()
}

#[derive(Serialize)]
struct EvalOut {
    scenes: usize,
    objects_per_scene: usize,
    families: Vec<&'static str>,
    held_out_families: Vec<&'static str>,
    layout: &'static str,
    seed: u64,
    quality_threshold: f64,
    collision_threshold: f64,
    sampling_rounds: usize,
    /// Whether every scored grasp was tried in physics, or only the first choices.
    every_grasp: bool,
    methods: Vec<MethodOut>,
}

/// Runs `clutch eval`.
pub fn run(setup: &Setup<'_>, args: &EvalArgs) -> Result<(), CliError> {
    let methods = args
        .methods
        .split(',')
        .map(|m| Method::from_name(m.trim()))
        .collect::<Result<Vec<_>, _>>()?;
    let reference = Method::from_name(&args.reference)?.name();
    if args.scenes == 0 || args.objects == 0 || args.objects > 20 {
        return Err(format!(
            "--scenes {} must be ≥ 1 and --objects {} in 1–20",
            args.scenes, args.objects
        )
        .into());
    }
    let mut learned = LearnedConfig::default();
    for (flag, value, threshold) in [
        (
            "--quality-threshold",
            args.quality_threshold,
            &mut learned.quality_threshold,
        ),
        (
            "--collision-threshold",
            args.collision_threshold,
            &mut learned.collision_threshold,
        ),
    ] {
        if let Some(v) = value {
            if !(v > 0.0 && v <= 1.0) {
                return Err(format!("{flag} {v} must be in (0, 1]").into());
            }
            *threshold = v;
        }
    }
    match args.sampling_rounds {
        Some(0) => return Err("--sampling-rounds 0 must be ≥ 1".into()),
        Some(rounds) => learned.rounds = rounds,
        None => {}
    }
    let families = Family::parse_list(&args.families).map_err(|e| format!("--families: {e}"))?;
    let model = setup.model()?;
    let config = EvalConfig {
        scenes: args.scenes,
        objects: args.objects,
        families: families.clone(),
        layout: args.layout.layout(),
        methods,
        seed: args.seed,
        truth_pairs: args.truth_pairs,
        learned,
        cell: setup.cell.clone(),
        every_grasp: !args.first_choice_only,
    };
    let every = config.every_grasp;
    let mut bar = Progress::new("scenes");
    let results = evaluate(&config, &model, |d, t| bar.update(d, t))?;
    let mut methods: Vec<MethodOut> = results
        .iter()
        .map(|(m, targets)| {
            let c = measured_curve(targets, every);
            MethodOut {
                method: m.name(),
                ground_truth_positives: targets.iter().map(|t| t.ground_truth.len()).sum(),
                summary: Summary::of(targets, c.as_deref()),
                auc: c.as_deref().map(auc),
                outcomes: c.as_deref().map(|c| outcomes(targets, c[0].threshold)),
                by_shape: groups(&by_shape(targets), every),
                by_split: groups(&by_split(targets), every),
                matched: None,
                curve: c.unwrap_or_default(),
            }
        })
        .collect();
    if let Some((Some(success), Some(coverage))) = methods
        .iter()
        .find(|m| m.method == reference)
        .map(|r| (r.summary.success, r.summary.coverage))
    {
        for m in methods.iter_mut().filter(|m| m.method != reference) {
            m.matched = Some(Matched {
                reference,
                at_its_coverage: best_success_covering(&m.curve, coverage),
                at_its_success: best_coverage_succeeding(&m.curve, success),
            });
        }
    }
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let out = EvalOut {
        scenes: args.scenes,
        objects_per_scene: args.objects,
        families: families.iter().map(|f| f.name()).collect(),
        held_out_families: families
            .iter()
            .filter(|f| f.is_held_out())
            .map(|f| f.name())
            .collect(),
        layout: args.layout.layout().name(),
        seed: args.seed,
        quality_threshold: learned.quality_threshold,
        collision_threshold: learned.collision_threshold,
        sampling_rounds: learned.rounds,
        every_grasp: every,
        methods,
    };
    write_atomically(
        &args.out.join("results.json"),
        serde_json::to_string_pretty(&out)?.as_bytes(),
    )?;
    if every {
        write_curves(&args.out, args.scenes, &out.methods)?;
    }
    println!(
        "{:<18} {:>7} {:>8} {:>9} {:>6} {:>6} {:>5} {:>5}   trials: {:>5} {:>5} {:>5} {:>5} {:>5}",
        "method",
        "targets",
        "success",
        "coverage",
        "AUC",
        "GT+",
        "pick",
        "rank",
        "ok",
        "hits",
        "block",
        "miss",
        "drop"
    );
    for m in &out.methods {
        let o = m.outcomes.as_ref();
        let count = |n: fn(&OutcomeCounts) -> usize| o.map_or("-".into(), |o| n(o).to_string());
        println!(
            "{:<18} {:>7} {:>8} {:>9} {:>6} {:>6} {:>5.3} {:>5}           {:>5} {:>5} {:>5} {:>5} {:>5}",
            m.method,
            m.summary.targets,
            num(m.summary.success),
            num(m.summary.coverage),
            num(m.auc),
            m.ground_truth_positives,
            m.summary.first_pick,
            rank(m.summary.ranking_auroc),
            count(|o| o.success),
            count(|o| o.colliding),
            count(|o| o.blocked),
            count(|o| o.missed),
            count(|o| o.dropped)
        );
    }
    for (what, rows) in [
        (
            "split",
            out.methods
                .iter()
                .map(|m| (m.method, &m.by_split))
                .collect::<Vec<_>>(),
        ),
        (
            "shape",
            out.methods
                .iter()
                .map(|m| (m.method, &m.by_shape))
                .collect(),
        ),
    ] {
        println!(
            "\n{:<18} {:<12} {:>7} {:>9} {:>8} {:>9} {:>6} {:>5} {:>7} {:>6} {:>5}",
            "method",
            what,
            "targets",
            "proposals",
            "success",
            "coverage",
            "AUC",
            "pick",
            "blocked",
            "none",
            "rank"
        );
        for (method, groups) in rows {
            for s in groups {
                println!(
                    "{:<18} {:<12} {:>7} {:>9} {:>8} {:>9} {:>6} {:>5.3} {:>7.3} {:>6.3} {:>5}",
                    method,
                    s.shape,
                    s.summary.targets,
                    s.summary
                        .proposals_scored
                        .map_or("-".into(), |n| n.to_string()),
                    num(s.summary.success),
                    num(s.summary.coverage),
                    num(s.auc),
                    s.summary.first_pick,
                    s.summary.chosen.blocked,
                    s.summary.none_chosen,
                    rank(s.summary.ranking_auroc)
                );
            }
        }
    }
    println!(
        "\nhow the chosen grasps ended, and why none was chosen (shares of the targets)\n{:<18} {:<12} {:>6} {:>5} {:>5} {:>5} {:>5}   none: {:>8} {:>11} {:>9}",
        "method",
        "split",
        "ok",
        "hits",
        "block",
        "miss",
        "drop",
        "no grasp",
        "unreachable",
        "colliding"
    );
    for m in &out.methods {
        for s in &m.by_split {
            let (c, u) = (&s.summary.chosen, &s.summary.unchosen);
            println!(
                "{:<18} {:<12} {:>6.3} {:>5.3} {:>5.3} {:>5.3} {:>5.3}         {:>8.3} {:>11.3} {:>9.3}",
                m.method,
                s.shape,
                c.success,
                c.colliding,
                c.blocked,
                c.missed,
                c.dropped,
                u.no_grasp,
                u.unreachable,
                u.colliding
            );
        }
    }
    if let Some((Some(success), Some(coverage))) = out
        .methods
        .iter()
        .find(|m| m.method == reference)
        .map(|r| (r.summary.success, r.summary.coverage))
    {
        println!(
            "\nagainst {reference}'s operating point (success {success:.3}, coverage {coverage:.3}):\n{:<18} {:>40}   {:>40}",
            "method", "best success at its coverage", "best coverage at its success"
        );
        let show = |p: Option<CurvePoint>, first: fn(&CurvePoint) -> (f64, f64), other: &str| {
            p.map_or("-".to_string(), |p| {
                let (a, b) = first(&p);
                format!("{a:.3} ({other} {b:.3}, threshold {:.2})", p.threshold)
            })
        };
        for m in out
            .methods
            .iter()
            .filter_map(|m| Some((m, m.matched.as_ref()?)))
        {
            println!(
                "{:<18} {:>40}   {:>40}",
                m.0.method,
                show(m.1.at_its_coverage, |p| (p.success, p.coverage), "coverage"),
                show(m.1.at_its_success, |p| (p.coverage, p.success), "success")
            );
        }
    }
    println!(
        "wrote {}/results.json{}",
        args.out.display(),
        if every { ", curves.csv, chart.png" } else { "" }
    );
    Ok(())
}

/// Writes every method's success–coverage curve into `out`: curves.csv and chart.png.
fn write_curves(
    out: &std::path::Path,
    scenes: usize,
    methods: &[MethodOut],
) -> Result<(), CliError> {
    let mut csv = String::from("method,threshold,success,coverage,selected\n");
    for m in methods {
        for p in &m.curve {
            csv.push_str(&format!(
                "{},{:.4},{:.6},{:.6},{}\n",
                m.method, p.threshold, p.success, p.coverage, p.selected
            ));
        }
    }
    write_atomically(&out.join("curves.csv"), csv.as_bytes())?;
    let curves: Vec<(String, f64, Vec<CurvePoint>)> = methods
        .iter()
        .map(|m| (m.method.to_string(), m.auc.unwrap_or(0.0), m.curve.clone()))
        .collect();
    let (w, h, px) = chart::draw(&format!("SUCCESS VS COVERAGE, {scenes} SCENES"), &curves);
    write_atomically(
        &out.join("chart.png"),
        &kinematics::camera_images::png_rgb8(w, h, &px),
    )?;
    Ok(())
}

/// A share for the tables, `-` where it was not measured.
fn num(v: Option<f64>) -> String {
    v.map_or("-".to_string(), |v| format!("{v:.3}"))
}

/// A ranking AUROC for the table, `-` where it is undefined.
fn rank(auroc: Option<f64>) -> String {
    auroc.map_or("-".to_string(), |a| format!("{a:.2}"))
}
