//! A geometric grasp-quality score for the baselines (and the learned methods' gate): how
//! much of the target lies between the finger pads, across their middle and flat against
//! them, and none of it inside the fingers or the palm.

use kinematics::gripper::Grasp;
use nalgebra::Point3;

/// Points the gate turns and tests side by side, without a branch between them.
const CHUNK: usize = 16;

/// Half the palm's thickness along the grasp's y (m).
const PALM_HALF_THICKNESS: f64 = 0.03;

/// The "points between the fingers" score.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BetweenFingers {
    /// Points between the pads that count as a full score.
    pub full_at: usize,
    /// Half-width of the pads along the grasp's y (m).
    pub pad_half_width: f64,
    /// Extent of the pads along the approach, from the palm (m).
    pub pad_depth: [f64; 2],
    /// Thickness of a finger beyond its pad (m).
    pub finger_thickness: f64,
    /// Depth of the palm along the approach (m): points closer than this hit the hand.
    pub palm_depth: f64,
    /// How far past the first point met the fingertips must reach for a full score (m).
    pub tip_reach: f64,
    /// How far past the first point met the fingertips must reach for any score where more
    /// of the object goes on beyond them than lies between them (m): pads that close on the
    /// last few millimetres of an object (the top of a box that stands a little above its
    /// neighbours) squeeze it out. An object lower than this (a ring lying flat) is held
    /// over most of its height.
    pub min_reach: f64,
    /// How far past the first point met a grasp's fingertips must reach, as a share of the
    /// object's width between the pads, where the object goes on beyond them, for the grasp
    /// to hold the object below its middle ([`BetweenFingers::reaches_middle`]): a round
    /// section is widest about half its width below the first point, and pads that close
    /// above that squeeze it out of the hand (on 60 held-out scenes of the training
    /// families, the reachable grasps reaching less than 2 cm into objects 5–6 cm wide held
    /// 40 % of the time, those reaching 2–3 cm 82 %, deeper ones 91 %).
    pub reach_per_width: f64,
    /// How much the object's near or far edge between the pads may vary across the pads'
    /// width before the score is zero (m): a pad closing on a corner or a slanted face turns
    /// the object instead of squeezing it.
    pub edge_tolerance: f64,
    /// How far from the pads' centre line (the grasp's y = 0) the nearest point between them
    /// may lie before the score is zero (m): pads that only graze the object with their
    /// edges (a sliver of its top, a few noisy points) close beside it or squeeze it off.
    pub centre_reach: f64,
    /// How far beside the pads, across their width, [`BetweenFingers::holds_across`] looks
    /// at the object (m).
    pub side_band: f64,
    /// How much wider than between the pads the object may be beside them (m).
    pub side_widening: f64,
    /// How far from the fingertips toward the palm each pad must find the object facing it
    /// for [`BetweenFingers::grips_with_both_pads`] (m), or half of the object's depth
    /// between the pads where that is less: a pad that meets the object's edge with its
    /// tip alone (a tilted grasp whose far finger only just reaches over a neighbour) turns
    /// the object out of the hand as the fingers close.
    pub pad_contact: f64,
    /// How near the object's extreme along the closing axis a point must lie to face the
    /// pad on that side (m).
    pub contact_band: f64,
    /// Openings a grasp may be pre-shaped to, widest first (m): a thin wall (a mug's or a
    /// bowl's rim) is only pinched with the fingers opened little more than the wall, so
    /// that the inner finger fits inside.
    pub openings: [f64; 4],
    /// How much less than the best opening's score a wider opening may score and still be
    /// taken (a wider opening forgives more of the perception's error).
    pub wider_slack: f64,
}

impl Default for BetweenFingers {
    fn default() -> Self {
        Self {
            full_at: 40,
            pad_half_width: 0.01,
            pad_depth: [0.07, 0.112],
            finger_thickness: 0.02,
            palm_depth: 0.066,
            tip_reach: 0.04,
            min_reach: 0.01,
            reach_per_width: 0.5,
            edge_tolerance: 0.006,
            centre_reach: 0.005,
            side_band: 0.01,
            side_widening: 0.01,
            pad_contact: 0.01,
            contact_band: 0.004,
            openings: [0.08, 0.06, 0.045, 0.03],
            wider_slack: 0.05,
        }
    }
}

