//! A depth-noise model of a stereo depth camera: Gaussian noise growing with the square of
//! the range, dropouts at depth edges, and a few random dropouts.

use kinematics::camera::DepthImage;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Noise parameters; σ(z) = `sigma_base` + `sigma_quadratic` · z².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthNoise {
    /// Range-independent standard deviation (m).
    pub sigma_base: f64,
    /// Standard deviation per square metre of range (1/m).
    pub sigma_quadratic: f64,
    /// A depth step larger than this to a 4-neighbour marks an edge pixel (m).
    pub edge_step: f64,
    /// Probability that an edge pixel returns nothing.
    pub edge_dropout: f64,
    /// Probability that any pixel returns nothing.
    pub random_dropout: f64,
}

impl Default for DepthNoise {
    /// About 1 mm at 0.6 m and 2 mm at 1 m, like a D415 at short range.
    fn default() -> Self {
        Self {
            sigma_base: 0.0005,
            sigma_quadratic: 0.0015,
            edge_step: 0.01,
            edge_dropout: 0.5,
            random_dropout: 0.002,
        }
    }
}

impl DepthNoise {
    /// Applies the noise to `depth` in place, deterministically for `seed`.
    pub fn apply(&self, depth: &mut DepthImage, seed: u64) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (w, h) = (depth.width as usize, depth.height as usize);
        let clean = depth.data.clone();
        for v in 0..h {
            for u in 0..w {
                let i = v * w + u;
                let z = clean[i];
                if z <= 0.0 {
                    continue;
                }
                let edge = [(1i64, 0i64), (-1, 0), (0, 1), (0, -1)]
                    .iter()
                    .any(|(du, dv)| {
                        let (nu, nv) = (u as i64 + du, v as i64 + dv);
                        if nu < 0 || nv < 0 || nu >= w as i64 || nv >= h as i64 {
                            return false;
                        }
                        let n = clean[nv as usize * w + nu as usize];
                        n <= 0.0 || (n - z).abs() as f64 > self.edge_step
                    });
                let drop = if edge {
                    self.edge_dropout
                } else {
                    self.random_dropout
                };
                if rng.random_bool(drop.clamp(0.0, 1.0)) {
                    depth.data[i] = 0.0;
                    continue;
                }
                let sigma = self.sigma_base + self.sigma_quadratic * (z as f64) * (z as f64);
                depth.data[i] = (z as f64 + sigma * gaussian(&mut rng)).max(0.0) as f32;
            }
        }
    }
}

/// A standard normal sample (Box–Muller).
pub fn gaussian(rng: &mut impl Rng) -> f64 {
    let u1: f64 = rng.random_range(f64::EPSILON..1.0);
    let u2: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
