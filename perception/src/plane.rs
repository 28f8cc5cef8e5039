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
        let count = sample
            .iter()
            .filter(|p| plane.height(p).abs() < config.threshold)
            .count();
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
