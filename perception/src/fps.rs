//! Farthest-point sampling: a subset that covers the cloud evenly, deterministic for a seed.
//!
//! The result is that of the textbook algorithm (repeatedly take the point farthest from
//! those taken, ties to the lowest index), computed without touching every point per step:
//! a new sample can only lower the distances of points within the current coverage radius
//! of it, so the update visits the grid cells in that radius, and a max-heap with lazy
//! deletion gives the next farthest point.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use nalgebra::Point3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A heap entry: squared distance, then the lower index first among equals.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry(f32, usize);

impl Eq for Entry {}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0).then(other.1.cmp(&self.1))
    }
}

/// Points bucketed into a dense grid of cubic cells.
struct Grid {
    origin: Point3<f32>,
    cell: f32,
    dims: [usize; 3],
    /// Point indices sorted by cell; cell c holds `order[start[c]..start[c + 1]]`.
    order: Vec<usize>,
    start: Vec<usize>,
}

impl Grid {
    fn new(points: &[Point3<f32>]) -> Self {
        let (mut lo, mut hi) = (points[0], points[0]);
        for p in points {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let extent = (hi - lo).max().max(1e-6);
        // About 40 cells along the longest side, at most 64 Ki cells.
        let cell = (extent / 40.0).max(1e-4);
        let dims: [usize; 3] = std::array::from_fn(|k| ((hi[k] - lo[k]) / cell) as usize + 1);
        let count = dims[0] * dims[1] * dims[2];
        let key = |p: &Point3<f32>| -> usize {
            let c: [usize; 3] =
                std::array::from_fn(|k| (((p[k] - lo[k]) / cell) as usize).min(dims[k] - 1));
            (c[2] * dims[1] + c[1]) * dims[0] + c[0]
        };
        let mut start = vec![0usize; count + 1];
        let keys: Vec<usize> = points.iter().map(key).collect();
        for &k in &keys {
            start[k + 1] += 1;
        }
        for c in 0..count {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0usize; points.len()];
        for (i, &k) in keys.iter().enumerate() {
            order[fill[k]] = i;
            fill[k] += 1;
        }
        Self {
            origin: lo,
            cell,
            dims,
            order,
            start,
        }
    }

    /// Calls `f` with every point index in cells overlapping the ball (`c`, `r`).
    fn for_each_near(&self, c: &Point3<f32>, r: f32, mut f: impl FnMut(usize)) {
        let range = |k: usize| {
            let lo = ((c[k] - r - self.origin[k]) / self.cell).floor().max(0.0) as usize;
            let hi = (((c[k] + r - self.origin[k]) / self.cell).floor().max(0.0) as usize)
                .min(self.dims[k] - 1);
            lo..=hi
        };
        for z in range(2) {
            for y in range(1) {
                let row = (z * self.dims[1] + y) * self.dims[0];
                let xs = range(0);
                let (a, b) = (self.start[row + xs.start()], self.start[row + xs.end() + 1]);
                for &i in &self.order[a..b] {
                    f(i);
                }
            }
        }
    }
}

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
    let grid = Grid::new(points);
    let mut dist = vec![f32::INFINITY; m];
    let mut heap: BinaryHeap<Entry> = BinaryHeap::with_capacity(2 * m);
    let mut chosen = Vec::with_capacity(n);
    let mut current = rng.random_range(0..m);
    let mut radius = f32::INFINITY;
    loop {
        chosen.push(current);
        dist[current] = 0.0;
        if chosen.len() == n {
            return chosen;
        }
        let c = points[current];
        let mut update = |i: usize| {
            let d = (points[i] - c).norm_squared();
            if d < dist[i] {
                dist[i] = d;
                heap.push(Entry(d, i));
            }
        };
        if radius.is_finite() {
            grid.for_each_near(&c, radius, &mut update);
        } else {
            (0..m).for_each(&mut update);
        }
        // The farthest point: the top entry that is still current. None left means the
        // rest are duplicates of chosen points: cycle through the chosen ones.
        let next = loop {
            match heap.pop() {
                Some(Entry(d, i)) if d == dist[i] && d > 0.0 => break Some(i),
                Some(_) => continue,
                None => break None,
            }
        };
        let Some(next) = next else {
            let unique = chosen.len();
            for k in 0..n - unique {
                chosen.push(chosen[k % unique]);
            }
            return chosen;
        };
        current = next;
        radius = dist[current].sqrt() * 1.0001 + 1e-7;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The textbook O(n·N) algorithm, as the reference.
    fn reference(points: &[Point3<f32>], n: usize, first: usize) -> Vec<usize> {
        let mut dist = vec![f32::INFINITY; points.len()];
        let mut out = vec![first];
        while out.len() < n {
            let c = points[*out.last().unwrap()];
            for (d, p) in dist.iter_mut().zip(points) {
                *d = d.min((p - c).norm_squared());
            }
            let mut best = 0;
            for i in 0..points.len() {
                if dist[i] > dist[best] {
                    best = i;
                }
            }
            out.push(best);
        }
        out
    }

    #[test]
    fn matches_the_textbook_algorithm() {
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let pts: Vec<Point3<f32>> = (0..3000)
            .map(|_| {
                Point3::new(
                    rng.random_range(0.0..0.4),
                    rng.random_range(-0.2..0.2),
                    rng.random_range(0.0..0.1),
                )
            })
            .collect();
        let fast = farthest_point_sampling(&pts, 500, 4);
        assert_eq!(fast, reference(&pts, 500, fast[0]));
        assert_eq!(fast, farthest_point_sampling(&pts, 500, 4), "deterministic");
    }

    #[test]
    fn small_and_empty_clouds() {
        let pts: Vec<Point3<f32>> = (0..5).map(|i| Point3::new(i as f32, 0.0, 0.0)).collect();
        assert_eq!(
            farthest_point_sampling(&pts, 8, 0),
            vec![0, 1, 2, 3, 4, 0, 1, 2]
        );
        assert!(farthest_point_sampling(&[], 8, 0).is_empty());
        // Many copies of three points: three distinct picks, then cycling.
        let dup: Vec<Point3<f32>> = (0..30)
            .map(|i| Point3::new((i % 3) as f32, 0.0, 0.0))
            .collect();
        let picks = farthest_point_sampling(&dup, 10, 1);
        assert_eq!(picks.len(), 10);
        let mut distinct: Vec<u32> = picks[..3].iter().map(|&i| dup[i].x as u32).collect();
        distinct.sort_unstable();
        assert_eq!(distinct, vec![0, 1, 2]);
    }
}
