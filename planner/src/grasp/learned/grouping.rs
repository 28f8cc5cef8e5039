//! PointNet++ sampling and grouping, the index inputs of the cloud encoders; mirrored exactly
//! by training/clutch_train/grouping.py (the parity test in tests/tests/learned.rs checks
//! that both give the same indices). Farthest-point sampling starts at point 0 and breaks ties
//! towards the lowest index; a ball query takes the first `k` points in index order closer
//! than the radius (strictly) and pads with the first of them.

use nalgebra::Point3;
use serde::Deserialize;

/// Sizes of the encoder's two set-abstraction levels (from the model manifest).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct GroupSpec {
    /// Centres of the first level.
    pub centroids1: usize,
    /// Ball radius of the first level (m).
    pub radius1: f32,
    /// Neighbours per first-level centre.
    pub neighbours1: usize,
    /// Centres of the second level, chosen among the first level's.
    pub centroids2: usize,
    /// Ball radius of the second level (m).
    pub radius2: f32,
    /// Neighbours per second-level centre.
    pub neighbours2: usize,
}

/// The encoder's index inputs for one cloud.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Groups {
    /// First-level centres (indices into the cloud).
    pub ctr1: Vec<usize>,
    /// First-level neighbourhoods, `centroids1 × neighbours1` row-major (cloud indices).
    pub idx1: Vec<usize>,
    /// Second-level centres (indices into the first level's centres).
    pub ctr2: Vec<usize>,
    /// Second-level neighbourhoods, `centroids2 × neighbours2` (first-level indices).
    pub idx2: Vec<usize>,
}

fn squared(a: &Point3<f32>, b: &Point3<f32>) -> f32 {
    let (dx, dy, dz) = (a.x - b.x, a.y - b.y, a.z - b.z);
    dx * dx + dy * dy + dz * dz
}

/// `n` indices of `points` by farthest-point sampling from point 0 (empty for an empty cloud).
pub fn farthest_points(points: &[Point3<f32>], n: usize) -> Vec<usize> {
    if points.is_empty() {
        return Vec::new();
    }
    let mut dist = vec![f32::INFINITY; points.len()];
    let mut chosen = Vec::with_capacity(n);
    let mut current = 0;
    for _ in 0..n {
        chosen.push(current);
        let c = points[current];
        let (mut best, mut far) = (0, f32::NEG_INFINITY);
        for (i, (p, d)) in points.iter().zip(dist.iter_mut()).enumerate() {
            *d = d.min(squared(p, &c));
            if *d > far {
                (best, far) = (i, *d);
            }
        }
        current = best;
    }
    chosen
}

/// For each centre (an index into `points`), the first `k` points closer than `radius`, padded
/// with the first of them; `centres.len() × k` indices, row-major.
pub fn ball_query(points: &[Point3<f32>], centres: &[usize], radius: f32, k: usize) -> Vec<usize> {
    let r2 = radius * radius;
    let mut out = Vec::with_capacity(centres.len() * k);
    for &c in centres {
        let start = out.len();
        let centre = points[c];
        for (i, p) in points.iter().enumerate() {
            if out.len() - start == k {
                break;
            }
            if squared(p, &centre) < r2 {
                out.push(i);
            }
        }
        // The centre itself is always within the radius, so at least one was found.
        let first = out[start];
        out.resize(start + k, first);
    }
    out
}

/// The two levels' indices of `points` (centred, non-empty) under `spec`.
pub fn group(points: &[Point3<f32>], spec: &GroupSpec) -> Groups {
    let ctr1 = farthest_points(points, spec.centroids1);
    let idx1 = ball_query(points, &ctr1, spec.radius1, spec.neighbours1);
    let level1: Vec<Point3<f32>> = ctr1.iter().map(|&i| points[i]).collect();
    let ctr2 = farthest_points(&level1, spec.centroids2);
    let idx2 = ball_query(&level1, &ctr2, spec.radius2, spec.neighbours2);
    Groups {
        ctr1,
        idx1,
        ctr2,
        idx2,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sampling_spreads_out_and_balls_stay_within_their_radius() {
        let pts: Vec<Point3<f32>> = (0..100)
            .map(|i| Point3::new((i % 10) as f32 * 0.01, (i / 10) as f32 * 0.01, 0.0))
            .collect();
        let far = farthest_points(&pts, 4);
        assert_eq!(far[0], 0);
        assert_eq!(far[1], 99, "the opposite corner is farthest from the first");
        let balls = ball_query(&pts, &far, 0.015, 5);
        assert_eq!(balls.len(), 20);
        for (row, &c) in balls.chunks(5).zip(&far) {
            assert!(
                row.iter()
                    .all(|&i| squared(&pts[i], &pts[c]) < 0.015 * 0.015)
            );
            assert!(row.contains(&c));
        }
        // Corner 0 has 4 points within 1.5 cm (itself, right, up, the diagonal at 1.41 cm),
        // in index order, padded with the first.
        assert_eq!(&balls[..5], &[0, 1, 10, 11, 0]);
    }
}
