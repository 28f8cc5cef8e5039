//! Meshes and exact convex pieces of the wider object families: superquadrics, smooth
//! blobs, convex polytopes, unions of primitives, extruded polygons and tori. Each shape is
//! centred on its frame's origin (the tori and extrusions stand on z = 0), with
//! outward-facing triangles; its convex pieces are given as the point sets they are the
//! hulls of.

use kinematics::collision::mesh::TriangleMesh;
use nalgebra::{Point3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use super::procedural::{Profile, merge};

/// Steps of a superquadric's or an ellipsoid's parametric grid, in latitude and longitude.
const GRID: (usize, usize) = (16, 32);

/// Subdivisions of the icosahedron a blob's surface is built on (20 · 4^k triangles).
const BLOB_SUBDIVISIONS: usize = 3;

/// Segments of a torus's tube cross-section.
const TUBE_SEGMENTS: usize = 12;

/// The closed, outward-facing mesh of the convex hull of `points`; None when they span no
/// volume.
pub fn hull_mesh(points: &[Point3<f64>]) -> Option<TriangleMesh> {
    let (vertices, mut triangles) = parry3d::transformation::try_convex_hull(points).ok()?;
    if triangles.len() < 4 {
        return None;
    }
    let centre =
        vertices.iter().fold(Vector3::zeros(), |a, v| a + v.coords) / vertices.len() as f64;
    let mut volume = 0.0;
    for t in &mut triangles {
        let [a, b, c] = t.map(|i| vertices[i as usize].coords - centre);
        let v = a.dot(&b.cross(&c));
        if v < 0.0 {
            t.swap(1, 2);
        }
        volume += v.abs() / 6.0;
    }
    let extent = vertices
        .iter()
        .map(|v| (v.coords - centre).norm())
        .fold(0.0, f64::max);
    // Flat: no volume worth the name against the points' extent.
    if volume < 1e-6 * extent.powi(3) {
        return None;
    }
    Some(TriangleMesh {
        vertices,
        triangles,
    })
}

/// `x` raised to `e` with its sign kept.
fn signed_pow(x: f64, e: f64) -> f64 {
    x.signum() * x.abs().powf(e)
}

/// Points on the surface of the superquadric with semi-axes `axes` and exponents
/// `[ε1, ε2]` (latitude, longitude): on a parametric grid, poles included.
pub fn superquadric_points(axes: [f64; 3], exponents: [f64; 2]) -> Vec<Point3<f64>> {
    let (rows, cols) = GRID;
    let mut points = vec![
        Point3::new(0.0, 0.0, -axes[2]),
        Point3::new(0.0, 0.0, axes[2]),
    ];
    for i in 1..rows {
        let eta = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * i as f64 / rows as f64;
        for j in 0..cols {
            let omega = std::f64::consts::TAU * j as f64 / cols as f64;
            let (ce, se) = (
                signed_pow(eta.cos(), exponents[0]),
                signed_pow(eta.sin(), exponents[0]),
            );
            points.push(Point3::new(
                axes[0] * ce * signed_pow(omega.cos(), exponents[1]),
                axes[1] * ce * signed_pow(omega.sin(), exponents[1]),
                axes[2] * se,
            ));
        }
    }
    points
}

/// A smooth raised or lowered patch on a blob's sphere.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bump {
    /// Where on the sphere it is centred (any length but zero).
    pub direction: [f64; 3],
    /// How much it raises (> 0) or lowers (< 0) the radius there, as a share of it.
    pub amplitude: f64,
    /// How narrow it is: the height falls as exp(sharpness · (cos θ − 1)) at θ from its centre.
    pub sharpness: f64,
}

