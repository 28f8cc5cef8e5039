//! Farthest-point sampling: a subset that covers the cloud evenly, deterministic for a seed.

use nalgebra::Point3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Indices of `n` points chosen by farthest-point sampling, starting from a seeded random
/// point. With fewer than `n` points every point is taken once and the list is filled by
/// cycling through them again, so the result always has `n` entries (none for an empty
/// cloud).
pub fn farthest_point_sampling(points: &[Point3<f32>], n: usize, seed: u64) -> Vec<usize> {
    if points.is_empty() || n == 0 {
        return Vec::new();
    }
    let m = points.len();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    if m <= n {
        let mut all: Vec<usize> = (0..m).collect();
        let mut k = 0;
        while all.len() < n {
            all.push(k % m);
            k += 1;
        }
        return all;
    }
    // Structure of arrays so the distance update vectorises.
    let xs: Vec<f32> = points.iter().map(|p| p.x).collect();
    let ys: Vec<f32> = points.iter().map(|p| p.y).collect();
    let zs: Vec<f32> = points.iter().map(|p| p.z).collect();
    let mut dist = vec![f32::INFINITY; m];
    let mut chosen = Vec::with_capacity(n);
    let mut current = rng.random_range(0..m);
    for _ in 0..n {
        chosen.push(current);
        let (px, py, pz) = (xs[current], ys[current], zs[current]);
        for (((d, x), y), z) in dist.iter_mut().zip(&xs).zip(&ys).zip(&zs) {
            let (dx, dy, dz) = (x - px, y - py, z - pz);
            *d = d.min(dx * dx + dy * dy + dz * dz);
        }
        let mut best = 0;
        let mut best_d = f32::NEG_INFINITY;
        for (i, &d) in dist.iter().enumerate() {
            if d > best_d {
                best_d = d;
                best = i;
            }
        }
        current = best;
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn covers_evenly_and_is_deterministic() {
        let pts: Vec<Point3<f32>> = (0..1000)
            .map(|i| Point3::new((i % 100) as f32 * 0.01, (i / 100) as f32 * 0.1, 0.0))
            .collect();
        let a = farthest_point_sampling(&pts, 20, 5);
        assert_eq!(a, farthest_point_sampling(&pts, 20, 5));
        let mut sorted = a.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), 20, "no point twice");
        // Every point lies within 0.3 m of a chosen one (grid 1 m × 0.9 m, 20 samples).
        for p in &pts {
            let d = a
                .iter()
                .map(|&i| (pts[i] - p).norm())
                .fold(f32::INFINITY, f32::min);
            assert!(d < 0.3, "{d}");
        }
        assert_eq!(
            farthest_point_sampling(&pts[..5], 8, 0),
            vec![0, 1, 2, 3, 4, 0, 1, 2]
        );
        assert!(farthest_point_sampling(&[], 8, 0).is_empty());
    }
}
