//! Farthest-point sampling: a subset that covers the cloud evenly, deterministic for a seed.
//!
//! The result is that of the textbook algorithm (repeatedly take the point farthest from
//! those taken, ties to the lowest index), computed without touching every point per step:
//! a new sample can only lower the distances of points within the current coverage radius
//! of it, so the update visits the grid cells in that radius, each visited cell finds its
//! farthest point again, and a tournament tree over the cells gives the farthest of all.

use nalgebra::Point3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A point's squared distance from the points taken, and its index.
type Far = (f32, usize);

/// No point: below every distance.
const NONE: Far = (-1.0, usize::MAX);

/// The farther of two points, the lower index among equals.
fn farther(a: Far, b: Far) -> Far {
    if b.0 > a.0 || (b.0 == a.0 && b.1 < a.1) {
        b
    } else {
        a
    }
}

/// The farthest point of each cell at the leaves, of each pair of nodes above them: the
/// root is the farthest point of all.
struct Tournament {
    leaves: usize,
    node: Vec<Far>,
}

impl Tournament {
    /// A tree over `cells` leaves, each holding `far(cell)`.
    fn new(cells: usize, far: impl Fn(usize) -> Far) -> Self {
        let leaves = cells.next_power_of_two();
        let mut node = vec![NONE; 2 * leaves];
        for (c, n) in node[leaves..leaves + cells].iter_mut().enumerate() {
            *n = far(c);
        }
        for p in (1..leaves).rev() {
            node[p] = farther(node[2 * p], node[2 * p + 1]);
        }
        Self { leaves, node }
    }

    /// Cell `cell`'s farthest point is now `far`.
    fn set(&mut self, cell: usize, far: Far) {
        let mut p = self.leaves + cell;
        self.node[p] = far;
        while p > 1 {
            p /= 2;
            let up = farther(self.node[2 * p], self.node[2 * p + 1]);
            if self.node[p] == up {
                break;
            }
            self.node[p] = up;
        }
    }

    /// The farthest point of all.
    fn root(&self) -> Far {
        self.node[1]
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

    /// The cells that hold points, in order, and for each cell its place among them
    /// (`usize::MAX` for an empty one).
    fn occupied(&self) -> (Vec<usize>, Vec<usize>) {
        let cells = self.start.len() - 1;
        let held: Vec<usize> = (0..cells)
            .filter(|&c| self.start[c + 1] > self.start[c])
            .collect();
        let mut place = vec![usize::MAX; cells];
        for (k, &c) in held.iter().enumerate() {
            place[c] = k;
        }
        (held, place)
    }

    /// The point indices in cell `cell`.
    fn points(&self, cell: usize) -> &[usize] {
        &self.order[self.start[cell]..self.start[cell + 1]]
    }

    /// Calls `f` with every cell that holds points and overlaps the ball (`c`, `r`), and
    /// the cell's point indices.
    fn for_each_cell_near(&self, c: &Point3<f32>, r: f32, mut f: impl FnMut(usize, &[usize])) {
        let range = |k: usize| {
            let lo = ((c[k] - r - self.origin[k]) / self.cell).floor().max(0.0) as usize;
            let hi = (((c[k] + r - self.origin[k]) / self.cell).floor().max(0.0) as usize)
                .min(self.dims[k] - 1);
            lo..=hi
        };
        for z in range(2) {
            for y in range(1) {
                let row = (z * self.dims[1] + y) * self.dims[0];
                for cell in range(0).map(|x| row + x) {
                    let points = self.points(cell);
                    if !points.is_empty() {
                        f(cell, points);
                    }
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
    let mut chosen = Vec::with_capacity(n);
    let mut current = rng.random_range(0..m);
    chosen.push(current);
    dist[current] = 0.0;
    // The first point is nearer than infinity to every point.
    let c = points[current];
    for (d, p) in dist.iter_mut().zip(points) {
        *d = d.min((p - c).norm_squared());
    }
    let cell_farthest =
        |dist: &[f32], cell: &[usize]| cell.iter().fold(NONE, |far, &i| farther(far, (dist[i], i)));
    // The tree's leaves are the cells that hold points.
    let (held, place) = grid.occupied();
    let mut tree = Tournament::new(held.len(), |k| cell_farthest(&dist, grid.points(held[k])));
    while chosen.len() < n {
        // The farthest point. At distance 0 the rest are duplicates of chosen points: cycle
        // through the chosen ones.
        let (far, next) = tree.root();
        if far <= 0.0 {
            let unique = chosen.len();
            for k in 0..n - unique {
                chosen.push(chosen[k % unique]);
            }
            return chosen;
        }
        current = next;
        chosen.push(current);
        dist[current] = 0.0;
        if chosen.len() == n {
            break;
        }
        // Only points nearer to the new one than the coverage radius come nearer.
        let radius = far.sqrt() * 1.0001 + 1e-7;
        let c = points[current];
        grid.for_each_cell_near(&c, radius, |cell, members| {
            for &i in members {
                dist[i] = dist[i].min((points[i] - c).norm_squared());
            }
            tree.set(place[cell], cell_farthest(&dist, members));
        });
    }
    chosen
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
