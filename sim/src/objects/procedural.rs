//! Closed triangle meshes of the object categories, built from their dimensions: boxes, and
//! solids of revolution (cylinders, bottles, bowls, mugs) with an optional handle. Every mesh
//! stands on z = 0 with its axis along +z and outward-facing triangles. The same geometry as
//! exact convex pieces for the physics.

use kinematics::collision::mesh::TriangleMesh;
use nalgebra::{Point3, Vector3};

/// Segments around a solid of revolution.
const SEGMENTS: usize = 32;

/// Segments along a handle's path.
const HANDLE_ALONG: usize = 16;

/// Vertices around a handle's tube.
const HANDLE_AROUND: usize = 12;

/// A solid of revolution: the outline its mesh is swept from, convex regions of the same
/// (radius, height) half-plane whose union is the outline's inside (for exact convex pieces),
/// and an optional handle.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// The outline, as [`lathe`] takes it.
    pub outline: Vec<(f64, f64)>,
    /// Convex regions (radius, height), each given by its corners.
    pub parts: Vec<Vec<(f64, f64)>>,
    /// A handle on the side.
    pub handle: Option<Handle>,
}

impl Profile {
    /// The closed mesh: the outline swept about z, and the handle.
    pub fn mesh(&self) -> TriangleMesh {
        let mut mesh = lathe(&self.outline);
        if let Some(h) = &self.handle {
            merge(&mut mesh, &h.mesh());
        }
        mesh
    }

    /// The convex pieces, each as the points it is the hull of: the parts swept about z
    /// ([`revolved_pieces`]) and the handle's segments ([`Handle::pieces`]).
    pub fn pieces(&self) -> Vec<Vec<Point3<f64>>> {
        let mut pieces: Vec<Vec<Point3<f64>>> =
            self.parts.iter().flat_map(|p| revolved_pieces(p)).collect();
        if let Some(h) = &self.handle {
            pieces.extend(h.pieces());
        }
        pieces
    }
}

/// A mug's handle: a closed tube of radius `tube` along a half ring of radius `ring` in the
/// x–z plane, centred at `centre`, bulging towards +x.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Handle {
    /// Centre of the half ring.
    pub centre: Vector3<f64>,
    /// Radius of the half ring (m).
    pub ring: f64,
    /// Radius of the tube (m).
    pub tube: f64,
}

/// The point at radius `r`, height `z` and angle `k` lathe segments about z.
fn turned(r: f64, z: f64, k: usize) -> Point3<f64> {
    let a = std::f64::consts::TAU * k as f64 / SEGMENTS as f64;
    Point3::new(r * a.cos(), r * a.sin(), z)
}

/// The convex pieces of the solid swept by the convex region `part` (radius, height), each
/// as the points it is the hull of: the whole swept solid when the region reaches the axis,
/// else one wedge per lathe segment. Their points are the lathe's, so each piece's faces are
/// the mesh's facets and the pieces fill the mesh exactly.
pub fn revolved_pieces(part: &[(f64, f64)]) -> Vec<Vec<Point3<f64>>> {
    let ring = |k: usize| {
        part.iter()
            .map(move |&(r, z)| turned(r, z, k))
            .collect::<Vec<_>>()
    };
    if part.iter().any(|&(r, _)| r.abs() < 1e-12) {
        return vec![(0..SEGMENTS).flat_map(ring).collect()];
    }
    (0..SEGMENTS)
        .map(|k| ring(k).into_iter().chain(ring(k + 1)).collect())
        .collect()
}

/// A box of size `sx × sy × sz` standing on z = 0, centred on the z axis.
pub fn box_mesh(sx: f64, sy: f64, sz: f64) -> TriangleMesh {
    let (hx, hy) = (0.5 * sx, 0.5 * sy);
    let vertices: Vec<Point3<f64>> = (0..8)
        .map(|i| {
            Point3::new(
                if i & 1 == 0 { -hx } else { hx },
                if i & 2 == 0 { -hy } else { hy },
                if i & 4 == 0 { 0.0 } else { sz },
            )
        })
        .collect();
    let quads = [
        [0, 2, 3, 1], // bottom (−z)
        [4, 5, 7, 6], // top (+z)
        [0, 1, 5, 4], // −y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // −x
        [1, 3, 7, 5], // +x
    ];
    let mut triangles = Vec::with_capacity(12);
    for q in quads {
        triangles.push([q[0], q[1], q[2]]);
        triangles.push([q[0], q[2], q[3]]);
    }
    TriangleMesh {
        vertices,
        triangles,
    }
}

