//! Force closure before physics: where the closing finger pads first meet an object, and
//! whether those contacts can resist every wrench — the Ferrari–Canny question, "is the
//! origin inside the convex hull of the contact wrenches, and how deep", with friction cones
//! linearized and soft-finger torsion, solved as one linear program with clarabel. A
//! candidate whose pads meet nothing, or whose contacts cannot resist some wrench, is ruled
//! out without a trial.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use kinematics::gripper::Grasp;
use nalgebra::{Isometry3, Point3, Vector3, Vector6};
use parry3d::query::{Ray, RayCast};
use parry3d::shape::{ConvexPolyhedron, Shape};

use super::sampler::perpendicular;

/// How the pads and contacts are modelled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosureConfig {
    /// Half-width of a pad across the closing plane, along the grasp's y (m).
    pub pad_half_width: f64,
    /// The pads' extent along the approach, from the palm (m).
    pub pad_depth: [f64; 2],
    /// Rays cast across a pad's width and along its depth (4.5 mm × 4.75 mm apart).
    pub rays: (usize, usize),
    /// How much farther than a pad's first touch a ray may meet the object and still count
    /// as a contact of that pad (m): the pads squeeze a little.
    pub contact_band: f64,
    /// Most contacts kept per pad (the patch's extremes).
    pub max_contacts: usize,
    /// Edges of each linearized friction cone.
    pub cone_edges: usize,
    /// Torsional friction of a soft finger, as a radius (m): a contact resists a moment
    /// about its normal up to this times its friction times its normal force.
    pub torsion_radius: f64,
    /// How much more friction than the contacts' the test grants them (≥ 1): the rays see
    /// a few points of what are compliant patches, so only grasps that fail even with this
    /// much more friction are ruled out.
    pub friction_margin: f64,
    /// Smallest depth of the origin inside the wrench hull (along every wrench axis, the
    /// torques scaled by the object's radius) for force closure.
    pub min_depth: f64,
}

impl Default for ClosureConfig {
    fn default() -> Self {
        Self {
            pad_half_width: 0.009,
            pad_depth: [0.072, 0.11],
            rays: (5, 9),
            contact_band: 0.0015,
            max_contacts: 4,
            cone_edges: 8,
            torsion_radius: 0.004,
            friction_margin: 1.5,
            min_depth: 1e-3,
        }
    }
}

/// One point where a pad touches the object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Where (object frame).
    pub point: Point3<f64>,
    /// The surface normal there, pointing into the object.
    pub normal: Vector3<f64>,
}

/// What the test finds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Closure {
    /// A contact of each pad sees the other inside its friction cone: two soft-finger
    /// contacts in force closure (Nguyen's condition), no program needed.
    Antipodal,
    /// The contacts resist every wrench; the depth of the origin inside their wrench hull
    /// (a lower bound of the Ferrari–Canny ε is depth / √6).
    Holds(f64),
    /// Nothing of the object lies between the pads: the fingers close on nothing.
    NoContact,
    /// The contacts cannot resist some wrench.
    Fails,
    /// The solver gave no answer: the test rules nothing out.
    Unknown,
}

/// An object as the test sees it: its convex pieces, centre of mass and radius.
#[derive(Debug, Clone)]
pub struct ClosureObject<'a> {
    pieces: &'a [ConvexPolyhedron],
    centre: Point3<f64>,
    radius: f64,
}

impl<'a> ClosureObject<'a> {
    /// The object made of `pieces` (its frame), of uniform density.
    pub fn new(pieces: &'a [ConvexPolyhedron]) -> Self {
        let (mut mass, mut moment) = (0.0, Vector3::zeros());
        for p in pieces {
            let m = p.mass_properties(1.0);
            mass += m.mass();
            moment += m.local_com.coords * m.mass();
        }
        let centre = Point3::from(moment / mass.max(1e-12));
        let radius = pieces
            .iter()
            .flat_map(|p| p.points().iter())
            .map(|q| (q - centre).norm())
            .fold(1e-3, f64::max);
        Self {
            pieces,
            centre,
            radius,
        }
    }

    /// True when some of the object lies in the box the pads sweep as they close.
    fn between_pads(&self, grasp: &Grasp, config: &ClosureConfig) -> bool {
        let half = Vector3::new(
            0.5 * grasp.width,
            config.pad_half_width,
            0.5 * (config.pad_depth[1] - config.pad_depth[0]),
        );
        let centre = 0.5 * (config.pad_depth[0] + config.pad_depth[1]);
        let swept = grasp.pose * nalgebra::Translation3::new(0.0, 0.0, centre);
        let cuboid = parry3d::shape::Cuboid::new(half);
        let at = Isometry3::identity();
        self.pieces
            .iter()
            .any(|p| parry3d::query::intersection_test(&swept, &cuboid, &at, p).unwrap_or(true))
    }

