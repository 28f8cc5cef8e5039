//! `clutch kin fk` and `clutch kin ik`.

use clap::Subcommand;
use kinematics::pose::pose_from_xyz_quat;
use kinematics::{IkConfig, IkMethod, IkSolver, Link, Q7Choice};
use serde::Serialize;

use super::common::CliError;
use super::output::{PoseOut, joints_line};

/// The ready pose, the default IK seed.
const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

#[derive(Debug, Subcommand)]
pub enum KinCommand {
    /// Forward kinematics: grasp-frame, hand, TCP and wrist-camera poses for seven joint values.
    #[command(allow_negative_numbers = true)]
    Fk {
        /// Joint values q1 … q7 (rad).
        #[arg(required = true, num_args = 1..)]
        q: Vec<f64>,
        /// Gripper opening (m, both fingers together) for the finger poses.
        #[arg(long, default_value_t = 0.08)]
        opening: f64,
        /// Also print the pose of every link.
        #[arg(long)]
        links: bool,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Inverse kinematics for a grasp-frame pose: every solution, nearest to the seed first.
    #[command(allow_negative_numbers = true)]
    Ik {
        /// Grasp-frame pose: x y z qx qy qz qw (m; unit quaternion).
        #[arg(long, required = true, num_args = 1.., value_name = "X Y Z QX QY QZ QW")]
        pose: Vec<f64>,
        /// Seed configuration q1 … q7 (default: the ready pose).
        #[arg(long, num_args = 1.., value_name = "Q")]
        seed: Option<Vec<f64>>,
        /// Fix q7 at this value instead of sweeping it.
        #[arg(long, conflicts_with = "q7_samples")]
        q7: Option<f64>,
        /// Number of q7 values swept over its range.
        #[arg(long, default_value_t = 24)]
        q7_samples: usize,
        /// Print at most this many solutions.
        #[arg(long, default_value_t = 8)]
        max: usize,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

impl KinCommand {
    /// True when JSON output was asked for.
    pub fn json(&self) -> bool {
        match self {
            KinCommand::Fk { json, .. } | KinCommand::Ik { json, .. } => *json,
        }
    }
}

#[derive(Serialize)]
struct FkOut {
    q: Vec<f64>,
    opening: f64,
    grasp: PoseOut,
    hand: PoseOut,
    tcp: PoseOut,
    camera: PoseOut,
    #[serde(skip_serializing_if = "Option::is_none")]
    links: Option<Vec<LinkOut>>,
}

#[derive(Serialize)]
struct LinkOut {
    name: &'static str,
    pose: PoseOut,
}

#[derive(Serialize)]
struct IkOut {
    pose: PoseOut,
    seed: Vec<f64>,
    q7: String,
    count: usize,
    solutions: Vec<SolutionOut>,
}

#[derive(Serialize)]
struct SolutionOut {
    q: Vec<f64>,
    position_error: f64,
    rotation_error: f64,
    distance_to_seed: f64,
    method: &'static str,
}

/// Runs a `clutch kin` subcommand.
pub fn run(setup: &super::common::Setup<'_>, command: &KinCommand) -> Result<(), CliError> {
    let model = setup.model()?;
    match command {
        KinCommand::Fk {
            q,
            opening,
            links,
            json,
        } => {
            let poses = model.checked_link_poses(q, *opening)?;
            let out = FkOut {
                q: q.clone(),
                opening: *opening,
                grasp: (&poses.grasp()).into(),
                hand: poses.get(Link::Hand).into(),
                tcp: poses.get(Link::GraspTarget).into(),
                camera: (&setup.cell.mount().camera_pose(poses.get(Link::Hand))).into(),
                links: links.then(|| {
                    Link::ALL
                        .iter()
                        .map(|&l| LinkOut {
                            name: l.urdf_name(),
                            pose: poses.get(l).into(),
                        })
                        .collect()
                }),
            };
            if *json {
                println!("{}", serde_json::to_string_pretty(&out)?);
            } else {
                println!(
                    "frame              x         y         z |       qx       qy       qz       qw"
                );
                println!("grasp      {}", out.grasp.line());
                println!("panda_hand {}", out.hand.line());
                println!("tcp        {}", out.tcp.line());
                println!("camera     {}", out.camera.line());
                for l in out.links.iter().flatten() {
                    println!("{:<18} {}", l.name, l.pose.line());
                }
            }
        }
        KinCommand::Ik {
            pose,
            seed,
            q7,
            q7_samples,
            max,
            json,
        } => {
            let target = pose_from_xyz_quat(pose)?;
            let seed = seed.clone().unwrap_or_else(|| READY.to_vec());
            let choice = match q7 {
                Some(v) => Q7Choice::Fixed(*v),
                None => Q7Choice::Sweep {
                    samples: *q7_samples,
                },
            };
            let config = IkConfig {
                q7: choice,
                polish: true,
                ..IkConfig::default()
            };
            let limits = model.limits;
            let solver = IkSolver::new(model, limits, config)?;
            let solutions = solver.solve(&target, &seed)?;
            let out = IkOut {
                pose: (&target).into(),
                seed,
                q7: match choice {
                    Q7Choice::Fixed(v) => format!("fixed {v}"),
                    Q7Choice::Sweep { samples } => format!("swept over {samples} values"),
                    Q7Choice::NearSeed { step } => {
                        format!("searched from the seed in steps of {step}")
                    }
                },
                count: solutions.len(),
                solutions: solutions
                    .iter()
                    .take(*max)
                    .map(|s| SolutionOut {
                        q: s.q.to_vec(),
                        position_error: s.position_error,
                        rotation_error: s.rotation_error,
                        distance_to_seed: s.distance_to_seed,
                        method: match s.method {
                            IkMethod::Analytic => "analytic",
                            IkMethod::Numerical => "numerical",
                        },
                    })
                    .collect(),
            };
            if *json {
                println!("{}", serde_json::to_string_pretty(&out)?);
            } else {
                println!(
                    "{} solutions (q7 {}), nearest to the seed first; showing {}:",
                    out.count,
                    out.q7,
                    out.solutions.len()
                );
                println!(
                    "      q1       q2       q3       q4       q5       q6       q7 | dist  method"
                );
                for s in &out.solutions {
                    println!(
                        "{} | {:5.3} {}",
                        joints_line(&s.q),
                        s.distance_to_seed,
                        s.method
                    );
                }
            }
        }
    }
    Ok(())
}
