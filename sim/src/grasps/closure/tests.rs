use super::*;
use crate::objects::MeshSpec;
use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion};

/// A grasp closing along `axis` through `centre`, approaching along `approach`, the
/// pads' middle at the centre.
fn grasp(centre: Point3<f64>, axis: Vector3<f64>, approach: Vector3<f64>, width: f64) -> Grasp {
    let x = axis.normalize();
    let z = approach.normalize();
    let y = z.cross(&x);
    let r = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
        Matrix3::from_columns(&[x, y, z]),
    ));
    Grasp {
        pose: Isometry3::from_parts(Translation3::from(centre.coords - z * 0.091), r),
        width,
    }
}

fn pieces(spec: &MeshSpec) -> Vec<ConvexPolyhedron> {
    spec.convex_pieces(std::path::Path::new(".")).unwrap()
}

#[test]
fn a_box_squeezed_across_its_faces_is_held() {
    let b = pieces(&MeshSpec::Box {
        size: [0.04, 0.06, 0.1],
    });
    let object = ClosureObject::new(&b);
    let g = grasp(
        Point3::new(0.0, 0.0, 0.05),
        Vector3::x(),
        -Vector3::z(),
        0.07,
    );
    let [l, r] = object.contacts(&g, &ClosureConfig::default());
    assert_eq!(
        (l.len(), r.len()),
        (4, 4),
        "a flat face meets the whole pad"
    );
    // A 2 mm rod along the closing axis, between two rows of rays (4.5 mm apart across
    // the pad): the rays miss it, the fingers would not.
    let rod = pieces(&MeshSpec::Box {
        size: [0.02, 0.002, 0.002],
    });
    let rod = ClosureObject::new(&rod);
    let between = grasp(
        Point3::new(0.0, 0.00225, 0.001),
        Vector3::x(),
        -Vector3::z(),
        0.07,
    );
    assert_ne!(
        rod.test(&between, 0.8, &ClosureConfig::default()),
        Closure::NoContact
    );
    assert!(l.iter().all(|c| (c.normal - Vector3::x()).norm() < 1e-6));
    let config = ClosureConfig::default();
    assert_eq!(object.test(&g, 0.8, &config), Closure::Antipodal);
    // The program agrees, and the box's contacts lie deep inside.
    let wrenches = object.wrenches(l.iter().chain(&r), 0.8, &Vector3::x(), &config);
    let depth = hull_depth(&wrenches, 6).unwrap();
    assert!(depth > 0.01, "{depth}");
}

#[test]
fn pads_beside_the_object_meet_nothing() {
    let b = pieces(&MeshSpec::Box {
        size: [0.04, 0.06, 0.1],
    });
    let object = ClosureObject::new(&b);
    let g = grasp(
        Point3::new(0.0, 0.2, 0.05),
        Vector3::x(),
        -Vector3::z(),
        0.07,
    );
    assert_eq!(
        object.test(&g, 0.8, &ClosureConfig::default()),
        Closure::NoContact
    );
}

#[test]
fn a_bar_met_at_its_ends_off_the_closing_line_slips_out() {
    // A slanted bar whose end faces (normals along the closing axis) the pads meet 3 cm
    // apart across the pads' depth, 6 cm apart along the closing axis: the line between
    // the contacts leans 26.6° off the axis, outside a friction cone of μ = 0.3 (the test
    // grants 1.5 × μ: 24.2°), inside one of μ = 1.
    let points = [
        (-0.03, 0.012),
        (-0.03, 0.018),
        (0.03, -0.018),
        (0.03, -0.012),
    ]
    .iter()
    .flat_map(|&(x, z)| [[x, -0.005, z], [x, 0.005, z]])
    .collect();
    let p = pieces(&MeshSpec::Polytope { points });
    let object = ClosureObject::new(&p);
    let g = grasp(Point3::origin(), Vector3::x(), -Vector3::z(), 0.08);
    let config = ClosureConfig::default();
    assert_eq!(object.test(&g, 0.3, &config), Closure::Fails);
    assert_eq!(object.test(&g, 1.0, &config), Closure::Antipodal);
}

#[test]
fn the_depth_is_that_of_the_hull() {
    // The cross-polytope of radius 2: depth 2; shifted off the origin: outside.
    let mut w: Vec<Vector6<f64>> = (0..12)
        .map(|d| {
            let mut v = Vector6::zeros();
            v[d / 2] = if d % 2 == 0 { 2.0 } else { -2.0 };
            v
        })
        .collect();
    assert!((hull_depth(&w, 6).unwrap() - 2.0).abs() < 1e-5);
    // Restricted to five axes the same points are as deep.
    assert!((hull_depth(&w, 5).unwrap() - 2.0).abs() < 1e-5);
    for v in &mut w {
        v[0] += 3.0;
    }
    assert!(hull_depth(&w, 6).unwrap() < 0.0);
}