    /// Where a ray first meets the object, with the outward normal there.
    fn cast(&self, ray: &Ray, max: f64) -> Option<(f64, Vector3<f64>)> {
        let at = Isometry3::identity();
        self.pieces
            .iter()
            .filter_map(|p| p.cast_ray_and_get_normal(&at, ray, max, true))
            .map(|hit| (hit.time_of_impact, hit.normal))
            .min_by(|a, b| a.0.total_cmp(&b.0))
    }

    /// The contacts of each pad as the fingers of `grasp` (object frame) close: rays from
    /// each pad's face towards the other, the first touch and those within the band of it.
    pub fn contacts(&self, grasp: &Grasp, config: &ClosureConfig) -> [Vec<Contact>; 2] {
        let (ny, nz) = config.rays;
        let spread = |k: usize, n: usize, lo: f64, hi: f64| {
            if n <= 1 {
                0.5 * (lo + hi)
            } else {
                lo + (hi - lo) * k as f64 / (n - 1) as f64
            }
        };
        let half = 0.5 * grasp.width;
        let closing = grasp.pose.rotation * Vector3::x();
        [(-half, 1.0), (half, -1.0)].map(|(x, sign)| {
            let direction = closing * sign;
            let mut hits = Vec::with_capacity(ny * nz);
            for i in 0..ny {
                for j in 0..nz {
                    let y = spread(i, ny, -config.pad_half_width, config.pad_half_width);
                    let z = spread(j, nz, config.pad_depth[0], config.pad_depth[1]);
                    let origin = grasp.pose * Point3::new(x, y, z);
                    let ray = Ray::new(origin, direction);
                    if let Some((t, n)) = self.cast(&ray, grasp.width) {
                        hits.push(Hit {
                            travel: t,
                            y,
                            z,
                            contact: Contact {
                                point: ray.point_at(t),
                                normal: -n,
                            },
                        });
                    }
                }
            }
            let first = hits.iter().map(|h| h.travel).fold(f64::INFINITY, f64::min);
            hits.retain(|h| h.travel <= first + config.contact_band);
            extremes(&mut hits, config.max_contacts);
            hits.into_iter().map(|h| h.contact).collect()
        })
    }

    /// The force-closure test of `grasp` on the object, with contact friction `friction`.
    pub fn test(&self, grasp: &Grasp, friction: f64, config: &ClosureConfig) -> Closure {
        let friction = friction * config.friction_margin;
        let [left, right] = self.contacts(grasp, config);
        if left.is_empty() || right.is_empty() {
            // The rays may pass beside a thin part (a wire, a tube) that the pads still
            // meet: only an empty space between the pads is no contact for sure.
            return if self.between_pads(grasp, config) {
                Closure::Unknown
            } else {
                Closure::NoContact
            };
        }
        let cos = (1.0 / (1.0 + friction * friction)).sqrt();
        let within = |c: &Contact, towards: &Point3<f64>| {
            (towards - c.point).normalize().dot(&c.normal.normalize()) > cos
        };
        if left.iter().any(|a| {
            right
                .iter()
                .any(|b| within(a, &b.point) && within(b, &a.point))
        }) {
            return Closure::Antipodal;
        }
        // A flat pad presses along its own normal wherever the object meets it (the object's
        // facets near the first touch press into the compliant pad, not along their own
        // normals): the program tests the contacts' places, the antipodal test above their
        // surface normals.
        let axis = grasp.pose.rotation * Vector3::x();
        let pressed = |side: &[Contact], along: Vector3<f64>| -> Vec<Contact> {
            side.iter()
                .map(|c| Contact {
                    normal: along,
                    ..*c
                })
                .collect()
        };
        let (left, right) = (pressed(&left, axis), pressed(&right, -axis));
        let wrenches = self.wrenches(left.iter().chain(&right), friction, &axis, config);
        // A pinched object may turn about the line between the pads and still hang in the
        // hand: the torque about the closing axis need not be resisted.
        match hull_depth(&wrenches, 5) {
            Some(depth) if depth >= config.min_depth => Closure::Holds(depth),
            Some(_) => Closure::Fails,
            None => Closure::Unknown,
        }
    }

