//! `clutch motion plan`: a joint motion between two configurations, or the pre-grasp,
//! approach and lift to a grasp pose, with its timing and the limits it respects.

use std::path::Path;

use clap::{Args, Subcommand};
use kinematics::franka_rules::{CONTROL_PERIOD, StreamChecker};
use kinematics::pose::pose_from_xyz_quat;
use kinematics::{DOF, FRANKA_LIMITS, IkConfig, IkSolver, JointVector, SafetyScale};
use planner::motion::pick::{PickRequest, plan_pick};
use planner::motion::{
    JointTrajectory, LineSampling, Motion, MotionLimits, Segment, SegmentKind, SegmentPath,
};
use serde::Serialize;

use super::common::CliError;
use super::output::joints_line;

#[derive(Debug, Subcommand)]
pub enum MotionCommand {
    /// Plan a motion and print its duration, the limits used and the peaks reached.
    #[command(allow_negative_numbers = true)]
    Plan(PlanArgs),
}

#[derive(Debug, Args)]
pub struct PlanArgs {
    /// Start configuration q1 … q7 (rad), at rest.
    #[arg(long, required = true, num_args = 1.., value_name = "Q")]
    from: Vec<f64>,
    /// Goal configuration q1 … q7 (rad).
    #[arg(long, num_args = 1.., value_name = "Q", required_unless_present = "to_pose", conflicts_with = "to_pose")]
    to: Option<Vec<f64>>,
    /// Grasp-frame pose x y z qx qy qz qw: plan pre-grasp, approach and lift to it.
    #[arg(long, num_args = 1.., value_name = "X Y Z QX QY QZ QW")]
    to_pose: Option<Vec<f64>>,
    /// Approach length along the gripper's +z (m).
    #[arg(long, default_value_t = 0.10)]
    approach: f64,
    /// Lift height along world +z (m).
    #[arg(long, default_value_t = 0.10)]
    lift: f64,
    /// Fraction of Franka's velocity limits.
    #[arg(long, default_value_t = SafetyScale::default().velocity)]
    velocity_scale: f64,
    /// Fraction of Franka's acceleration limits.
    #[arg(long, default_value_t = SafetyScale::default().acceleration)]
    acceleration_scale: f64,
    /// Fraction of Franka's jerk limits.
    #[arg(long, default_value_t = SafetyScale::default().jerk)]
    jerk_scale: f64,
    /// TCP speed on straight segments (m/s).
    #[arg(long, default_value_t = 0.1)]
    cartesian_speed: f64,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

impl MotionCommand {
    /// True when JSON output was asked for.
    pub fn json(&self) -> bool {
        match self {
            MotionCommand::Plan(a) => a.json,
        }
    }
}

#[derive(Serialize)]
struct LimitsOut {
    velocity_scale: f64,
    acceleration_scale: f64,
    jerk_scale: f64,
    velocity: JointVector,
    acceleration: JointVector,
    jerk: JointVector,
    cartesian_speed: f64,
}

#[derive(Serialize)]
struct PeaksOut {
    velocity: JointVector,
    acceleration: JointVector,
    jerk: JointVector,
}

#[derive(Serialize)]
struct SegmentOut {
    kind: &'static str,
    start: f64,
    duration: f64,
}

#[derive(Serialize)]
struct PlanOut {
    duration: f64,
    cycles: u64,
    start: JointVector,
    goal: JointVector,
    segments: Vec<SegmentOut>,
    limits: LimitsOut,
    peak: PeaksOut,
    franka_check: String,
}

/// Peak |velocity|, |acceleration| and |jerk| per joint by finite differences of the 1 kHz
/// stream, as the robot sees them.
fn peaks(motion: &Motion) -> PeaksOut {
    let mut p = PeaksOut {
        velocity: [0.0; DOF],
        acceleration: [0.0; DOF],
        jerk: [0.0; DOF],
    };
    let (mut q0, mut v0, mut a0) = (*motion.start(), [0.0; DOF], [0.0; DOF]);
    for sp in motion.stream().skip(1) {
        for j in 0..DOF {
            let v = (sp.q[j] - q0[j]) / CONTROL_PERIOD;
            let a = (v - v0[j]) / CONTROL_PERIOD;
            let jerk = (a - a0[j]) / CONTROL_PERIOD;
            p.velocity[j] = p.velocity[j].max(v.abs());
            p.acceleration[j] = p.acceleration[j].max(a.abs());
            p.jerk[j] = p.jerk[j].max(jerk.abs());
            v0[j] = v;
            a0[j] = a;
        }
        q0 = sp.q;
    }
    p
}

/// Runs a `clutch motion` subcommand.
pub fn run(urdf: Option<&Path>, command: &MotionCommand) -> Result<(), CliError> {
    let MotionCommand::Plan(args) = command;
    let scale = SafetyScale {
        velocity: args.velocity_scale,
        acceleration: args.acceleration_scale,
        jerk: args.jerk_scale,
        ..SafetyScale::default()
    };
    let limits = MotionLimits::new(scale, args.cartesian_speed)?;
    let from = limits.joint.check_configuration(&args.from)?;
    let motion = match (&args.to, &args.to_pose) {
        (Some(to), _) => {
            let to = limits.joint.check_configuration(to)?;
            let mut m = Motion::new(from);
            m.push(Segment {
                kind: SegmentKind::Transit,
                opening: 0.08,
                path: SegmentPath::Joint(JointTrajectory::plan(&from, &to, &limits)?),
            })?;
            m
        }
        (None, Some(pose)) => {
            let grasp = pose_from_xyz_quat(pose)?;
            let model = super::common::load_model(urdf)?;
            let ik = IkSolver::new(model, limits.joint, IkConfig::default())?;
            let mut request = PickRequest::new(from, grasp);
            request.approach_distance = args.approach;
            request.lift_height = args.lift;
            plan_pick(&ik, &limits, &LineSampling::default(), &request)?.motion
        }
        (None, None) => unreachable!("clap requires --to or --to-pose"),
    };
    let stream: Vec<JointVector> = motion.stream().map(|s| s.q).collect();
    let franka_check = match StreamChecker::check_stream(FRANKA_LIMITS, from, &stream) {
        Ok(n) => format!("passed ({n} cycles)"),
        Err(v) => v.to_string(),
    };
    let out = PlanOut {
        duration: motion.duration(),
        cycles: motion.cycles(),
        start: from,
        goal: *motion.goal(),
        segments: motion
            .segments()
            .iter()
            .zip(motion.segment_starts())
            .map(|(s, &start)| SegmentOut {
                kind: s.kind.name(),
                start,
                duration: s.duration(),
            })
            .collect(),
        limits: LimitsOut {
            velocity_scale: scale.velocity,
            acceleration_scale: scale.acceleration,
            jerk_scale: scale.jerk,
            velocity: limits.joint.dq_max,
            acceleration: limits.joint.ddq_max,
            jerk: limits.joint.dddq_max,
            cartesian_speed: limits.cartesian_speed,
        },
        peak: peaks(&motion),
        franka_check,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "duration {:.3} s ({} cycles at 1 kHz)",
        out.duration, out.cycles
    );
    for s in &out.segments {
        println!(
            "  {:<8} from {:7.3} s for {:6.3} s",
            s.kind, s.start, s.duration
        );
    }
    println!("goal            {}", joints_line(&out.goal));
    println!(
        "limits (scale v {} a {} j {})",
        scale.velocity, scale.acceleration, scale.jerk
    );
    let rows = [
        ("velocity", &out.limits.velocity, &out.peak.velocity),
        (
            "acceleration",
            &out.limits.acceleration,
            &out.peak.acceleration,
        ),
        ("jerk", &out.limits.jerk, &out.peak.jerk),
    ];
    for (name, limit, peak) in rows {
        println!("  {name:<12} limit {}", joints_line(limit));
        println!("  {:<12} peak  {}", "", joints_line(peak));
    }
    println!("Franka's rules: {}", out.franka_check);
    Ok(())
}
