//! The object families: seeded random shapes of each, sized so the Franka Hand can close on
//! them somewhere (some width under 8 cm), and the generalization split — whole families
//! held out of training, so that evaluation can tell shapes the networks saw from shapes
//! they never did.

use nalgebra::{UnitQuaternion, Vector3};
use rand::Rng;

use super::shapes::{Bump, Part, Primitive};
use super::spec::MeshSpec;

/// A family of procedural objects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// Boxes.
    Box,
    /// Cylinders (cans).
    Cylinder,
    /// Bottles.
    Bottle,
    /// Bowls: thin walls.
    Bowl,
    /// Mugs: thin walls and a handle.
    Mug,
    /// Superquadrics over a wide range of exponents: from boxes with rounded edges through
    /// ellipsoids to diamonds.
    Superquadric,
    /// Convex hulls of random points.
    Polytope,
    /// Unions of two to four boxes, cylinders and ellipsoids (Tobin et al. 2018).
    Union,
    /// Extruded polygons: L, T and U shapes, thin plates, rings, stars, convex polygons.
    Extrusion,
    /// Spheres displaced by smooth low-frequency bumps (held out of training).
    Blob,
    /// Tori (held out of training).
    Torus,
}

impl Family {
    /// Every family.
    pub const ALL: [Family; 11] = [
        Family::Box,
        Family::Cylinder,
        Family::Bottle,
        Family::Bowl,
        Family::Mug,
        Family::Superquadric,
        Family::Polytope,
        Family::Union,
        Family::Extrusion,
        Family::Blob,
        Family::Torus,
    ];

    /// The families no network is trained on: evaluation reports them apart.
    pub const HELD_OUT: [Family; 2] = [Family::Blob, Family::Torus];

    /// The families the training data is drawn from.
    pub fn training() -> Vec<Family> {
        Self::ALL.into_iter().filter(|f| !f.is_held_out()).collect()
    }

    /// True for a family held out of training.
    pub fn is_held_out(self) -> bool {
        Self::HELD_OUT.contains(&self)
    }

    /// The family's name, as scene files tag its shapes.
    pub fn name(self) -> &'static str {
        match self {
            Family::Box => "box",
            Family::Cylinder => "cylinder",
            Family::Bottle => "bottle",
            Family::Bowl => "bowl",
            Family::Mug => "mug",
            Family::Superquadric => "superquadric",
            Family::Polytope => "polytope",
            Family::Union => "union",
            Family::Extrusion => "extrusion",
            Family::Blob => "blob",
            Family::Torus => "torus",
        }
    }

    /// The family called `name`.
    pub fn from_name(name: &str) -> Option<Family> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }

    /// The families a comma-separated list names: `all`, `training`, `held-out`, or family
    /// names; the error names the first unknown one and lists the valid names.
    pub fn parse_list(list: &str) -> Result<Vec<Family>, String> {
        let mut out = Vec::new();
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let add: Vec<Family> = match name {
                "all" => Self::ALL.to_vec(),
                "training" => Self::training(),
                "held-out" => Self::HELD_OUT.to_vec(),
                _ => vec![Self::from_name(name).ok_or_else(|| {
                    format!(
                        "unknown family {name:?}: one of all, training, held-out, {}",
                        Self::ALL.map(Family::name).join(", ")
                    )
                })?],
            };
            for f in add {
                if !out.contains(&f) {
                    out.push(f);
                }
            }
        }
        if out.is_empty() {
            return Err("no family named".into());
        }
        Ok(out)
    }

    /// A seeded random object of this family.
    pub fn sample(self, rng: &mut impl Rng) -> MeshSpec {
        match self {
            Family::Box => MeshSpec::Box {
                size: [u(rng, 0.03, 0.075), u(rng, 0.03, 0.075), u(rng, 0.03, 0.14)],
            },
            Family::Cylinder => MeshSpec::Cylinder {
                radius: u(rng, 0.02, 0.037),
                height: u(rng, 0.05, 0.14),
            },
            Family::Bottle => {
                let radius = u(rng, 0.025, 0.037);
                MeshSpec::Bottle {
                    radius,
                    height: u(rng, 0.12, 0.22),
                    neck_radius: u(rng, 0.009, 0.015),
                    neck_height: u(rng, 0.025, 0.045),
                }
            }
            Family::Bowl => MeshSpec::Bowl {
                radius: u(rng, 0.05, 0.075),
                height: u(rng, 0.04, 0.065),
                thickness: u(rng, 0.004, 0.008),
            },
            Family::Mug => MeshSpec::Mug {
                radius: u(rng, 0.035, 0.045),
                height: u(rng, 0.08, 0.11),
                thickness: u(rng, 0.004, 0.007),
            },
            Family::Superquadric => MeshSpec::Superquadric {
                axes: graspable_axes(rng, 0.012, 0.06),
                exponents: [u(rng, 0.2, 1.9), u(rng, 0.2, 1.9)],
            },
            Family::Polytope => {
                let axes = graspable_axes(rng, 0.015, 0.06);
                let n = rng.random_range(6..=16);
                let points = (0..n)
                    .map(|_| {
                        let d = direction(rng);
                        let r = u(rng, 0.75, 1.0);
                        [0, 1, 2].map(|k| axes[k] * d[k] * r)
                    })
                    .collect();
                MeshSpec::Polytope { points }
            }
            Family::Union => MeshSpec::Union {
                parts: union_parts(rng),
            },
            Family::Extrusion => extrusion(rng),
            Family::Blob => {
                let bumps = (0..rng.random_range(2..=6))
                    .map(|_| Bump {
                        direction: direction(rng).into(),
                        amplitude: u(rng, -0.3, 0.4),
                        sharpness: u(rng, 1.5, 5.0),
                    })
                    .collect();
                let mut stretch = [u(rng, 0.7, 1.4), u(rng, 0.7, 1.4), u(rng, 0.7, 1.4)];
                let radius = u(rng, 0.02, 0.04);
                // Narrow enough across one axis for the hand (bumps raise it by at most 40 %).
                let narrow = rng.random_range(0..3);
                stretch[narrow] = stretch[narrow].min(0.024 / radius);
                MeshSpec::Blob {
                    radius,
                    stretch,
                    bumps,
                }
            }
            Family::Torus => MeshSpec::Torus {
                ring: u(rng, 0.025, 0.05),
                tube: u(rng, 0.006, 0.016),
            },
        }
    }
}