impl BetweenFingers {
    /// Score in [0, 1] of `grasp` on the target's points: the share of `full_at` points
    /// between the pads, times how deep the pads reach past the first point met along the
    /// approach (full at `tip_reach`), times how centred the points are between the pads,
    /// times how flat the object's edges facing the pads are across the pads' width (see
    /// `edge_tolerance`), times how near the pads' centre line the object comes (see
    /// `centre_reach`), and zero when the points between span the whole opening, the
    /// fingertips reach less than `min_reach` past the first into an object that goes on
    /// further beyond them, or a point lies inside a finger or the palm.
    pub fn score(&self, grasp: &Grasp, object: &GatePoints) -> f64 {
        let Some(m) = self.measure(grasp, object) else {
            return 0.0;
        };
        let depth = self.pad_depth[1] - m.first;
        let shallow = depth < self.min_reach && m.beyond_tips > depth;
        if m.between == 0 || m.x_hi - m.x_lo > grasp.width - 0.01 || shallow {
            return 0.0;
        }
        let half = 0.5 * grasp.width;
        let count = (m.between as f64 / self.full_at as f64).min(1.0);
        let reach = (depth / self.tip_reach).clamp(0.0, 1.0);
        // Off-centre grasps push the object aside before both pads touch it.
        let centring = (1.0 - (0.5 * (m.x_lo + m.x_hi)).abs() / half).clamp(0.0, 1.0);
        let flatness = (1.0 - m.edges.spread() / self.edge_tolerance).clamp(0.0, 1.0);
        let across = (1.0 - m.off_centre_line / self.centre_reach).clamp(0.0, 1.0);
        count * reach * centring * flatness * across
    }

    /// `grasp` opened to the opening of [`BetweenFingers::openings`] (none wider than its
    /// own) that scores best on `object`, or the widest within `wider_slack` of the best.
    pub fn preshape(&self, grasp: &Grasp, object: &GatePoints) -> Grasp {
        let at = |width: f64| Grasp { width, ..*grasp };
        let scored: Vec<(f64, f64)> = self
            .openings
            .iter()
            .filter(|w| **w <= grasp.width)
            .map(|w| (*w, self.score(&at(*w), object)))
            .collect();
        let best = scored.iter().map(|(_, s)| *s).fold(0.0, f64::max);
        scored
            .iter()
            .find(|(_, s)| best > 0.0 && *s >= best - self.wider_slack)
            .map_or(*grasp, |(w, _)| at(*w))
    }

    /// True when the fingertips of `grasp` reach `reach_per_width` of the object's width
    /// past the first point met, or the object ends before that: the pads close below the
    /// middle of what they hold, not only on its top. False also where the gate rules the
    /// grasp out (no point between the pads, a point in a finger or the palm).
    pub fn reaches_middle(&self, grasp: &Grasp, object: &GatePoints) -> bool {
        self.measure(grasp, object)
            .filter(|m| m.between > 0)
            .is_some_and(|m| {
                let depth = self.pad_depth[1] - m.first;
                depth >= self.reach_per_width * (m.x_hi - m.x_lo) || m.beyond_tips <= depth
            })
    }

    /// False when the object is more than `side_widening` wider along the closing axis
    /// beside the pads (within `side_band` of them across their width, over their depth,
    /// inside the opening) than between them, as `points` show it (world frame): the pads
    /// would close on a corner or the rim of a round section, which turns out sideways,
    /// instead of across the object. False also when nothing lies between the pads.
    pub fn holds_across(&self, grasp: &Grasp, points: &[Point3<f32>]) -> bool {
        let pad = self.pad_half_width;
        // The object's extent along the closing axis between the pads, and beside them on
        // either side.
        let mut spans = [(f64::INFINITY, f64::NEG_INFINITY); 3];
        for q in self.in_pad_slab(grasp, points, pad + self.side_band) {
            let k = match q.y {
                y if y.abs() <= pad => 0,
                y if y < 0.0 => 1,
                _ => 2,
            };
            spans[k] = (spans[k].0.min(q.x), spans[k].1.max(q.x));
        }
        let [held, left, right] = spans.map(|(lo, hi)| if hi >= lo { hi - lo } else { 0.0 });
        held > 0.0 && left.max(right) <= held + self.side_widening
    }

    /// True when each pad of `grasp` finds the object facing it (within `contact_band` of
    /// the object's extreme on its side along the closing axis, as `points` show it, world
    /// frame) at least `pad_contact` from the fingertips toward the palm, or half of the
    /// object's depth between the pads where that is less; false also when nothing lies
    /// between the pads.
    pub fn grips_with_both_pads(&self, grasp: &Grasp, points: &[Point3<f32>]) -> bool {
        let between: Vec<Point3<f64>> = self
            .in_pad_slab(grasp, points, self.pad_half_width)
            .collect();
        let Some(first) = between.iter().map(|q| q.z).reduce(f64::min) else {
            return false;
        };
        let lo = between.iter().map(|q| q.x).fold(f64::INFINITY, f64::min);
        let hi = between
            .iter()
            .map(|q| q.x)
            .fold(f64::NEG_INFINITY, f64::max);
        // The point nearest the palm facing each pad.
        let (mut near_lo, mut near_hi) = (f64::INFINITY, f64::INFINITY);
        for q in &between {
            if q.x <= lo + self.contact_band {
                near_lo = near_lo.min(q.z);
            }
            if q.x >= hi - self.contact_band {
                near_hi = near_hi.min(q.z);
            }
        }
        let tip = self.pad_depth[1];
        let needed = self.pad_contact.min(0.5 * (tip - first));
        tip - near_lo.max(near_hi) >= needed
    }