/// The icosahedron's vertices and faces.
fn icosahedron() -> (Vec<Vector3<f64>>, Vec<[usize; 3]>) {
    let p = (1.0 + 5f64.sqrt()) / 2.0;
    let v = [
        (-1.0, p, 0.0),
        (1.0, p, 0.0),
        (-1.0, -p, 0.0),
        (1.0, -p, 0.0),
        (0.0, -1.0, p),
        (0.0, 1.0, p),
        (0.0, -1.0, -p),
        (0.0, 1.0, -p),
        (p, 0.0, -1.0),
        (p, 0.0, 1.0),
        (-p, 0.0, -1.0),
        (-p, 0.0, 1.0),
    ]
    .map(|(x, y, z)| Vector3::new(x, y, z).normalize())
    .to_vec();
    let f = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    (v, f)
}

/// The unit sphere as a subdivided icosahedron: vertex directions, and triangles grouped by
/// the icosahedron face they subdivide.
fn icosphere(subdivisions: usize) -> (Vec<Vector3<f64>>, Vec<Vec<[u32; 3]>>) {
    let (mut vertices, faces) = icosahedron();
    let mut midpoints = std::collections::HashMap::new();
    let mut midpoint = |a: u32, b: u32, vertices: &mut Vec<Vector3<f64>>| -> u32 {
        *midpoints.entry((a.min(b), a.max(b))).or_insert_with(|| {
            vertices.push((vertices[a as usize] + vertices[b as usize]).normalize());
            (vertices.len() - 1) as u32
        })
    };
    let mut groups = Vec::with_capacity(faces.len());
    for f in faces {
        let mut triangles = vec![f.map(|i| i as u32)];
        for _ in 0..subdivisions {
            let mut finer = Vec::with_capacity(triangles.len() * 4);
            for [a, b, c] in triangles {
                let ab = midpoint(a, b, &mut vertices);
                let bc = midpoint(b, c, &mut vertices);
                let ca = midpoint(c, a, &mut vertices);
                finer.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
            }
            triangles = finer;
        }
        groups.push(triangles);
    }
    (vertices, groups)
}

/// A blob: the sphere of `radius` raised and lowered by `bumps` (its radius never under a
/// third of `radius`), then stretched along x, y, z by `stretch`. Its mesh, and one convex
/// piece per icosahedron face: the hull of the centre and that patch of the surface (the
/// blob is star-shaped about its centre, so the pieces cover it; a patch's own dents are
/// filled, which its low-frequency bumps keep shallow).
pub fn blob(
    radius: f64,
    stretch: [f64; 3],
    bumps: &[Bump],
) -> (TriangleMesh, Vec<Vec<Point3<f64>>>) {
    let (directions, groups) = icosphere(BLOB_SUBDIVISIONS);
    let centres: Vec<(Vector3<f64>, f64, f64)> = bumps
        .iter()
        .map(|b| {
            (
                Vector3::from(b.direction).normalize(),
                b.amplitude,
                b.sharpness,
            )
        })
        .collect();
    let vertices: Vec<Point3<f64>> = directions
        .iter()
        .map(|d| {
            let raise: f64 = centres
                .iter()
                .map(|(c, a, s)| a * (s * (d.dot(c) - 1.0)).exp())
                .sum();
            let r = radius * (1.0 + raise).max(1.0 / 3.0);
            Point3::new(
                r * d.x * stretch[0],
                r * d.y * stretch[1],
                r * d.z * stretch[2],
            )
        })
        .collect();
    let pieces = groups
        .iter()
        .map(|g| {
            let mut used: Vec<u32> = g.iter().flatten().copied().collect();
            used.sort_unstable();
            used.dedup();
            std::iter::once(Point3::origin())
                .chain(used.iter().map(|i| vertices[*i as usize]))
                .collect()
        })
        .collect();
    let mesh = TriangleMesh {
        vertices,
        triangles: groups.into_iter().flatten().collect(),
    };
    (mesh, pieces)
}

/// The shape of one part of a union.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Primitive {
    /// A box of these edge lengths, centred.
    Box {
        /// Edge lengths (m).
        size: [f64; 3],
    },
    /// A cylinder along z, centred.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Height (m).
        height: f64,
    },
    /// An ellipsoid of these semi-axes, centred.
    Ellipsoid {
        /// Semi-axes (m).
        axes: [f64; 3],
    },
}

