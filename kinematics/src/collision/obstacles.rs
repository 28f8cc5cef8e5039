//! What the arm can hit: shapes at poses, a voxel occupancy grid, or a point cloud with a
//! safety margin. Each answers one question: does this posed convex piece touch me?

use std::collections::HashMap;

use parry3d::bounding_volume::{Aabb, BoundingVolume};
use parry3d::math::{Isometry, Point, Vector};
use parry3d::query;
use parry3d::shape::{Ball, Cuboid, SharedShape};

use super::pieces::PosedPiece;
use crate::error::{KinematicsError, Result};

/// Something a posed convex piece of the arm may intersect.
pub trait Obstacle {
    /// True when `piece` touches the obstacle.
    fn intersects(&self, piece: &PosedPiece<'_>) -> bool;

    /// False only when no piece whose bounding box lies inside `bound` can touch the
    /// obstacle: a cheap test before a piece's exact box is worked out.
    fn may_touch(&self, _bound: &Aabb) -> bool {
        true
    }
}

/// Shapes at world poses (the table, known objects).
#[derive(Clone, Default)]
pub struct ShapeObstacles {
    shapes: Vec<(Isometry<f64>, SharedShape, Aabb)>,
}

impl std::fmt::Debug for ShapeObstacles {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShapeObstacles")
            .field("shapes", &self.shapes.len())
            .finish()
    }
}

impl ShapeObstacles {
    /// No shapes.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds `shape` at `pose`.
    pub fn push(&mut self, pose: Isometry<f64>, shape: SharedShape) {
        let aabb = shape.compute_aabb(&pose);
        self.shapes.push((pose, shape, aabb));
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// True when there is no shape.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }
}

impl Obstacle for ShapeObstacles {
    fn intersects(&self, piece: &PosedPiece<'_>) -> bool {
        self.shapes.iter().any(|(pose, shape, aabb)| {
            aabb.intersects(&piece.aabb)
                && query::intersection_test(&piece.pose, piece.shape, pose, shape.as_ref())
                    .unwrap_or(true)
        })
    }

    /// A box meets a shape's box, or reaches below a half-space's plane.
    fn may_touch(&self, bound: &Aabb) -> bool {
        self.shapes
            .iter()
            .any(|(pose, shape, aabb)| match shape.as_halfspace() {
                Some(h) => {
                    let n = pose.rotation * h.normal.into_inner();
                    let (c, half) = (bound.center(), bound.half_extents());
                    n.dot(&c.coords) - n.abs().dot(&half) <= n.dot(&pose.translation.vector) + 1e-9
                }
                None => aabb.intersects(bound),
            })
    }
}

/// A dense occupancy grid of cubic voxels over an axis-aligned box.
#[derive(Debug, Clone, PartialEq)]
pub struct VoxelGrid {
    origin: Point<f64>,
    voxel: f64,
    dims: [usize; 3],
    occupied: Vec<bool>,
}

/// The most voxels a grid may have (64 Mi).
const MAX_VOXELS: usize = 1 << 26;

impl VoxelGrid {
    /// An empty grid covering `[min, max]` with cubes of side `voxel` (m).
    pub fn new(min: Point<f64>, max: Point<f64>, voxel: f64) -> Result<Self> {
        if !(voxel.is_finite() && voxel > 0.0) {
            return Err(KinematicsError::InvalidParameter {
                what: "voxel size".into(),
                reason: format!("{voxel} m must be positive"),
            });
        }
        if !(min.iter().chain(max.iter()).all(|c| c.is_finite())
            && (0..3).all(|k| max[k] >= min[k]))
        {
            return Err(KinematicsError::InvalidParameter {
                what: "voxel grid bounds".into(),
                reason: format!("{min:?} .. {max:?} is not a finite box"),
            });
        }
        let dims: [usize; 3] =
            std::array::from_fn(|k| ((max[k] - min[k]) / voxel).floor() as usize + 1);
        let total = dims.iter().try_fold(1usize, |acc, d| acc.checked_mul(*d));
        match total {
            Some(n) if n <= MAX_VOXELS => Ok(Self {
                origin: min,
                voxel,
                dims,
                occupied: vec![false; n],
            }),
            _ => Err(KinematicsError::InvalidParameter {
                what: "voxel grid".into(),
                reason: format!("{dims:?} voxels exceed the limit of {MAX_VOXELS}"),
            }),
        }
    }

    /// A grid with a voxel occupied for every point (non-finite points are skipped).
    pub fn from_points(points: &[Point<f64>], voxel: f64) -> Result<Self> {
        let finite = points.iter().filter(|p| p.iter().all(|c| c.is_finite()));
        let mut min = Point::from(Vector::repeat(f64::INFINITY));
        let mut max = Point::from(Vector::repeat(f64::NEG_INFINITY));
        for p in finite.clone() {
            min = min.inf(p);
            max = max.sup(p);
        }
        if min.x > max.x {
            min = Point::origin();
            max = Point::origin();
        }
        let mut grid = Self::new(min, max, voxel)?;
        for p in finite {
            grid.insert(p);
        }
        Ok(grid)
    }

    fn index_of(&self, p: &Point<f64>) -> Option<[usize; 3]> {
        let mut ijk = [0usize; 3];
        for k in 0..3 {
            let f = ((p[k] - self.origin[k]) / self.voxel).floor();
            if !(f >= 0.0 && (f as usize) < self.dims[k]) {
                return None;
            }
            ijk[k] = f as usize;
        }
        Some(ijk)
    }