    /// `points` (world frame) in the frame of `grasp` that lie inside the opening along the
    /// closing axis, over the pads' depth, and within `half_width` of the pads' centre line
    /// across their width.
    fn in_pad_slab<'a>(
        &self,
        grasp: &Grasp,
        points: &'a [Point3<f32>],
        half_width: f64,
    ) -> impl Iterator<Item = Point3<f64>> + 'a {
        let inv = grasp.pose.inverse();
        let half = 0.5 * grasp.width;
        let [near, far] = self.pad_depth;
        points
            .iter()
            .map(move |p| inv * Point3::new(f64::from(p.x), f64::from(p.y), f64::from(p.z)))
            .filter(move |q| {
                q.z >= near && q.z <= far && q.x.abs() < half && q.y.abs() <= half_width
            })
    }

    /// How wide the object is between the pads of `grasp` along the closing axis, as its
    /// points show it (m): where the fingers should stop. None when no point lies between
    /// the pads or one lies inside a finger or the palm.
    pub fn object_width(&self, grasp: &Grasp, object: &GatePoints) -> Option<f64> {
        self.measure(grasp, object)
            .filter(|m| m.between > 0)
            .map(|m| m.x_hi - m.x_lo)
    }

    /// The points between the pads of `grasp`, or None when one lies inside a finger or the
    /// palm.
    fn measure(&self, grasp: &Grasp, object: &GatePoints) -> Option<PadContents> {
        // As a matrix and a vector: the quaternion's rotation costs twice the arithmetic, for
        // every point of the object and every grasp the refinement proposes.
        let inv = grasp.pose.inverse();
        let (r, t) = (inv.rotation.to_rotation_matrix(), inv.translation.vector);
        let r = r.matrix();
        let row = |i: usize| [r[(i, 0)], r[(i, 1)], r[(i, 2)], t[i]];
        let (rx, ry, rz) = (row(0), row(1), row(2));
        let half = 0.5 * grasp.width;
        let [near, far] = self.pad_depth;
        let pad = self.pad_half_width;
        // Each lane of a chunk keeps its own extremes, merged at the end (minima and maxima
        // do not depend on the order the points come in). Every point is turned and tested
        // without a branch, so the compiler runs a chunk's lanes side by side.
        let mut lanes = Lanes::new();
        let (mut xs, mut ys, mut inside) = ([0.0; CHUNK], [0.0; CHUNK], [false; CHUNK]);
        let chunks = object.x.chunks_exact(CHUNK);
        let chunks = chunks.zip(
            object
                .y
                .chunks_exact(CHUNK)
                .zip(object.z.chunks_exact(CHUNK)),
        );
        let mut edges = PadEdges::new(pad);
        // Where a point can count: the palm's box, or the pads' and fingers' slab from the
        // pads' near edge on (points beyond the fingertips count too).
        let reach = half + self.finger_thickness;
        let misses = |[bx, by, bz, radius]: [f64; 4]| {
            let at = |w: &[f64; 4]| w[0] * bx + w[1] * by + w[2] * bz + w[3];
            let (x, y, z) = (at(&rx).abs(), at(&ry).abs(), at(&rz));
            let palm = z <= -radius
                || z >= self.palm_depth + radius
                || x > 0.105 + radius
                || y > PALM_HALF_THICKNESS + radius;
            let fingers = z < near - radius || y > pad + radius || x > reach + radius;
            palm && fingers
        };
        for ((cx, (cy, cz)), ball) in chunks.zip(&object.balls) {
            if misses(*ball) {
                continue;
            }
            let turned = |w: &[f64; 4], out: &mut [f64; CHUNK]| {
                for k in 0..CHUNK {
                    out[k] = w[0] * cx[k] + w[1] * cy[k] + w[2] * cz[k] + w[3];
                }
            };
            let mut zs = [0.0; CHUNK];
            turned(&rx, &mut xs);
            turned(&ry, &mut ys);
            turned(&rz, &mut zs);
            let mut hits = false;
            let mut any = false;
            for k in 0..CHUNK {
                let (x, y, z) = (xs[k], ys[k], zs[k]);
                let (ax, ay) = (x.abs(), y.abs());
                let in_pads = (z >= near) & (z <= far) & (ay <= pad);
                let between = in_pads & (ax < half - 0.002);
                let beyond = (z > far) & (ay <= pad) & (ax < half);
                let in_finger = in_pads & (ax <= half + self.finger_thickness);
                let in_palm =
                    (z > 0.0) & (z < self.palm_depth) & (ax <= 0.105) & (ay <= PALM_HALF_THICKNESS);
                hits |= !between & !beyond & (in_finger | in_palm);
                any |= between;
                lanes.add(k, between, x, ay, z);
                lanes.beyond[k] = greater(lanes.beyond[k], if beyond { z - far } else { 0.0 });
                inside[k] = between;
            }
            if hits {
                return None;
            }
            if any {
                for k in (0..CHUNK).filter(|&k| inside[k]) {
                    edges.add(xs[k], ys[k]);
                }
            }
        }
        Some(lanes.merged(edges))
    }
}

