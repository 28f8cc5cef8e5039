//! An object drawn for a scene: its shape, mass, friction, resting orientation and extents.

use kinematics::collision::mesh::TriangleMesh;
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use parry3d::shape::ConvexPolyhedron;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::config::MASS;
use crate::error::{Result, SimError};
use crate::objects::MeshSpec;

/// An object being placed: its spec, mass and friction, mesh, convex pieces, orientation and
/// hull.
pub(super) struct Candidate {
    pub(super) spec: MeshSpec,
    pub(super) mass: f64,
    pub(super) friction: f64,
    pub(super) mesh: TriangleMesh,
    pub(super) pieces: Vec<ConvexPolyhedron>,
    pub(super) rotation: UnitQuaternion<f64>,
    pub(super) hull: ConvexPolyhedron,
    /// Height of the object's frame above its lowest point once rotated.
    pub(super) lift: f64,
    /// Half-extents of the rotated mesh's bounding box in x and y, and its centre offset.
    pub(super) half: [f64; 2],
    pub(super) offset: [f64; 2],
}

/// A resting orientation for the spec: boxes on any face, cylinders, bottles and
/// extrusions upright or on their side, bowls, mugs and tori upright, the rounder families
/// any way up (the settling finds where they rest); any yaw.
pub(super) fn resting_rotation(spec: &MeshSpec, rng: &mut ChaCha8Rng) -> UnitQuaternion<f64> {
    use std::f64::consts::{FRAC_PI_2, PI};
    let tip = match spec {
        MeshSpec::Box { .. } => match rng.random_range(0..3) {
            0 => UnitQuaternion::identity(),
            1 => UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2),
            _ => UnitQuaternion::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2),
        },
        MeshSpec::Cylinder { .. } | MeshSpec::Bottle { .. } | MeshSpec::Extrusion { .. }
            if rng.random_bool(0.3) =>
        {
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2)
        }
        MeshSpec::Superquadric { .. }
        | MeshSpec::Blob { .. }
        | MeshSpec::Polytope { .. }
        | MeshSpec::Union { .. } => {
            let axis = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            );
            match nalgebra::Unit::try_new(axis, 1e-3) {
                Some(axis) => UnitQuaternion::from_axis_angle(&axis, rng.random_range(0.0..PI)),
                None => UnitQuaternion::identity(),
            }
        }
        _ => UnitQuaternion::identity(),
    };
    let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), rng.random_range(-PI..PI));
    yaw * tip
}

pub(super) fn candidate(
    spec: MeshSpec,
    density: f64,
    friction: f64,
    rotation: UnitQuaternion<f64>,
    base: &std::path::Path,
) -> Result<Candidate> {
    let mesh = spec.mesh(base)?;
    let pieces = spec.convex_pieces(base)?;
    let mass = (mesh_volume(&mesh) * density).clamp(MASS.0, MASS.1);
    let (hull, lift, half, offset) = extents(&mesh, &rotation)?;
    Ok(Candidate {
        spec,
        mass,
        friction,
        mesh,
        pieces,
        rotation,
        hull,
        lift,
        half,
        offset,
    })
}

impl Candidate {
    /// The candidate turned to `rotation`: its hull and extents recomputed, its mesh and
    /// pieces kept.
    pub(super) fn turned(self, rotation: UnitQuaternion<f64>) -> Result<Candidate> {
        let (hull, lift, half, offset) = extents(&self.mesh, &rotation)?;
        Ok(Candidate {
            rotation,
            hull,
            lift,
            half,
            offset,
            ..self
        })
    }
}

/// The hull of `mesh` turned by `rotation`, the height of its frame above its lowest point,
/// and the half-extents and centre offset of its bounding box in x and y.
pub(super) fn extents(
    mesh: &TriangleMesh,
    rotation: &UnitQuaternion<f64>,
) -> Result<(ConvexPolyhedron, f64, [f64; 2], [f64; 2])> {
    let rotated: Vec<Point3<f64>> = mesh.vertices.iter().map(|v| rotation * v).collect();
    let hull = ConvexPolyhedron::from_convex_hull(&rotated).ok_or_else(|| SimError::Object {
        reason: "the mesh has no volume".into(),
    })?;
    let (mut lo, mut hi) = (
        Vector3::repeat(f64::INFINITY),
        Vector3::repeat(f64::NEG_INFINITY),
    );
    for v in &rotated {
        lo = lo.inf(&v.coords);
        hi = hi.sup(&v.coords);
    }
    Ok((
        hull,
        -lo.z,
        [0.5 * (hi.x - lo.x), 0.5 * (hi.y - lo.y)],
        [0.5 * (hi.x + lo.x), 0.5 * (hi.y + lo.y)],
    ))
}

/// Volume of a closed, outward-facing mesh (m³).
pub fn mesh_volume(mesh: &TriangleMesh) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize].coords);
            a.dot(&b.cross(&c)) / 6.0
        })
        .sum::<f64>()
        .abs()
}

/// Candidates and their body poses (the pieces carry each candidate's rotation).
pub(super) type Placed = Vec<(Candidate, Isometry3<f64>)>;