    /// The wrench generators of the contacts: each friction cone's edges (unit normal force)
    /// with plus and minus the torsion a soft finger resists, torques about the centre of
    /// mass divided by the object's radius; the force in the object's frame, the torque in a
    /// frame whose last axis is `axis` (the closing axis).
    fn wrenches<'c>(
        &self,
        contacts: impl Iterator<Item = &'c Contact>,
        friction: f64,
        axis: &Vector3<f64>,
        config: &ClosureConfig,
    ) -> Vec<Vector6<f64>> {
        let a3 = axis.normalize();
        let a1 = perpendicular(&a3);
        let a2 = a3.cross(&a1);
        let mut out = Vec::new();
        for c in contacts {
            let n = c.normal.normalize();
            let t1 = perpendicular(&n);
            let t2 = n.cross(&t1);
            let arm = c.point - self.centre;
            for k in 0..config.cone_edges {
                let a = std::f64::consts::TAU * k as f64 / config.cone_edges as f64;
                let f = n + friction * (t1 * a.cos() + t2 * a.sin());
                let torque = arm.cross(&f);
                for s in [1.0, -1.0] {
                    let twist = torque + n * (s * friction * config.torsion_radius);
                    let t = twist / self.radius;
                    out.push(Vector6::new(
                        f.x,
                        f.y,
                        f.z,
                        t.dot(&a1),
                        t.dot(&a2),
                        t.dot(&a3),
                    ));
                }
            }
        }
        out
    }
}

/// One ray's touch of a pad: how far the pad moved, where on the pad (y across, z along),
/// and the contact.
#[derive(Debug, Clone, Copy)]
struct Hit {
    travel: f64,
    y: f64,
    z: f64,
    contact: Contact,
}

/// Keeps at most `max` hits: those at the patch's extremes across and along the pad, then
/// the rest in order.
fn extremes(hits: &mut Vec<Hit>, max: usize) {
    if hits.len() <= max {
        return;
    }
    let keys: [fn(&Hit) -> f64; 4] = [|h| h.y + h.z, |h| -h.y - h.z, |h| h.y - h.z, |h| h.z - h.y];
    let mut kept: Vec<usize> = Vec::with_capacity(max);
    for key in keys {
        let k = (0..hits.len())
            .max_by(|&a, &b| key(&hits[a]).total_cmp(&key(&hits[b])))
            .expect("hits are not empty");
        if !kept.contains(&k) {
            kept.push(k);
        }
    }
    kept.extend(
        (0..hits.len())
            .filter(|k| !kept.contains(k))
            .collect::<Vec<_>>(),
    );
    kept.truncate(max);
    kept.sort_unstable();
    *hits = kept.iter().map(|&k| hits[k]).collect();
}

/// How deep the origin lies inside the convex hull of `wrenches` restricted to their first
/// `dims` components (≤ 6): the largest r such that r·e and −r·e lie in the hull for each of
/// those axes e (the hull then holds the ball of radius r/√dims about the origin, and no
/// ball wider than r). One LP over 2·dims convex combinations sharing r; None when the
/// solver gives no answer, a negative depth when the origin lies outside.
pub fn hull_depth(wrenches: &[Vector6<f64>], dims: usize) -> Option<f64> {
    let k = wrenches.len();
    let dims = dims.clamp(1, 6);
    if k == 0 {
        return Some(-1.0);
    }
    let directions = 2 * dims;
    const BOUND: f64 = 10.0;
    let per = dims + 1;
    let n = directions * k + 1;
    let eq_rows = directions * per;
    let rows = eq_rows + directions * k + 1;
    let (mut colptr, mut rowval, mut nzval) = (vec![0], Vec::new(), Vec::new());
    for d in 0..directions {
        for (j, w) in wrenches.iter().enumerate() {
            for i in 0..dims {
                if w[i] != 0.0 {
                    rowval.push(d * per + i);
                    nzval.push(w[i]);
                }
            }
            rowval.push(d * per + dims);
            nzval.push(1.0);
            rowval.push(eq_rows + d * k + j);
            nzval.push(-1.0);
            colptr.push(rowval.len());
        }
    }
    // r: −r·(±e_i) in each direction's equality rows, and r ≤ BOUND.
    for d in 0..directions {
        let sign = if d % 2 == 0 { 1.0 } else { -1.0 };
        rowval.push(d * per + d / 2);
        nzval.push(-sign);
    }
    rowval.push(rows - 1);
    nzval.push(1.0);
    colptr.push(rowval.len());
    let a = CscMatrix::new(rows, n, colptr, rowval, nzval);
    let mut b = vec![0.0; rows];
    for d in 0..directions {
        b[d * per + dims] = 1.0;
    }
    b[rows - 1] = BOUND;
    let mut q = vec![0.0; n];
    q[n - 1] = -1.0;
    let p = CscMatrix::zeros((n, n));
    let cones = [
        SupportedConeT::ZeroConeT(eq_rows),
        SupportedConeT::NonnegativeConeT(directions * k + 1),
    ];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(100)
        .build()
        .ok()?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, settings).ok()?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Some(solver.solution.x[n - 1]),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => Some(-1.0),
        _ => None,
    }
}

#[cfg(test)]
mod tests;