/// The target's points as the gate reads them: each coordinate a column of f64, padded to
/// whole chunks with NaN, which no test of the gate passes. The points are ordered so that
/// each chunk holds neighbours (a median split along the longest side, down to a chunk), and
/// each chunk has a ball around its points: a grasp whose hand and finger space miss a
/// chunk's ball skips the chunk's points, which could not count. Made once per target cloud,
/// read for every grasp the planner proposes.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GatePoints {
    x: Vec<f64>,
    y: Vec<f64>,
    z: Vec<f64>,
    /// Each chunk's ball: centre and radius (−∞ for a chunk without a finite point).
    balls: Vec<[f64; 4]>,
}

impl GatePoints {
    /// `points` laid out for the gate.
    pub fn new(points: &[Point3<f32>]) -> Self {
        let mut order: Vec<usize> = (0..points.len()).collect();
        split_into_chunks(points, &mut order);
        let padded = points.len().div_ceil(CHUNK) * CHUNK;
        let column = |c: usize| {
            let mut v: Vec<f64> = order.iter().map(|&i| f64::from(points[i][c])).collect();
            v.resize(padded, f64::NAN);
            v
        };
        let (x, y, z) = (column(0), column(1), column(2));
        let balls = (0..padded / CHUNK)
            .map(|c| {
                let chunk = c * CHUNK..(c + 1) * CHUNK;
                let finite: Vec<[f64; 3]> = chunk
                    .map(|i| [x[i], y[i], z[i]])
                    .filter(|p| p.iter().all(|v| v.is_finite()))
                    .collect();
                if finite.is_empty() {
                    return [0.0, 0.0, 0.0, f64::NEG_INFINITY];
                }
                let mid = |k: usize| {
                    let (lo, hi) = finite
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                            (a.min(p[k]), b.max(p[k]))
                        });
                    0.5 * (lo + hi)
                };
                let centre = [mid(0), mid(1), mid(2)];
                let radius = finite
                    .iter()
                    .map(|p| {
                        (0..3)
                            .map(|k| (p[k] - centre[k]).powi(2))
                            .sum::<f64>()
                            .sqrt()
                    })
                    .fold(0.0, f64::max);
                // Rounding of the turned centre is covered many times over.
                [centre[0], centre[1], centre[2], radius + 1e-9]
            })
            .collect();
        Self { x, y, z, balls }
    }
}

/// Orders `order` (indices into `points`) so that each run of [`CHUNK`] holds neighbours:
/// split at a whole number of chunks near the median along the longest side, and again.
fn split_into_chunks(points: &[Point3<f32>], order: &mut [usize]) {
    if order.len() <= CHUNK {
        return;
    }
    let extent = |k: usize| {
        let (lo, hi) = order
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &i| {
                (a.min(points[i][k]), b.max(points[i][k]))
            });
        hi - lo
    };
    let (e0, e1, e2) = (extent(0), extent(1), extent(2));
    let axis = if e0 >= e1 && e0 >= e2 {
        0
    } else if e1 >= e2 {
        1
    } else {
        2
    };
    let at = order.len().div_ceil(CHUNK).div_ceil(2) * CHUNK;
    order.select_nth_unstable_by(at, |&a, &b| points[a][axis].total_cmp(&points[b][axis]));
    let (left, right) = order.split_at_mut(at);
    split_into_chunks(points, left);
    split_into_chunks(points, right);
}

/// The lesser of `a` and `b`, neither NaN: one instruction where `f64::min` also tests for
/// NaN.
#[inline(always)]
fn lesser(a: f64, b: f64) -> f64 {
    if b < a { b } else { a }
}

/// The greater of `a` and `b`, neither NaN.
#[inline(always)]
fn greater(a: f64, b: f64) -> f64 {
    if b > a { b } else { a }
}

/// Each chunk lane's share of what lies between the pads.
struct Lanes {
    between: [u32; CHUNK],
    first: [f64; CHUNK],
    x_lo: [f64; CHUNK],
    x_hi: [f64; CHUNK],
    off_centre_line: [f64; CHUNK],
    beyond: [f64; CHUNK],
}

impl Lanes {
    fn new() -> Self {
        Self {
            between: [0; CHUNK],
            first: [f64::INFINITY; CHUNK],
            x_lo: [f64::INFINITY; CHUNK],
            x_hi: [f64::NEG_INFINITY; CHUNK],
            off_centre_line: [f64::INFINITY; CHUNK],
            beyond: [0.0; CHUNK],
        }
    }

