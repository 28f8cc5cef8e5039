//! The physics' convex pieces of the procedural shapes are the rendered shapes: the same
//! volume (a blob's within a few per cent: its patches' shallow dents are filled), every
//! vertex of the mesh inside them, and their cavities (a bowl's or a mug's inside, the loop
//! of a mug's handle, a torus's or a ring's hole) left empty.

use std::path::Path;

use kinematics::collision::mesh::TriangleMesh;
use nalgebra::{Isometry3, Point3};
use parry3d::query::PointQuery;
use parry3d::shape::{ConvexPolyhedron, Shape};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim::objects::{Family, MeshSpec};

/// The volume a closed, outward-facing mesh encloses (m³).
fn mesh_volume(mesh: &TriangleMesh) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize].coords);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum()
}

/// How far `p` lies outside the nearest piece (0 inside).
fn outside(pieces: &[ConvexPolyhedron], p: &Point3<f64>) -> f64 {
    pieces
        .iter()
        .map(|c| c.distance_to_point(&Isometry3::identity(), p, true))
        .fold(f64::INFINITY, f64::min)
}

/// Eight seeded objects of every family.
fn library() -> Vec<MeshSpec> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    Family::ALL
        .iter()
        .flat_map(|c| (0..8).map(|_| c.sample(&mut rng)).collect::<Vec<_>>())
        .collect()
}

#[test]
fn pieces_fill_the_mesh_and_nothing_more() {
    for spec in library() {
        let mesh = spec.mesh(Path::new(".")).unwrap();
        let pieces = spec.convex_pieces(Path::new(".")).unwrap();
        let volume: f64 = pieces.iter().map(|p| p.mass_properties(1.0).mass()).sum();
        let want = mesh_volume(&mesh);
        let (lo, hi) = match spec {
            MeshSpec::Blob { .. } => (1.0 - 1e-3, 1.05),
            _ => (1.0 - 1e-3, 1.0 + 1e-3),
        };
        assert!(
            (lo..hi).contains(&(volume / want)),
            "{spec:?}: pieces {volume:e} m³, mesh {want:e} m³"
        );
        let worst = mesh
            .vertices
            .iter()
            .map(|v| outside(&pieces, v))
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "{spec:?}: a vertex {worst} m outside");
    }
}

#[test]
fn cavities_stay_empty() {
    for spec in library() {
        let pieces = spec.convex_pieces(Path::new(".")).unwrap();
        let empty: Vec<Point3<f64>> = match spec {
            MeshSpec::Bowl { height, .. } => vec![Point3::new(0.0, 0.0, 0.6 * height)],
            MeshSpec::Mug {
                radius,
                height,
                thickness,
            } => {
                // The handle's tube (6 mm) runs on a half ring of 0.3 height from the wall.
                let loop_middle = radius - 0.006 + 0.15 * height;
                vec![
                    Point3::new(0.0, 0.0, 0.5 * height),
                    Point3::new(0.8 * (radius - thickness), 0.0, 0.9 * height),
                    Point3::new(loop_middle, 0.0, 0.5 * height),
                ]
            }
            MeshSpec::Torus { .. } => vec![Point3::new(0.0, 0.0, 0.001)],
            MeshSpec::Extrusion { ref parts, height }
                if parts.len() >= 6 && parts.iter().all(|p| p.len() == 4) =>
            {
                // A ring: its hole's centre.
                vec![Point3::new(0.0, 0.0, 0.5 * height)]
            }
            _ => continue,
        };
        for p in empty {
            let gap = outside(&pieces, &p);
            assert!(gap > 1e-3, "{spec:?}: {p} is {gap} m from a piece");
        }
    }
}

#[test]
fn a_box_is_one_piece_and_a_mug_many() {
    let one = MeshSpec::Box {
        size: [0.05, 0.06, 0.07],
    };
    assert_eq!(one.convex_pieces(Path::new(".")).unwrap().len(), 1);
    let mug = MeshSpec::Mug {
        radius: 0.04,
        height: 0.1,
        thickness: 0.005,
    };
    // Bottom, 32 wedges of wall, 16 handle segments.
    assert_eq!(mug.convex_pieces(Path::new(".")).unwrap().len(), 49);
}

#[test]
fn every_family_makes_distinct_graspable_shapes() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for family in Family::ALL {
        let specs: Vec<MeshSpec> = (0..6).map(|_| family.sample(&mut rng)).collect();
        for (k, spec) in specs.iter().enumerate() {
            assert_eq!(spec.family(), Some(family));
            assert!(spec.validate(Path::new(".")).is_ok(), "{spec:?}");
            assert!(
                !specs[..k].contains(spec),
                "{family:?} drew the same shape twice"
            );
            // Some width under 8 cm: the narrowest extent of the mesh's bounding box (a bowl
            // or a mug is grasped by its wall or handle).
            if matches!(family, Family::Bowl | Family::Mug) {
                continue;
            }
            let mesh = spec.mesh(Path::new(".")).unwrap();
            let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
            for v in &mesh.vertices {
                for a in 0..3 {
                    lo[a] = lo[a].min(v[a]);
                    hi[a] = hi[a].max(v[a]);
                }
            }
            let narrowest = (0..3).map(|a| hi[a] - lo[a]).fold(f64::INFINITY, f64::min);
            assert!(
                narrowest < 0.08,
                "{spec:?}: {narrowest} m across at the narrowest"
            );
        }
    }
}

#[test]
fn a_bad_shape_is_named() {
    let base = Path::new(".");
    let clockwise = MeshSpec::Extrusion {
        parts: vec![vec![[0.0, 0.0], [0.0, 0.05], [0.05, 0.05], [0.05, 0.0]]],
        height: 0.02,
    };
    let (field, reason) = clockwise.validate(base).unwrap_err();
    assert_eq!(field, "extrusion.parts[0]");
    assert!(reason.contains("counter-clockwise"), "{reason}");
    let flat = MeshSpec::Polytope {
        points: vec![
            [0.0, 0.0, 0.0],
            [0.05, 0.0, 0.0],
            [0.0, 0.05, 0.0],
            [0.05, 0.05, 0.0],
        ],
    };
    assert_eq!(flat.validate(base).unwrap_err().0, "polytope.points");
    let spiky = MeshSpec::Superquadric {
        axes: [0.02, 0.02, 0.03],
        exponents: [3.0, 1.0],
    };
    assert_eq!(
        spiky.validate(base).unwrap_err().0,
        "superquadric.exponents[0]"
    );
    let fat = MeshSpec::Torus {
        ring: 0.02,
        tube: 0.03,
    };
    assert_eq!(fat.validate(base).unwrap_err().0, "torus.tube");
}