/// A uniform draw from [lo, hi).
fn u(rng: &mut impl Rng, lo: f64, hi: f64) -> f64 {
    rng.random_range(lo..hi)
}

/// A uniform random unit vector.
fn direction(rng: &mut impl Rng) -> Vector3<f64> {
    let z = u(rng, -1.0, 1.0);
    let phi = u(rng, 0.0, std::f64::consts::TAU);
    let s = (1.0 - z * z).sqrt();
    Vector3::new(s * phi.cos(), s * phi.sin(), z)
}

/// Semi-axes in [lo, hi) each, one of them under 3.5 cm so the hand fits across it.
fn graspable_axes(rng: &mut impl Rng, lo: f64, hi: f64) -> [f64; 3] {
    let mut axes = [u(rng, lo, hi), u(rng, lo, hi), u(rng, lo, hi)];
    let narrow = rng.random_range(0..3);
    axes[narrow] = axes[narrow].min(u(rng, lo, 0.035));
    axes
}

/// A uniform random unit quaternion as x, y, z, w.
fn random_quaternion(rng: &mut impl Rng) -> [f64; 4] {
    let axis = nalgebra::Unit::new_normalize(direction(rng));
    let q = UnitQuaternion::from_axis_angle(&axis, u(rng, 0.0, std::f64::consts::PI));
    [q.i, q.j, q.k, q.w]
}

/// Two to four primitives, each centred inside the previous one's reach so they fuse.
fn union_parts(rng: &mut impl Rng) -> Vec<Part> {
    let n = rng.random_range(2..=4);
    let mut parts: Vec<Part> = Vec::with_capacity(n);
    for _ in 0..n {
        let shape = match rng.random_range(0..3) {
            0 => Primitive::Box {
                size: [u(rng, 0.015, 0.05), u(rng, 0.015, 0.05), u(rng, 0.02, 0.09)],
            },
            1 => Primitive::Cylinder {
                radius: u(rng, 0.008, 0.025),
                height: u(rng, 0.02, 0.09),
            },
            _ => Primitive::Ellipsoid {
                axes: [
                    u(rng, 0.008, 0.025),
                    u(rng, 0.008, 0.025),
                    u(rng, 0.012, 0.045),
                ],
            },
        };
        let position = match parts.last() {
            None => [0.0; 3],
            Some(prev) => {
                // Half to nine tenths of the way from the previous part's centre to its hull.
                let points = prev.points();
                let p = points[rng.random_range(0..points.len())];
                let c = Vector3::from(prev.position);
                let at = c + (p.coords - c) * u(rng, 0.5, 0.9);
                [at.x, at.y, at.z]
            }
        };
        parts.push(Part {
            shape,
            position,
            quaternion: random_quaternion(rng),
        });
    }
    parts
}