    /// Lane `k`'s point at `x`, |y| = `ay`, `z`, counted if it lies `between` the pads.
    #[inline(always)]
    fn add(&mut self, k: usize, between: bool, x: f64, ay: f64, z: f64) {
        let (inf, neg) = (f64::INFINITY, f64::NEG_INFINITY);
        self.between[k] += u32::from(between);
        self.first[k] = lesser(self.first[k], if between { z } else { inf });
        self.x_lo[k] = lesser(self.x_lo[k], if between { x } else { inf });
        self.x_hi[k] = greater(self.x_hi[k], if between { x } else { neg });
        self.off_centre_line[k] = lesser(self.off_centre_line[k], if between { ay } else { inf });
    }

    /// The lanes merged, with the pads' `edges`.
    fn merged(&self, edges: PadEdges) -> PadContents {
        let min = |v: &[f64; CHUNK]| v.iter().copied().fold(f64::INFINITY, f64::min);
        let max = |v: &[f64; CHUNK]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        PadContents {
            between: self.between.iter().map(|&n| n as usize).sum(),
            first: min(&self.first),
            x_lo: min(&self.x_lo),
            x_hi: max(&self.x_hi),
            off_centre_line: min(&self.off_centre_line),
            beyond_tips: max(&self.beyond).max(0.0),
            edges,
        }
    }
}

/// What lies between the pads: how many points, the first met along the approach, their
/// extent along the closing axis, the nearest to the pads' centre line, how far the object
/// goes on past the fingertips, and the edges facing the pads.
#[derive(Debug, PartialEq)]
struct PadContents {
    between: usize,
    first: f64,
    x_lo: f64,
    x_hi: f64,
    off_centre_line: f64,
    beyond_tips: f64,
    edges: PadEdges,
}

/// The object's nearest points to each pad in strips across the pads' width, each pad's
/// among the points on its side of the grasp's centre: where the object's face towards a pad
/// is flat and square to it, every strip meets it at the same x.
#[derive(Debug, PartialEq)]
struct PadEdges {
    half_width: f64,
    lo: [f64; Self::STRIPS],
    hi: [f64; Self::STRIPS],
}

impl PadEdges {
    const STRIPS: usize = 8;

    fn new(half_width: f64) -> Self {
        Self {
            half_width,
            lo: [f64::INFINITY; Self::STRIPS],
            hi: [f64::NEG_INFINITY; Self::STRIPS],
        }
    }

    /// Adds a point between the pads at (`x`, `y`) in the grasp's frame.
    fn add(&mut self, x: f64, y: f64) {
        let s = ((y + self.half_width) / (2.0 * self.half_width) * Self::STRIPS as f64).max(0.0)
            as usize;
        let s = s.min(Self::STRIPS - 1);
        if x < 0.0 {
            self.lo[s] = self.lo[s].min(x);
        } else {
            self.hi[s] = self.hi[s].max(x);
        }
    }

    /// The larger of the two edges' variation across the strips that hold points (m).
    fn spread(&self) -> f64 {
        let range = |v: &[f64; Self::STRIPS]| {
            let seen = v.iter().filter(|x| x.is_finite());
            let (lo, hi) = seen.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
            if hi >= lo { hi - lo } else { 0.0 }
        };
        range(&self.lo).max(range(&self.hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Isometry3, Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

    /// The visible top and two sides of a 4 × 4 cm box, 10 cm tall, on a 2 mm grid.
    fn box_points() -> Vec<Point3<f32>> {
        let mut pts = Vec::new();
        for i in 0..=20 {
            let a = -0.02 + 0.002 * i as f32;
            for j in 0..=20 {
                pts.push(Point3::new(a, -0.02 + 0.002 * j as f32, 0.1));
            }
            for k in 0..50 {
                let z = 0.002 * k as f32;
                pts.extend([Point3::new(a, -0.02, z), Point3::new(-0.02, a, z)]);
            }
        }
        pts
    }

    /// A top-down grasp over the box's centre, fingers closing along `yaw` from x.
    fn top_down(yaw: f64) -> Grasp {
        let z = -Vector3::z();
        let x = Vector3::new(yaw.cos(), yaw.sin(), 0.0);
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, z.cross(&x), z]));
        Grasp {
            pose: Isometry3::from_parts(
                Translation3::new(0.0, 0.0, 0.19),
                UnitQuaternion::from_rotation_matrix(&r),
            ),
            width: 0.08,
        }
    }