/// One convex part of a union: a primitive placed in the union's frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Part {
    /// The primitive.
    pub shape: Primitive,
    /// Where its centre lies (m).
    pub position: [f64; 3],
    /// Its orientation, unit quaternion x, y, z, w.
    pub quaternion: [f64; 4],
}

impl Primitive {
    /// The points the primitive is the hull of, centred on the origin.
    pub fn points(&self) -> Vec<Point3<f64>> {
        match *self {
            Primitive::Box { size } => (0..8)
                .map(|i| {
                    let s = |bit: usize, k: usize| if i & bit == 0 { -0.5 } else { 0.5 } * size[k];
                    Point3::new(s(1, 0), s(2, 1), s(4, 2))
                })
                .collect(),
            Primitive::Cylinder { radius, height } => (0..GRID.1)
                .flat_map(|j| {
                    let a = std::f64::consts::TAU * j as f64 / GRID.1 as f64;
                    [-0.5, 0.5].map(|z| Point3::new(radius * a.cos(), radius * a.sin(), z * height))
                })
                .collect(),
            Primitive::Ellipsoid { axes } => superquadric_points(axes, [1.0, 1.0]),
        }
    }

    /// The lengths that must be positive, with their names.
    pub fn lengths(&self) -> Vec<(&'static str, f64)> {
        match *self {
            Primitive::Box { size } => vec![
                ("size[0]", size[0]),
                ("size[1]", size[1]),
                ("size[2]", size[2]),
            ],
            Primitive::Cylinder { radius, height } => vec![("radius", radius), ("height", height)],
            Primitive::Ellipsoid { axes } => vec![
                ("axes[0]", axes[0]),
                ("axes[1]", axes[1]),
                ("axes[2]", axes[2]),
            ],
        }
    }
}

impl Part {
    /// The part's hull points in the union's frame.
    pub fn points(&self) -> Vec<Point3<f64>> {
        let [x, y, z, w] = self.quaternion;
        let rotation = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
        let at = Vector3::from(self.position);
        self.shape
            .points()
            .into_iter()
            .map(|p| rotation * p + at)
            .collect()
    }
}

/// A union's mesh (the parts' closed hulls, overlapping where they meet) and its pieces
/// (one per part); None when a part spans no volume.
pub fn union(parts: &[Part]) -> Option<(TriangleMesh, Vec<Vec<Point3<f64>>>)> {
    let mut mesh = TriangleMesh::default();
    let mut pieces = Vec::with_capacity(parts.len());
    for p in parts {
        let points = p.points();
        merge(&mut mesh, &hull_mesh(&points)?);
        pieces.push(points);
    }
    Some((mesh, pieces))
}

/// Twice the signed area of the polygon (counter-clockwise positive).
fn signed_area2(polygon: &[[f64; 2]]) -> f64 {
    (0..polygon.len())
        .map(|i| {
            let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum()
}

/// Why `part` cannot be a piece of an extrusion: fewer than three corners, not
/// counter-clockwise, or not convex; None when it can.
pub fn convex_polygon_problem(part: &[[f64; 2]]) -> Option<String> {
    if part.len() < 3 {
        return Some(format!("has {} corners, fewer than 3", part.len()));
    }
    if part
        .iter()
        .flatten()
        .any(|v| !v.is_finite() || v.abs() > 1.0)
    {
        return Some("has a corner that is not finite or lies over 1 m out".into());
    }
    if signed_area2(part) <= 1e-10 {
        return Some("is not counter-clockwise (or has no area)".into());
    }
    for i in 0..part.len() {
        let [a, b, c] = [0, 1, 2].map(|k| part[(i + k) % part.len()]);
        let turn = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0]);
        if turn < -1e-12 {
            return Some(format!("is not convex at corner {}", (i + 1) % part.len()));
        }
    }
    None
}

