//! Metropolis–Hastings refinement of sampled grasps: each grasp is a chain; a proposal moves
//! it by a uniform translation (±`translation` per axis) and a rotation about the point
//! between the fingertips (uniform ±`rotation` per axis); it is accepted with probability
//! P(g')/max(P(g), `floor`), all chains scored in one batch per iteration.

use kinematics::gripper::Grasp;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::Result;
use crate::threads::{dealt, in_shares};

/// Refinement settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refinement {
    /// Iterations.
    pub iterations: usize,
    /// Largest translation step per axis (m).
    pub translation: f64,
    /// Largest rotation step per axis (rad).
    pub rotation: f64,
    /// Floor of the current probability in the acceptance ratio.
    pub floor: f64,
    /// Depth of the rotation centre along the approach (m): between the fingertips.
    pub pivot: f64,
    /// Seed of the proposals and acceptances.
    pub seed: u64,
}

impl Default for Refinement {
    fn default() -> Self {
        Refinement {
            iterations: 20,
            translation: 0.02,
            rotation: 0.1,
            floor: 1e-4,
            pivot: 0.1,
            seed: 0,
        }
    }
}

/// `g` moved by `dt` (world) and turned by `dr` (grasp frame) about its pivot.
fn moved(g: &Grasp, dt: Vector3<f64>, dr: UnitQuaternion<f64>, pivot: f64) -> Grasp {
    let p = Translation3::new(0.0, 0.0, pivot);
    let turn = Isometry3::from_parts(p, UnitQuaternion::identity())
        * Isometry3::from_parts(Translation3::identity(), dr)
        * Isometry3::from_parts(p.inverse(), UnitQuaternion::identity());
    Grasp {
        pose: Translation3::from(dt) * g.pose * turn,
        ..*g
    }
}

/// One iteration's random draws for one chain: the proposal's step (translation per axis,
/// then the rotation's three angles) and the uniform its acceptance is decided by.
#[derive(Debug, Clone, Copy)]
struct Draw {
    step: [f64; 6],
    accept: f64,
}

/// What a group of chains ended with.
type Chains = (Vec<Grasp>, Vec<f64>, usize);

impl Refinement {
    /// Every iteration's draws for `chains` chains, in the order one generator gives them:
    /// per iteration the proposals' steps, chain after chain, then the acceptances. The draws
    /// do not depend on the scores, so the chains can run apart and end as they would together.
    fn draws(&self, chains: usize) -> Vec<Vec<Draw>> {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        (0..self.iterations)
            .map(|_| {
                let mut it: Vec<Draw> = (0..chains)
                    .map(|_| {
                        let mut u = |s: f64| rng.random_range(-s..=s);
                        let (t, r) = (self.translation, self.rotation);
                        Draw {
                            step: [u(t), u(t), u(t), u(r), u(r), u(r)],
                            accept: 0.0,
                        }
                    })
                    .collect();
                for d in &mut it {
                    d.accept = rng.random::<f64>();
                }
                it
            })
            .collect()
    }

    /// The chains `first..first + grasps.len()` of `draws`, run to the end.
    fn run_chains(
        &self,
        grasps: &[Grasp],
        initial: &[f64],
        draws: &[Vec<Draw>],
        first: usize,
        score: &(impl Fn(&[Grasp]) -> Result<Vec<f64>> + Sync),
    ) -> Result<Chains> {
        let mut current = grasps.to_vec();
        let mut p = initial.to_vec();
        let mut accepted = 0;
        for it in draws {
            let it = &it[first..first + grasps.len()];
            let proposals: Vec<Grasp> = current
                .iter()
                .zip(it)
                .map(|(g, d)| {
                    let [x, y, z, roll, pitch, yaw] = d.step;
                    let dr = UnitQuaternion::from_euler_angles(roll, pitch, yaw);
                    moved(g, Vector3::new(x, y, z), dr, self.pivot)
                })
                .collect();
            let q = score(&proposals)?;
            for (i, d) in it.iter().enumerate() {
                if d.accept <= q[i] / p[i].max(self.floor) {
                    current[i] = proposals[i];
                    p[i] = q[i];
                    accepted += 1;
                }
            }
        }
        Ok((current, p, accepted))
    }

