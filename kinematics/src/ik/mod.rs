//! Inverse kinematics for a grasp-frame pose: the closed form with q7 as the free parameter
//! (chosen, swept, or searched outward from the seed), every solution inside the position
//! limits ranked by distance to a seed configuration, polished and backed up by damped
//! least squares.

pub mod analytic;
pub mod refine;

use nalgebra::Isometry3;

use crate::error::{KinematicsError, Result};
use crate::frames;
use crate::limits::{DOF, JointLimits, JointVector};
use crate::model::PandaModel;
use crate::pose::pose_error;
use analytic::{AnalyticSolutions, PandaDims};
use refine::{RefineConfig, refine};

/// How the solver picks values of the free parameter q7.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Q7Choice {
    /// Exactly this value of q7.
    Fixed(f64),
    /// `samples` values evenly spread over q7's range, plus the seed's q7.
    Sweep {
        /// Number of evenly spread values.
        samples: usize,
    },
    /// The seed's q7, then outward in steps of `step` until some value gives a solution.
    NearSeed {
        /// Step between tried values (rad).
        step: f64,
    },
}

/// Settings of the IK solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkConfig {
    /// How q7 is chosen.
    pub q7: Q7Choice,
    /// Largest position error of an accepted solution (m).
    pub position_tolerance: f64,
    /// Largest rotation error of an accepted solution (rad).
    pub rotation_tolerance: f64,
    /// Polish each closed-form solution with a few damped-least-squares steps.
    pub polish: bool,
    /// Numerical starts tried when the closed form finds nothing (beyond seed and centre).
    pub fallback_starts: usize,
    /// The damped-least-squares settings.
    pub refine: RefineConfig,
}

impl Default for IkConfig {
    fn default() -> Self {
        Self {
            q7: Q7Choice::Sweep { samples: 24 },
            position_tolerance: 1e-5,
            rotation_tolerance: 1e-4,
            polish: false,
            fallback_starts: 8,
            refine: RefineConfig::default(),
        }
    }
}

/// How a solution was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IkMethod {
    /// The closed form (possibly polished).
    Analytic,
    /// Damped least squares from a start configuration.
    Numerical,
}

/// One IK solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolution {
    /// Joint configuration, inside the position limits.
    pub q: JointVector,
    /// Position error of the grasp frame (m).
    pub position_error: f64,
    /// Rotation error of the grasp frame (rad).
    pub rotation_error: f64,
    /// Euclidean joint-space distance to the seed (rad).
    pub distance_to_seed: f64,
    /// How it was found.
    pub method: IkMethod,
}

/// The Panda IK solver for grasp-frame poses.
#[derive(Debug, Clone)]
pub struct IkSolver {
    model: PandaModel,
    dims: PandaDims,
    limits: JointLimits,
    flange_from_grasp_inv: Isometry3<f64>,
    config: IkConfig,
}

impl IkSolver {
    /// A solver for `model` within `limits` (normally `model.limits`, possibly scaled).
    pub fn new(model: PandaModel, limits: JointLimits, config: IkConfig) -> Result<Self> {
        let dims = PandaDims::from_model(&model)?;
        let flange_from_grasp = model.hand * frames::grasp_in_hand();
        Ok(Self {
            flange_from_grasp_inv: flange_from_grasp.inverse(),
            model,
            dims,
            limits,
            config,
        })
    }

    /// The solver's settings.
    pub fn config(&self) -> &IkConfig {
        &self.config
    }

    /// The model the solver works on.
    pub fn model(&self) -> &PandaModel {
        &self.model
    }

    /// The joint limits solutions must respect.
    pub fn limits(&self) -> &JointLimits {
        &self.limits
    }

    /// The flange pose that puts the grasp frame at `grasp`.
    pub fn flange_for_grasp(&self, grasp: &Isometry3<f64>) -> Isometry3<f64> {
        grasp * self.flange_from_grasp_inv
    }

    /// Closed-form solutions for one q7, unchecked input, no allocation.
    pub fn solve_q7(&self, grasp: &Isometry3<f64>, q7: f64, q1_hint: f64) -> AnalyticSolutions {
        let flange = self.flange_for_grasp(grasp);
        analytic::solve_flange(&self.model, &self.dims, &self.limits, &flange, q7, q1_hint)
    }