/// One extruded shape: an L, T or U, a thin plate, a ring, a star or a convex polygon.
fn extrusion(rng: &mut impl Rng) -> MeshSpec {
    let w = u(rng, 0.015, 0.035); // an arm's width
    let rect = |x0: f64, y0: f64, x1: f64, y1: f64| vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
    let (parts, height) = match rng.random_range(0..6) {
        // L: a foot and an upright, meeting edge to edge at (w, w)–(0, w).
        0 => {
            let (a, b) = (u(rng, 0.05, 0.12), u(rng, 0.05, 0.12));
            (
                vec![
                    vec![[0.0, 0.0], [a, 0.0], [a, w], [w, w], [0.0, w]],
                    rect(0.0, w, w, b),
                ],
                u(rng, 0.02, 0.06),
            )
        }
        // T: a bar across the top of a stem.
        1 => {
            let (a, b) = (u(rng, 0.06, 0.12), u(rng, 0.04, 0.1));
            let h = 0.5 * w;
            (
                vec![
                    rect(-h, 0.0, h, b),
                    vec![
                        [-0.5 * a, b],
                        [-h, b],
                        [h, b],
                        [0.5 * a, b],
                        [0.5 * a, b + w],
                        [-0.5 * a, b + w],
                    ],
                ],
                u(rng, 0.02, 0.06),
            )
        }
        // U: a base and two arms.
        2 => {
            let (a, b) = (u(rng, 0.06, 0.12).max(2.0 * w + 0.02), u(rng, 0.04, 0.1));
            (
                vec![
                    vec![[0.0, 0.0], [a, 0.0], [a, w], [a - w, w], [w, w], [0.0, w]],
                    rect(0.0, w, w, w + b),
                    rect(a - w, w, a, w + b),
                ],
                u(rng, 0.02, 0.06),
            )
        }
        // A thin plate, lying flat (thick enough for the fingertips to reach under its top).
        3 => (
            vec![rect(0.0, 0.0, u(rng, 0.05, 0.14), u(rng, 0.04, 0.1))],
            u(rng, 0.012, 0.025),
        ),
        // A polygonal ring: trapezoids around a hole.
        4 => {
            let n = rng.random_range(6..=12);
            let outer = u(rng, 0.03, 0.06);
            let inner = outer - u(rng, 0.008, 0.02);
            let at = |r: f64, k: usize| {
                // The same corner, bit for bit, for both trapezoids that share it.
                let a = std::f64::consts::TAU * (k % n) as f64 / n as f64;
                [r * a.cos(), r * a.sin()]
            };
            (
                (0..n)
                    .map(|k| {
                        vec![
                            at(inner, k),
                            at(outer, k),
                            at(outer, k + 1),
                            at(inner, k + 1),
                        ]
                    })
                    .collect(),
                u(rng, 0.01, 0.05),
            )
        }
        // A star (or, with no spikes, a random convex polygon), fanned from its centre.
        _ => {
            let n = rng.random_range(5..=9);
            let spiky = rng.random_bool(0.5);
            let r0 = u(rng, 0.02, 0.04);
            let radii: Vec<f64> = (0..n)
                .map(|k| {
                    if spiky && k % 2 == 1 {
                        r0 * u(rng, 0.4, 0.7)
                    } else {
                        r0 * u(rng, 0.85, 1.15)
                    }
                })
                .collect();
            let corners: Vec<[f64; 2]> = (0..n)
                .map(|k| {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    [radii[k] * a.cos(), radii[k] * a.sin()]
                })
                .collect();
            let parts = (0..n)
                .map(|k| vec![[0.0, 0.0], corners[k], corners[(k + 1) % n]])
                .collect();
            (parts, u(rng, 0.015, 0.06))
        }
    };
    MeshSpec::Extrusion { parts, height }
}

impl MeshSpec {
    /// The shape's kind as scene files name it: its family's name, or `obj`.
    pub fn kind(&self) -> &'static str {
        self.family().map_or("obj", Family::name)
    }

    /// The family of a procedural shape; None for an OBJ mesh.
    pub fn family(&self) -> Option<Family> {
        Some(match self {
            MeshSpec::Box { .. } => Family::Box,
            MeshSpec::Cylinder { .. } => Family::Cylinder,
            MeshSpec::Bottle { .. } => Family::Bottle,
            MeshSpec::Bowl { .. } => Family::Bowl,
            MeshSpec::Mug { .. } => Family::Mug,
            MeshSpec::Superquadric { .. } => Family::Superquadric,
            MeshSpec::Blob { .. } => Family::Blob,
            MeshSpec::Polytope { .. } => Family::Polytope,
            MeshSpec::Union { .. } => Family::Union,
            MeshSpec::Extrusion { .. } => Family::Extrusion,
            MeshSpec::Torus { .. } => Family::Torus,
            MeshSpec::Obj { .. } => return None,
        })
    }
}