/// An extrusion from z = 0 to `height` of the region the convex polygons `parts` tile
/// (counter-clockwise, meeting edge to edge): its mesh — each part's caps, and a wall on
/// every edge no other part shares — and one prism per part.
pub fn extrusion(parts: &[Vec<[f64; 2]>], height: f64) -> (TriangleMesh, Vec<Vec<Point3<f64>>>) {
    let key = |p: [f64; 2]| (p[0].to_bits(), p[1].to_bits());
    let mut edges = std::collections::HashSet::new();
    for part in parts {
        for i in 0..part.len() {
            edges.insert((key(part[i]), key(part[(i + 1) % part.len()])));
        }
    }
    let mut mesh = TriangleMesh::default();
    let push = |mesh: &mut TriangleMesh, p: [f64; 2], z: f64| {
        mesh.vertices.push(Point3::new(p[0], p[1], z));
        (mesh.vertices.len() - 1) as u32
    };
    for part in parts {
        let bottom: Vec<u32> = part.iter().map(|p| push(&mut mesh, *p, 0.0)).collect();
        let top: Vec<u32> = part.iter().map(|p| push(&mut mesh, *p, height)).collect();
        for k in 1..part.len() - 1 {
            mesh.triangles.push([bottom[0], bottom[k + 1], bottom[k]]);
            mesh.triangles.push([top[0], top[k], top[k + 1]]);
        }
        for i in 0..part.len() {
            let n = (i + 1) % part.len();
            if edges.contains(&(key(part[n]), key(part[i]))) {
                continue; // shared with a neighbour: inside the solid
            }
            mesh.triangles.push([bottom[i], bottom[n], top[n]]);
            mesh.triangles.push([bottom[i], top[n], top[i]]);
        }
    }
    let pieces = parts
        .iter()
        .map(|part| {
            part.iter()
                .flat_map(|p| [0.0, height].map(|z| Point3::new(p[0], p[1], z)))
                .collect()
        })
        .collect();
    (mesh, pieces)
}

/// A torus lying on z = 0 around the z axis: the tube of radius `tube` on the circle of
/// radius `ring`, as a solid of revolution (its pieces are wedges of the swept tube).
pub fn torus(ring: f64, tube: f64) -> Profile {
    let circle: Vec<(f64, f64)> = (0..TUBE_SEGMENTS)
        .map(|k| {
            let a = -std::f64::consts::FRAC_PI_2
                + std::f64::consts::TAU * k as f64 / TUBE_SEGMENTS as f64;
            (ring + tube * a.cos(), tube + tube * a.sin())
        })
        .collect();
    let mut outline = circle.clone();
    outline.push(circle[0]);
    Profile {
        outline,
        parts: vec![circle],
        handle: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hull_mesh_faces_outward() {
        let cube: Vec<Point3<f64>> = Primitive::Box {
            size: [1.0, 2.0, 3.0],
        }
        .points();
        let mesh = hull_mesh(&cube).unwrap();
        let volume: f64 = mesh
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| mesh.vertices[i as usize].coords);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum();
        assert!((volume - 6.0).abs() < 1e-9, "{volume}");
        assert!(
            hull_mesh(&[
                Point3::origin(),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(0.0, 1.0, 0.0)
            ])
            .is_none()
        );
    }

    #[test]
    fn polygons_must_be_convex_and_counter_clockwise() {
        let square = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_eq!(convex_polygon_problem(&square), None);
        let mut clockwise = square.clone();
        clockwise.reverse();
        assert!(
            convex_polygon_problem(&clockwise)
                .unwrap()
                .contains("counter-clockwise")
        );
        let dart = vec![[0.0, 0.0], [1.0, 0.0], [0.2, 0.2], [0.0, 1.0]];
        assert!(convex_polygon_problem(&dart).unwrap().contains("convex"));
        assert!(convex_polygon_problem(&square[..2]).is_some());
    }
}
