//! The physics' convex pieces of the procedural shapes are the rendered shapes: the same
//! volume, every vertex of the mesh inside them, and their cavities (a bowl's or a mug's
//! inside, the loop of a mug's handle) left empty.

use std::path::Path;

use kinematics::collision::mesh::TriangleMesh;
use nalgebra::{Isometry3, Point3};
use parry3d::query::PointQuery;
use parry3d::shape::{ConvexPolyhedron, Shape};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim::objects::{Category, MeshSpec};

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

/// Five seeded objects of every category.
fn library() -> Vec<MeshSpec> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    Category::ALL
        .iter()
        .flat_map(|c| (0..5).map(|_| c.sample(&mut rng)).collect::<Vec<_>>())
        .collect()
}

#[test]
fn pieces_fill_the_mesh_and_nothing_more() {
    for spec in library() {
        let mesh = spec.mesh(Path::new(".")).unwrap();
        let pieces = spec.convex_pieces(Path::new(".")).unwrap();
        let volume: f64 = pieces.iter().map(|p| p.mass_properties(1.0).mass()).sum();
        let want = mesh_volume(&mesh);
        assert!(
            (volume / want - 1.0).abs() < 1e-3,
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
            MeshSpec::Mug { radius, height, .. } => {
                // The handle's tube (6 mm) runs on a half ring of 0.3 height from the wall.
                let loop_middle = radius - 0.006 + 0.15 * height;
                vec![
                    Point3::new(0.0, 0.0, 0.5 * height),
                    Point3::new(0.8 * radius, 0.0, 0.9 * height),
                    Point3::new(loop_middle, 0.0, 0.5 * height),
                ]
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