    /// A side grasp approaching along −y from (x, y, z), closing along x, the pads' width
    /// vertical.
    fn from_the_side(x: f64, y: f64, z: f64) -> Grasp {
        let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[
            Vector3::x(),
            Vector3::z(),
            -Vector3::y(),
        ]));
        Grasp {
            pose: Isometry3::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_rotation_matrix(&r),
            ),
            width: 0.08,
        }
    }

    #[test]
    fn pads_flat_on_the_faces_score_and_pads_on_the_corners_do_not() {
        let (q, pts) = (BetweenFingers::default(), box_points());
        let aligned = q.score(&top_down(0.0), &GatePoints::new(&pts));
        assert!(aligned > 0.5, "aligned {aligned}");
        let width = q
            .object_width(&top_down(0.0), &GatePoints::new(&pts))
            .unwrap();
        assert!(
            (width - 0.04).abs() < 0.003,
            "width between the pads {width}"
        );
        let slanted = q.score(&top_down(0.6), &GatePoints::new(&pts));
        assert!(slanted < 0.05, "slanted {slanted}");
        let across_a_corner = q.score(
            &top_down(std::f64::consts::FRAC_PI_4),
            &GatePoints::new(&pts),
        );
        assert!(across_a_corner < 0.05, "across a corner {across_a_corner}");
    }

    #[test]
    fn pads_that_only_graze_the_top_of_the_box_do_not_score() {
        // From the side, the pads' centre line at `height`, the box's top at 0.1 m with a few
        // points 2 mm above it (depth noise).
        let mut pts = box_points();
        pts.extend((0..=20).map(|i| Point3::new(-0.02 + 0.002 * i as f32, 0.0, 0.102)));
        let at = |height: f64| from_the_side(0.0, 0.1, height);
        let q = BetweenFingers::default();
        let across_the_side = q.score(&at(0.092), &GatePoints::new(&pts));
        assert!(across_the_side > 0.5, "across the side {across_the_side}");
        let grazing = q.score(&at(0.109), &GatePoints::new(&pts));
        assert_eq!(grazing, 0.0, "pads whose lower edge grazes the top");
    }

    #[test]
    fn fingertips_that_reach_only_the_top_millimetres_of_a_taller_box_do_not_score() {
        let (q, pts) = (BetweenFingers::default(), box_points());
        let mut grasp = top_down(0.0);
        // The fingertips 112 mm below the palm, the box's top at 0.1 m: 6 mm into it.
        grasp.pose.translation.z = 0.206;
        assert_eq!(q.score(&grasp, &GatePoints::new(&pts)), 0.0);
        grasp.pose.translation.z = 0.198;
        assert!(
            q.score(&grasp, &GatePoints::new(&pts)) > 0.2,
            "{}",
            q.score(&grasp, &GatePoints::new(&pts))
        );
        // A slab 6 mm thick that ends before the fingertips is held over all of it, and one
        // 8 mm thick over most of it.
        let slab: Vec<Point3<f32>> = box_points().into_iter().filter(|p| p.z >= 0.0955).collect();
        grasp.pose.translation.z = 0.206;
        assert!(
            q.score(&grasp, &GatePoints::new(&slab)) > 0.1,
            "{}",
            q.score(&grasp, &GatePoints::new(&slab))
        );
        let thicker: Vec<Point3<f32>> =
            box_points().into_iter().filter(|p| p.z >= 0.0915).collect();
        assert!(
            q.score(&grasp, &GatePoints::new(&thicker)) > 0.1,
            "{}",
            q.score(&grasp, &GatePoints::new(&thicker))
        );
    }

    #[test]
    fn only_fingertips_past_the_middle_of_what_they_hold_reach_it() {
        // A ball 6 cm across on the table, its points from 1 cm above the table up.
        let mut ball = Vec::new();
        for i in 0..40 {
            for j in 0..80 {
                let polar = std::f32::consts::PI * (i as f32 + 0.5) / 40.0;
                let azimuth = std::f32::consts::TAU * j as f32 / 80.0;
                let (s, c) = polar.sin_cos();
                let (x, y) = (0.03 * s * azimuth.cos(), 0.03 * s * azimuth.sin());
                let p = Point3::new(x, y, 0.03 + 0.03 * c);
                if p.z >= 0.01 {
                    ball.push(p);
                }
            }
        }
        let q = BetweenFingers::default();
        let reaches = |points: &[Point3<f32>], top: f64, depth: f64| {
            let mut grasp = top_down(0.0);
            grasp.pose.translation.z = top - depth + 0.112;
            let object = GatePoints::new(points);
            (q.reaches_middle(&grasp, &object), q.score(&grasp, &object))
        };
        // 15 mm below the ball's top the pads close above its middle and would squeeze it out
        // of the hand, though the gate passes them; 32 mm below they close past it.
        let (above, score) = reaches(&ball, 0.06, 0.015);
        assert!(!above && score > 0.0, "{above} {score}");
        assert!(reaches(&ball, 0.06, 0.032).0);
        // The 4 cm box 14 mm from its top, and 22 mm.
        assert!(!reaches(&box_points(), 0.1, 0.014).0);
        assert!(reaches(&box_points(), 0.1, 0.022).0);
        // A slab 6 mm thick that ends before the fingertips is held whole.
        let slab: Vec<Point3<f32>> = box_points().into_iter().filter(|p| p.z >= 0.0955).collect();
        assert!(reaches(&slab, 0.1, 0.012).0);
        // Nothing between the pads: nothing reached.
        assert!(!reaches(&box_points(), 0.3, 0.0).0);
    }

    #[test]
    fn pads_across_the_box_hold_it_and_pads_on_its_corner_do_not() {
        let (q, pts) = (BetweenFingers::default(), box_points());
        let mut grasp = top_down(0.0);
        grasp.pose.translation.z = 0.19;
        assert!(q.holds_across(&grasp, &pts));
        // Near the box's end, the pads' column 5 mm inside its −y side: nothing beside
        // the pads on that side, the same width on the other.
        grasp.pose.translation.y = -0.015;
        assert!(q.holds_across(&grasp, &pts));
        // The top of a wedge 10 cm tall, its sides at 45° to x, the apex at y = 0: pads at
        // the apex hold 2 cm of it, with 4 cm beside them.
        let wedge: Vec<Point3<f32>> = (0..=20)
            .flat_map(|j| {
                let y = 0.002 * j as f32;
                (-j..=j).map(move |i| Point3::new(0.002 * i as f32, y, 0.1))
            })
            .collect();
        let mut at_apex = top_down(0.0);
        at_apex.pose.translation = Vector3::new(0.0, 0.001, 0.19).into();
        assert!(!q.holds_across(&at_apex, &wedge));
        // Nothing between the pads.
        grasp.pose.translation.y = 0.2;
        assert!(!q.holds_across(&grasp, &pts));
    }

    #[test]
    fn pads_that_meet_the_box_with_one_fingertip_do_not_grip_it() {
        let (q, pts) = (BetweenFingers::default(), box_points());
        // Top-down, the fingertips 22 mm below the top: both pads face the box's sides.
        assert!(q.grips_with_both_pads(&top_down(0.0), &pts));
        // Tilted 27° about the pads' width from over the box's +x side, as a grasp that
        // reaches over a neighbour on its −x side: the far pad meets the −x edge of the top
        // with its tip alone. Its columns: closing axis, pads' width, approach.
        let r = Matrix3::new(
            -0.860, -0.275, -0.429, //
            -0.378, 0.910, 0.174, //
            0.342, 0.311, -0.886,
        );
        let tilted = |depth: f64| {
            let rotation = UnitQuaternion::from_matrix(&r);
            let approach = rotation * Vector3::z();
            Grasp {
                pose: Isometry3::from_parts(
                    (Vector3::new(0.0497, 0.0075, 0.1855) + depth * approach).into(),
                    rotation,
                ),
                width: 0.08,
            }
        };
        // The box lies between its pads, 37 mm of it along the closing axis.
        let held = q.object_width(&tilted(0.0), &GatePoints::new(&pts));
        assert!(held.is_some_and(|w| w > 0.03), "{held:?}");
        assert!(!q.grips_with_both_pads(&tilted(0.0), &pts));
        // The −x side unseen, as where a neighbour stands in front of it: the same.
        let unseen: Vec<Point3<f32>> = pts.iter().copied().filter(|p| p.x > -0.02).collect();
        assert!(!q.grips_with_both_pads(&tilted(0.0), &unseen));
        // 15 mm further along the approach both pads face the box over a centimetre.
        assert!(q.grips_with_both_pads(&tilted(0.015), &pts));
        assert!(q.grips_with_both_pads(&tilted(0.015), &unseen));
        // A slab 6 mm thick is gripped over its whole depth.
        let slab: Vec<Point3<f32>> = pts.iter().copied().filter(|p| p.z >= 0.0955).collect();
        let mut grasp = top_down(0.0);
        grasp.pose.translation.z = 0.1 - 0.012 + 0.112;
        assert!(q.grips_with_both_pads(&grasp, &slab));
        // Nothing between the pads.
        grasp.pose.translation.y = 0.2;
        assert!(!q.grips_with_both_pads(&grasp, &pts));
    }

    #[test]
    fn a_thin_wall_is_pinched_with_the_fingers_opened_little_more_than_the_wall() {
        // A 6 mm wall (a mug's, x from 0 to 6 mm), 6 cm tall and 4 cm long, seen from above
        // and from both sides, and the far wall of the mug's inside 5 cm beyond it.
        let mut pts = Vec::new();
        for j in 0..=20 {
            let y = -0.02 + 0.002 * j as f32;
            for i in 0..=3 {
                pts.push(Point3::new(0.002 * i as f32, y, 0.1));
            }
            for k in 0..30 {
                let z = 0.04 + 0.002 * k as f32;
                pts.extend([
                    Point3::new(0.0, y, z),
                    Point3::new(0.006, y, z),
                    Point3::new(0.055, y, z),
                ]);
            }
        }
        let q = BetweenFingers::default();
        let mut grasp = top_down(0.0);
        grasp.pose.translation.x = 0.003;
        assert_eq!(
            q.score(&grasp, &GatePoints::new(&pts)),
            0.0,
            "the open hand's finger hits the far wall"
        );
        let pinch = q.preshape(&grasp, &GatePoints::new(&pts));
        assert!(pinch.width <= 0.06, "opened to {}", pinch.width);
        assert!(
            q.score(&pinch, &GatePoints::new(&pts)) > 0.3,
            "{}",
            q.score(&pinch, &GatePoints::new(&pts))
        );
        // A box that the open hand grasps well keeps the open hand.
        let b = box_points();
        assert_eq!(q.preshape(&top_down(0.0), &GatePoints::new(&b)).width, 0.08);
    }

    #[test]
    fn a_side_grasp_reaching_past_a_cylinders_middle_scores() {
        // The near half of a standing cylinder (r = 3 cm) seen from +y, 1 mm apart.
        let mut pts = Vec::new();
        for a in 0..=180 {
            let t = (a as f32).to_radians();
            for k in 0..60 {
                pts.push(Point3::new(
                    0.03 * t.cos(),
                    0.03 * t.sin(),
                    0.002 * k as f32,
                ));
            }
        }
        // From the side at mid-height, pads 7–11.2 cm from the palm.
        let at = |depth: f64| from_the_side(0.0, depth, 0.06);
        let q = BetweenFingers::default();
        let past_the_middle = q.score(&at(0.1), &GatePoints::new(&pts));
        assert!(past_the_middle > 0.5, "past the middle {past_the_middle}");
    }

    /// The gate's definition point by point: what `measure` must find, however it runs.
    fn measured_point_by_point(
        q: &BetweenFingers,
        grasp: &Grasp,
        object: &[Point3<f32>],
    ) -> Option<PadContents> {
        let inv = grasp.pose.inverse();
        let (r, t) = (inv.rotation.to_rotation_matrix(), inv.translation.vector);
        let r = r.matrix();
        let half = 0.5 * grasp.width;
        let mut m = Lanes::new().merged(PadEdges::new(q.pad_half_width));
        for p in object {
            let p = [f64::from(p.x), f64::from(p.y), f64::from(p.z)];
            let c = |i: usize| r[(i, 0)] * p[0] + r[(i, 1)] * p[1] + r[(i, 2)] * p[2] + t[i];
            let (x, y, z) = (c(0), c(1), c(2));
            let (ax, ay) = (x.abs(), y.abs());
            let in_pads = z >= q.pad_depth[0] && z <= q.pad_depth[1] && ay <= q.pad_half_width;
            if in_pads && ax < half - 0.002 {
                m.between += 1;
                m.first = m.first.min(z);
                m.x_lo = m.x_lo.min(x);
                m.x_hi = m.x_hi.max(x);
                m.off_centre_line = m.off_centre_line.min(ay);
                m.edges.add(x, y);
            } else if z > q.pad_depth[1] && ay <= q.pad_half_width && ax < half {
                m.beyond_tips = m.beyond_tips.max(z - q.pad_depth[1]);
            } else if (in_pads && ax <= half + q.finger_thickness)
                || (z > 0.0 && z < q.palm_depth && ax <= 0.105 && ay <= PALM_HALF_THICKNESS)
            {
                return None;
            }
        }
        Some(m)
    }

    #[test]
    fn the_chunked_gate_finds_what_the_point_by_point_definition_finds() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        // 3 points short of whole chunks, so the padding is read too.
        let pts: Vec<Point3<f32>> = box_points().into_iter().take(2 * 16 * 31 - 3).collect();
        let gate_points = GatePoints::new(&pts);
        let q = BetweenFingers::default();
        let (mut open, mut hit) = (0, 0);
        for _ in 0..2000 {
            let mut grasp = top_down(rng.random_range(-3.2..3.2));
            let tilt = UnitQuaternion::from_euler_angles(
                rng.random_range(-0.6..0.6),
                rng.random_range(-0.6..0.6),
                0.0,
            );
            grasp.pose.rotation = tilt * grasp.pose.rotation;
            grasp.pose.translation.vector += Vector3::new(
                rng.random_range(-0.04..0.04),
                rng.random_range(-0.04..0.04),
                rng.random_range(-0.03..0.03),
            );
            grasp.width = rng.random_range(0.03..0.08);
            let expected = measured_point_by_point(&q, &grasp, &pts);
            open += usize::from(expected.as_ref().is_some_and(|m| m.between > 0));
            hit += usize::from(expected.is_none());
            assert_eq!(q.measure(&grasp, &gate_points), expected);
        }
        assert!(
            open > 100 && hit > 100,
            "{open} with points between, {hit} hit"
        );
    }
}