/// The solid swept by rotating `profile` (radius, height) about z. The profile runs from a
/// point on the axis to a point on the axis, counter-clockwise seen with the axis on the
/// left (outside first), so the surface is closed and faces outward.
pub fn lathe(profile: &[(f64, f64)]) -> TriangleMesh {
    let mut mesh = TriangleMesh::default();
    // Ring index per profile point; points on the axis get a single vertex.
    let mut rings: Vec<Vec<u32>> = Vec::with_capacity(profile.len());
    for &(r, z) in profile {
        if r.abs() < 1e-12 {
            mesh.vertices.push(Point3::new(0.0, 0.0, z));
            rings.push(vec![(mesh.vertices.len() - 1) as u32; SEGMENTS]);
        } else {
            let first = mesh.vertices.len() as u32;
            mesh.vertices.extend((0..SEGMENTS).map(|k| turned(r, z, k)));
            rings.push((first..first + SEGMENTS as u32).collect());
        }
    }
    for w in rings.windows(2) {
        let (lo, hi) = (&w[0], &w[1]);
        for k in 0..SEGMENTS {
            let n = (k + 1) % SEGMENTS;
            let (a, b, c, d) = (lo[k], lo[n], hi[n], hi[k]);
            if a != b {
                mesh.triangles.push([a, b, c]);
            }
            if c != d {
                mesh.triangles.push([a, c, d]);
            }
        }
    }
    mesh
}

/// Appends `other` to `mesh`.
pub fn merge(mesh: &mut TriangleMesh, other: &TriangleMesh) {
    let base = mesh.vertices.len() as u32;
    mesh.vertices.extend_from_slice(&other.vertices);
    mesh.triangles
        .extend(other.triangles.iter().map(|t| t.map(|i| i + base)));
}

impl Handle {
    /// The rings of the tube, from its bottom end to its top end, with each ring's centre.
    fn rings(&self) -> Vec<(Point3<f64>, Vec<Point3<f64>>)> {
        (0..=HANDLE_ALONG)
            .map(|i| {
                // Path angle from −90° (bottom) to +90° (top).
                let a = -std::f64::consts::FRAC_PI_2
                    + std::f64::consts::PI * i as f64 / HANDLE_ALONG as f64;
                let p = self.centre + Vector3::new(self.ring * a.cos(), 0.0, self.ring * a.sin());
                let n = Vector3::new(a.cos(), 0.0, a.sin());
                let b = Vector3::y();
                let around = (0..HANDLE_AROUND)
                    .map(|k| {
                        let t = std::f64::consts::TAU * k as f64 / HANDLE_AROUND as f64;
                        Point3::from(p + self.tube * (t.cos() * n + t.sin() * b))
                    })
                    .collect();
                (Point3::from(p), around)
            })
            .collect()
    }

    /// The convex pieces, each as the points it is the hull of: one per segment along the
    /// path, the hull of the segment's two rings.
    pub fn pieces(&self) -> Vec<Vec<Point3<f64>>> {
        self.rings()
            .windows(2)
            .map(|w| w[0].1.iter().chain(&w[1].1).copied().collect())
            .collect()
    }

    /// The closed, outward-facing mesh of the tube with its end caps.
    pub fn mesh(&self) -> TriangleMesh {
        let rings = self.rings();
        let mut mesh = TriangleMesh::default();
        for (_, around) in &rings {
            mesh.vertices.extend_from_slice(around);
        }
        let idx = |i: usize, k: usize| (i * HANDLE_AROUND + k % HANDLE_AROUND) as u32;
        for i in 0..HANDLE_ALONG {
            for k in 0..HANDLE_AROUND {
                // Along the path, then around the tube: (along × around) faces inward, so
                // the triangles run the other way.
                let (a, b, c, d) = (idx(i, k), idx(i + 1, k), idx(i + 1, k + 1), idx(i, k + 1));
                mesh.triangles.push([a, c, b]);
                mesh.triangles.push([a, d, c]);
            }
        }
        // End caps.
        for i in [0, HANDLE_ALONG] {
            mesh.vertices.push(rings[i].0);
            let c = (mesh.vertices.len() - 1) as u32;
            for k in 0..HANDLE_AROUND {
                let (a, b) = (idx(i, k), idx(i, k + 1));
                mesh.triangles
                    .push(if i == 0 { [c, b, a] } else { [c, a, b] });
            }
        }
        mesh
    }
}