    fn flat(&self, [i, j, k]: [usize; 3]) -> usize {
        (k * self.dims[1] + j) * self.dims[0] + i
    }

    /// Marks the voxel holding `p` occupied; false when `p` lies outside the grid.
    pub fn insert(&mut self, p: &Point<f64>) -> bool {
        match self.index_of(p) {
            Some(ijk) => {
                let f = self.flat(ijk);
                self.occupied[f] = true;
                true
            }
            None => false,
        }
    }

    /// True when the voxel holding `p` is occupied.
    pub fn is_occupied(&self, p: &Point<f64>) -> bool {
        self.index_of(p)
            .is_some_and(|ijk| self.occupied[self.flat(ijk)])
    }

    /// Number of occupied voxels.
    pub fn occupied_count(&self) -> usize {
        self.occupied.iter().filter(|o| **o).count()
    }

    /// Side of one voxel (m).
    pub fn voxel_size(&self) -> f64 {
        self.voxel
    }
}

impl Obstacle for VoxelGrid {
    fn intersects(&self, piece: &PosedPiece<'_>) -> bool {
        let half = 0.5 * self.voxel;
        let cube = Cuboid::new(Vector::repeat(half));
        let range = |k: usize| {
            let lo = ((piece.aabb.mins[k] - self.origin[k]) / self.voxel)
                .floor()
                .max(0.0);
            let hi = ((piece.aabb.maxs[k] - self.origin[k]) / self.voxel).floor();
            if hi < 0.0 || lo as usize >= self.dims[k] {
                return 0..0;
            }
            lo as usize..(hi as usize + 1).min(self.dims[k])
        };
        let (ri, rj, rk) = (range(0), range(1), range(2));
        for k in rk {
            for j in rj.clone() {
                for i in ri.clone() {
                    if !self.occupied[self.flat([i, j, k])] {
                        continue;
                    }
                    let centre = self.origin.coords
                        + Vector::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * self.voxel;
                    let pose = Isometry::translation(centre.x, centre.y, centre.z);
                    if query::intersection_test(&piece.pose, piece.shape, &pose, &cube)
                        .unwrap_or(true)
                    {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// A box meets the grid's box widened by a voxel on every side: a box outside that has
    /// no voxel in its range, however the division by the voxel rounds.
    fn may_touch(&self, bound: &Aabb) -> bool {
        let far = self.origin.coords
            + Vector::new(
                self.dims[0] as f64,
                self.dims[1] as f64,
                self.dims[2] as f64,
            ) * self.voxel;
        Aabb::new(self.origin, far.into())
            .loosened(self.voxel)
            .intersects(bound)
    }
}

/// A point cloud that the arm must keep `margin` away from.
#[derive(Debug, Clone)]
pub struct PointCloudObstacle {
    points: Vec<Point<f64>>,
    margin: f64,
    /// A ball of radius `margin` (at least 1 µm) centred on each point: a piece within the
    /// margin of a point intersects its ball. (parry's point projection onto convex
    /// polyhedra misreports points near the hull, so the query is a GJK intersection test.)
    ball: Ball,
    cell: f64,
    cells: HashMap<[i32; 3], Vec<u32>>,
    bounds: Aabb,
}

impl PointCloudObstacle {
    /// Indexes `points` (non-finite ones dropped) for queries with a clearance of `margin` (m).
    pub fn new(points: &[Point<f64>], margin: f64) -> Result<Self> {
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(KinematicsError::InvalidParameter {
                what: "point cloud margin".into(),
                reason: format!("{margin} m must be ≥ 0"),
            });
        }
        let points: Vec<Point<f64>> = points
            .iter()
            .copied()
            .filter(|p| p.iter().all(|c| c.is_finite()))
            .collect();
        let cell = (2.0 * margin).max(0.02);
        let mut cells: HashMap<[i32; 3], Vec<u32>> = HashMap::new();
        let mut bounds = Aabb::new_invalid();
        for (i, p) in points.iter().enumerate() {
            cells.entry(cell_of(p, cell)).or_default().push(i as u32);
            bounds.take_point(*p);
        }
        Ok(Self {
            points,
            margin,
            ball: Ball::new(margin.max(1e-6)),
            cell,
            cells,
            bounds,
        })
    }

    /// The indexed points.
    pub fn points(&self) -> &[Point<f64>] {
        &self.points
    }
}

fn cell_of(p: &Point<f64>, cell: f64) -> [i32; 3] {
    std::array::from_fn(|k| (p[k] / cell).floor() as i32)
}

impl Obstacle for PointCloudObstacle {
    /// A box meets the points' box widened by the margin (none does without points).
    fn may_touch(&self, bound: &Aabb) -> bool {
        !self.points.is_empty() && self.bounds.loosened(self.margin).intersects(bound)
    }

    fn intersects(&self, piece: &PosedPiece<'_>) -> bool {
        if self.points.is_empty() {
            return false;
        }
        let query_box = piece.aabb.loosened(self.margin);
        if !query_box.intersects(&self.bounds) {
            return false;
        }
        let lo = cell_of(&query_box.mins, self.cell);
        let hi = cell_of(&query_box.maxs, self.cell);
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    let Some(ids) = self.cells.get(&[x, y, z]) else {
                        continue;
                    };
                    for &i in ids {
                        let p = &self.points[i as usize];
                        if query_box.contains_local_point(p)
                            && query::intersection_test(
                                &piece.pose,
                                piece.shape,
                                &Isometry::translation(p.x, p.y, p.z),
                                &self.ball,
                            )
                            .unwrap_or(true)
                        {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}
