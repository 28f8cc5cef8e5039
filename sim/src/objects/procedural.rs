//! Closed triangle meshes of the object categories, built from their dimensions: boxes, and
//! solids of revolution (cylinders, bottles, bowls, mugs) with an optional handle. Every mesh
//! stands on z = 0 with its axis along +z and outward-facing triangles.

use kinematics::collision::mesh::TriangleMesh;
use nalgebra::{Point3, Vector3};

/// Segments around a solid of revolution.
const SEGMENTS: usize = 32;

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
            for k in 0..SEGMENTS {
                let a = std::f64::consts::TAU * k as f64 / SEGMENTS as f64;
                mesh.vertices.push(Point3::new(r * a.cos(), r * a.sin(), z));
            }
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

/// A closed tube of radius `tube` along a half ring of radius `ring` in the x–z plane,
/// centred at `centre`, bulging towards +x: a mug's handle.
pub fn handle(centre: Vector3<f64>, ring: f64, tube: f64) -> TriangleMesh {
    const ALONG: usize = 16;
    const AROUND: usize = 12;
    let mut mesh = TriangleMesh::default();
    let frame = |t: f64| {
        // Path angle from −90° (bottom) to +90° (top).
        let a = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * t;
        let p = centre + Vector3::new(ring * a.cos(), 0.0, ring * a.sin());
        let normal = Vector3::new(a.cos(), 0.0, a.sin());
        (p, normal)
    };
    for i in 0..=ALONG {
        let (p, n) = frame(i as f64 / ALONG as f64);
        let b = Vector3::y();
        for k in 0..AROUND {
            let a = std::f64::consts::TAU * k as f64 / AROUND as f64;
            mesh.vertices
                .push(Point3::from(p + tube * (a.cos() * n + a.sin() * b)));
        }
    }
    let idx = |i: usize, k: usize| (i * AROUND + k % AROUND) as u32;
    for i in 0..ALONG {
        for k in 0..AROUND {
            let (a, b, c, d) = (idx(i, k), idx(i + 1, k), idx(i + 1, k + 1), idx(i, k + 1));
            mesh.triangles.push([a, b, c]);
            mesh.triangles.push([a, c, d]);
        }
    }
    // End caps.
    for i in [0, ALONG] {
        let (p, _) = frame(i as f64 / ALONG as f64);
        mesh.vertices.push(Point3::from(p));
        let c = (mesh.vertices.len() - 1) as u32;
        for k in 0..AROUND {
            let (a, b) = (idx(i, k), idx(i, k + 1));
            mesh.triangles
                .push(if i == 0 { [c, b, a] } else { [c, a, b] });
        }
    }
    mesh
}