    /// Every solution for a grasp-frame pose, nearest to `seed` first.
    ///
    /// The pose must be finite and `seed` a configuration inside the limits; a pose no
    /// configuration inside the limits reaches is [`KinematicsError::Unreachable`].
    pub fn solve(&self, grasp: &Isometry3<f64>, seed: &[f64]) -> Result<Vec<IkSolution>> {
        let seed = self.limits.check_configuration(seed)?;
        check_pose_finite(grasp)?;
        let flange = self.flange_for_grasp(grasp);
        let o7 = flange.translation.vector
            - self.dims.d_flange * (flange.rotation * nalgebra::Vector3::z());
        let wrist_reach = (o7 - self.dims.shoulder()).norm() - self.dims.a7;
        let max_reach = self.dims.max_shoulder_to_wrist();
        if wrist_reach > max_reach {
            return Err(KinematicsError::Unreachable {
                reason: format!(
                    "the wrist would be {wrist_reach:.3} m from the shoulder; the arm reaches {max_reach:.3} m"
                ),
            });
        }

        let mut found = Vec::new();
        let mut tried_q7 = 0;
        let push_all = |sols: &AnalyticSolutions, found: &mut Vec<IkSolution>| {
            for q in sols.as_slice() {
                found.push(self.finish(grasp, &seed, *q, IkMethod::Analytic));
            }
        };
        let (lo, hi) = (self.limits.q_min[DOF - 1], self.limits.q_max[DOF - 1]);
        match self.config.q7 {
            Q7Choice::Fixed(q7) => {
                if !q7.is_finite() {
                    return Err(KinematicsError::NonFinite {
                        what: "q7".into(),
                        value: q7,
                    });
                }
                if !(lo..=hi).contains(&q7) {
                    return Err(KinematicsError::OutsideLimits {
                        joint: DOF,
                        value: q7,
                        min: lo,
                        max: hi,
                    });
                }
                tried_q7 = 1;
                push_all(&self.solve_q7(grasp, q7, seed[0]), &mut found);
            }
            Q7Choice::Sweep { samples } => {
                let samples = samples.max(2);
                for i in 0..=samples {
                    let q7 = if i == samples {
                        seed[DOF - 1]
                    } else {
                        lo + (hi - lo) * i as f64 / (samples - 1) as f64
                    };
                    tried_q7 += 1;
                    push_all(&self.solve_q7(grasp, q7, seed[0]), &mut found);
                }
            }
            Q7Choice::NearSeed { step } => {
                if !(step.is_finite() && step > 0.0) {
                    return Err(KinematicsError::InvalidParameter {
                        what: "q7 search step".into(),
                        reason: format!("{step} must be a positive number of radians"),
                    });
                }
                let mut k = 0usize;
                loop {
                    let offsets: &[f64] = if k == 0 { &[0.0] } else { &[1.0, -1.0] };
                    let mut in_range = false;
                    for sign in offsets {
                        let q7 = seed[DOF - 1] + sign * step * k as f64;
                        if (lo..=hi).contains(&q7) {
                            in_range = true;
                            tried_q7 += 1;
                            push_all(&self.solve_q7(grasp, q7, seed[0]), &mut found);
                        }
                    }
                    if !found.is_empty() || !in_range {
                        break;
                    }
                    k += 1;
                }
            }
        }

        // The numerical fallback moves q7, so it does not apply to a chosen q7.
        let numerical_starts = match self.config.q7 {
            Q7Choice::Fixed(_) => 0,
            _ => self.config.fallback_starts + 2,
        };
        if found.is_empty() && numerical_starts > 0 {
            found = self.numerical_fallback(grasp, &seed);
        }
        if found.is_empty() {
            let tried = match self.config.q7 {
                Q7Choice::Fixed(q7) => {
                    format!("closed form at the chosen q7 = {q7}; sweeping q7 may find one")
                }
                _ => format!(
                    "closed form at {tried_q7} values of q7, damped least squares from {numerical_starts} starts"
                ),
            };
            return Err(KinematicsError::Unreachable {
                reason: format!(
                    "no configuration inside the joint limits reaches the pose ({tried})"
                ),
            });
        }
        found.sort_by(|a, b| a.distance_to_seed.total_cmp(&b.distance_to_seed));
        Ok(found)
    }

    /// The best (nearest to the seed) solution.
    pub fn solve_nearest(&self, grasp: &Isometry3<f64>, seed: &[f64]) -> Result<IkSolution> {
        self.solve(grasp, seed).map(|s| s[0])
    }

    fn finish(
        &self,
        grasp: &Isometry3<f64>,
        seed: &JointVector,
        q: JointVector,
        method: IkMethod,
    ) -> IkSolution {
        let q = if self.config.polish {
            refine(&self.model, &self.limits, &self.config.refine, grasp, &q).q
        } else {
            q
        };
        let (position_error, rotation_error) = pose_error(&self.model.grasp_pose(&q), grasp);
        IkSolution {
            q,
            position_error,
            rotation_error,
            distance_to_seed: distance(&q, seed),
            method,
        }
    }

    /// Damped least squares from the seed, the middle of the range, and a fixed set of
    /// pseudo-random starts; keeps the distinct starts that converge.
    fn numerical_fallback(&self, grasp: &Isometry3<f64>, seed: &JointVector) -> Vec<IkSolution> {
        let mut starts = vec![*seed, self.limits.center()];
        let mut rng = SplitMix64(0x5eed_1c0de);
        for _ in 0..self.config.fallback_starts {
            starts.push(std::array::from_fn(|j| {
                let u = rng.next_unit();
                self.limits.q_min[j] + u * (self.limits.q_max[j] - self.limits.q_min[j])
            }));
        }
        let mut out: Vec<IkSolution> = Vec::new();
        for start in starts {
            let r = refine(
                &self.model,
                &self.limits,
                &self.config.refine,
                grasp,
                &start,
            );
            if r.position_error <= self.config.position_tolerance
                && r.rotation_error <= self.config.rotation_tolerance
                && out.iter().all(|s| distance(&s.q, &r.q) > 1e-3)
            {
                out.push(IkSolution {
                    q: r.q,
                    position_error: r.position_error,
                    rotation_error: r.rotation_error,
                    distance_to_seed: distance(&r.q, seed),
                    method: IkMethod::Numerical,
                });
            }
        }
        out
    }
}

/// Euclidean distance between two configurations (rad).
pub fn distance(a: &JointVector, b: &JointVector) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

fn check_pose_finite(pose: &Isometry3<f64>) -> Result<()> {
    let t = pose.translation.vector;
    let r = pose.rotation.coords;
    for (name, v) in ["x", "y", "z"]
        .iter()
        .zip(t.iter())
        .chain(["qx", "qy", "qz", "qw"].iter().zip(r.iter()))
    {
        if !v.is_finite() {
            return Err(KinematicsError::NonFinite {
                what: format!("pose {name}"),
                value: *v,
            });
        }
    }
    Ok(())
}

/// A tiny deterministic generator for the fallback's start configurations.
struct SplitMix64(u64);

impl SplitMix64 {
    fn next_unit(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}