    /// Refines `grasps` under `score` (a batch of grasps → probabilities); returns the chains'
    /// final grasps and their probabilities, and how many proposals were accepted. The chains
    /// are split into `threads` groups run side by side, each scoring its own batches; the
    /// result is the same for any number of threads.
    pub fn run(
        &self,
        grasps: &[Grasp],
        initial: &[f64],
        threads: usize,
        score: impl Fn(&[Grasp]) -> Result<Vec<f64>> + Sync,
    ) -> Result<(Vec<Grasp>, Vec<f64>, usize)> {
        if initial.len() != grasps.len() {
            return Err(crate::error::PlannerError::InvalidInput {
                what: "refinement".into(),
                reason: format!(
                    "{} grasps with {} initial probabilities",
                    grasps.len(),
                    initial.len()
                ),
            });
        }
        // The chains dealt out in turn (chain i to group i mod threads), so that each group
        // holds as many of each sampler's proposals (which pass the gate at different rates)
        // and the groups' work is even; each chain keeps its own draws.
        let dealt = dealt(grasps.len(), threads);
        let draws: Vec<Vec<Draw>> = self
            .draws(grasps.len())
            .iter()
            .map(|d| dealt.iter().map(|&i| d[i]).collect())
            .collect();
        let start: Vec<Grasp> = dealt.iter().map(|&i| grasps[i]).collect();
        let start_p: Vec<f64> = dealt.iter().map(|&i| initial[i]).collect();
        let groups = in_shares(&start, threads, 1, "refinement", |first, g| {
            self.run_chains(g, &start_p[first..first + g.len()], &draws, first, &score)
        })?;
        let (mut current, mut p, mut accepted) = (grasps.to_vec(), initial.to_vec(), 0);
        let mut at = 0;
        for (g, q, a) in groups {
            let n = g.len();
            for (k, (g, q)) in g.into_iter().zip(q).enumerate() {
                current[dealt[at + k]] = g;
                p[dealt[at + k]] = q;
            }
            at += n;
            accepted += a;
        }
        Ok((current, p, accepted))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chains_climb_towards_what_the_score_likes() {
        // A score that peaks where the fingertips meet at the origin; the chains start 3.6 to
        // 6.5 cm from it.
        let score = |gs: &[Grasp]| -> Result<Vec<f64>> {
            Ok(gs
                .iter()
                .map(|g| (-(g.tcp(0.1).coords.norm() / 0.02).powi(2)).exp())
                .collect())
        };
        let start: Vec<Grasp> = (0..50)
            .map(|i| Grasp {
                pose: Isometry3::translation(0.03 + 0.001 * i as f64, -0.02, -0.1),
                width: 0.08,
            })
            .collect();
        let before = score(&start).unwrap();
        let mh = Refinement {
            iterations: 40,
            seed: 3,
            ..Refinement::default()
        };
        let (after, p, accepted) = mh.run(&start, &before, 1, score).unwrap();
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        assert!(accepted > 0);
        assert!(
            mean(&p) > 2.0 * mean(&before),
            "{} vs {}",
            mean(&p),
            mean(&before)
        );
        assert_eq!(score(&after).unwrap(), p);
        // Chains run apart on three threads end exactly where they end together.
        let split = mh.run(&start, &before, 3, score).unwrap();
        assert_eq!(
            (split.0.as_slice(), split.1.as_slice(), split.2),
            (after.as_slice(), p.as_slice(), accepted)
        );
        // Rotations turn about the pivot: a pure turn leaves the fingertip point in place.
        let g = moved(
            &start[0],
            Vector3::zeros(),
            UnitQuaternion::from_euler_angles(0.3, 0.2, 0.1),
            0.1,
        );
        assert!((g.tcp(0.1) - start[0].tcp(0.1)).norm() < 1e-12);
    }
}
