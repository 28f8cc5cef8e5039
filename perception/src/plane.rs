//! The table plane by RANSAC, and removal of what lies under it.

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::cloud::LabeledCloud;
use crate::error::{PerceptionError, Result};

/// A plane n·p = d with unit normal n pointing up (n·z > 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit normal.
    pub normal: Vector3<f32>,
    /// Offset: n·p = d on the plane.
    pub d: f32,
}

impl Plane {
    /// Signed height of `p` above the plane (m).
    pub fn height(&self, p: &Point3<f32>) -> f32 {
        self.normal.dot(&p.coords) - self.d
    }

    /// `p` moved along the normal onto the plane.
    pub fn project(&self, p: &Point3<f32>) -> Point3<f32> {
        p - self.normal * self.height(p)
    }
}

/// RANSAC settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RansacConfig {
    /// Hypotheses tried.
    pub iterations: usize,
    /// Inlier distance (m).
    pub threshold: f32,
    /// Smallest cosine between the plane normal and world z.
    pub min_up: f32,
    /// Seed of the sampling.
    pub seed: u64,
}

impl Default for RansacConfig {
    fn default() -> Self {
        Self {
            iterations: 200,
            threshold: 0.005,
            min_up: 0.9,
            seed: 0,
        }
    }
}

/// Fits the dominant near-horizontal plane: RANSAC on a subsample, then a least-squares
/// refit on all inliers.
pub fn fit_table_plane(points: &[Point3<f32>], config: &RansacConfig) -> Result<Plane> {
    if points.len() < 3 {
        return Err(PerceptionError::NoTable {
            reason: format!("{} points are too few", points.len()),
        });
    }
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    // Score hypotheses on at most 4096 points.
    let step = (points.len() / 4096).max(1);
    let sample: Vec<Point3<f32>> = points.iter().step_by(step).copied().collect();
    let columns = Columns::of(&sample);
    let mut best: Option<(usize, Plane)> = None;
    for _ in 0..config.iterations {
        let [a, b, c] = [0; 3].map(|_| sample[rng.random_range(0..sample.len())]);
        let n = (b - a).cross(&(c - a));
        let len = n.norm();
        if len < 1e-9 {
            continue;
        }
        let mut n = n / len;
        if n.z < 0.0 {
            n = -n;
        }
        if n.z < config.min_up {
            continue;
        }
        let plane = Plane {
            normal: n,
            d: n.dot(&a.coords),
        };
        let count = columns.within(&plane, config.threshold);
        if best.is_none_or(|(c, _)| count > c) {
            best = Some((count, plane));
        }
    }
    let Some((_, plane)) = best else {
        return Err(PerceptionError::NoTable {
            reason: "no horizontal plane among the points".into(),
        });
    };
    refit(points, &plane, config.threshold)
}

/// Points as three columns of coordinates, for tests of many planes against them.
struct Columns {
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
}

impl Columns {
    /// Points side by side in lanes.
    const LANES: usize = 16;

    fn of(points: &[Point3<f32>]) -> Self {
        let column = |c: usize| points.iter().map(|p| p[c]).collect();
        Self {
            x: column(0),
            y: column(1),
            z: column(2),
        }
    }

    /// How many points lie closer than `threshold` to `plane`: [`Plane::height`]'s
    /// arithmetic, a chunk of points at a time without a branch.
    fn within(&self, plane: &Plane, threshold: f32) -> usize {
        let n = &plane.normal;
        let near = |x: f32, y: f32, z: f32| {
            u32::from(((n.x * x + n.y * y) + n.z * z - plane.d).abs() < threshold)
        };
        let mut lanes = [0u32; Self::LANES];
        let chunks = self.x.chunks_exact(Self::LANES);
        let rest = chunks.remainder().len();
        let chunks = chunks.zip(
            self.y
                .chunks_exact(Self::LANES)
                .zip(self.z.chunks_exact(Self::LANES)),
        );
        for (x, (y, z)) in chunks {
            for k in 0..Self::LANES {
                lanes[k] += near(x[k], y[k], z[k]);
            }
        }
        let tail = self.x.len() - rest;
        let tail: u32 = (tail..self.x.len())
            .map(|i| near(self.x[i], self.y[i], self.z[i]))
            .sum();
        (lanes.iter().sum::<u32>() + tail) as usize
    }
}

/// Least-squares plane through the inliers of `plane`.
fn refit(points: &[Point3<f32>], plane: &Plane, threshold: f32) -> Result<Plane> {
    let inliers: Vec<Vector3<f64>> = points
        .iter()
        .filter(|p| plane.height(p).abs() < threshold)
        .map(|p| p.coords.cast::<f64>())
        .collect();
    if inliers.len() < 3 {
        return Err(PerceptionError::NoTable {
            reason: "too few inliers".into(),
        });
    }
    let mean = inliers.iter().sum::<Vector3<f64>>() / inliers.len() as f64;
    let cov = inliers.iter().fold(Matrix3::zeros(), |acc, p| {
        let d = p - mean;
        acc + d * d.transpose()
    });
    let eig = SymmetricEigen::new(cov);
    let (k, _) = eig.eigenvalues.argmin();
    let mut n = eig.eigenvectors.column(k).into_owned();
    if n.z < 0.0 {
        n = -n;
    }
    let n = n.cast::<f32>();
    Ok(Plane {
        normal: n,
        d: n.dot(&mean.cast::<f32>()),
    })
}

/// The cloud without points below the plane (more than `margin` under it).
pub fn drop_below(cloud: &LabeledCloud, plane: &Plane, margin: f32) -> LabeledCloud {
    let keep: Vec<usize> = (0..cloud.len())
        .filter(|&i| plane.height(&cloud.points[i]) >= -margin)
        .collect();
    cloud.select(&keep)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_columns_count_what_the_heights_count() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        // 1,003 points: whole chunks and a remainder.
        let points: Vec<Point3<f32>> = (0..1003)
            .map(|_| {
                Point3::new(
                    rng.random_range(-0.5..0.5),
                    rng.random_range(-0.5..0.5),
                    rng.random_range(-0.05..0.05),
                )
            })
            .collect();
        let columns = Columns::of(&points);
        for _ in 0..200 {
            let n = Vector3::new(
                rng.random_range(-0.2..0.2),
                rng.random_range(-0.2..0.2),
                1.0f32,
            )
            .normalize();
            let plane = Plane {
                normal: n,
                d: rng.random_range(-0.03..0.03),
            };
            let threshold = rng.random_range(0.001..0.02);
            let expected = points
                .iter()
                .filter(|p| plane.height(p).abs() < threshold)
                .count();
            assert_eq!(columns.within(&plane, threshold), expected);
        }
    }
}
