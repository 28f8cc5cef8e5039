//! Antipodal grasp candidates on a mesh: a surface point, a ray into the object inside the
//! friction cone of its normal, the exit point whose normal also lies in the cone; then
//! approach directions around that contact axis and several depths. A pair counts once one
//! of its candidates is clear of the open hand, so that shapes the hand reaches only in a
//! few places (a mug's or a bowl's wall near the rim, a ring's tube) get as many reachable
//! candidates as a box; pairs without one are kept as negatives, at most as many as count.

use kinematics::collision::mesh::TriangleMesh;
use kinematics::gripper::Grasp;
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use parry3d::query::{Ray, RayCast};
use parry3d::shape::TriMesh;
use rand::Rng;

use crate::error::{Result, SimError};

/// Settings of the candidate sampler.
#[derive(Debug, Clone, PartialEq)]
pub struct SamplerConfig {
    /// Antipodal contact pairs to find.
    pub contact_pairs: usize,
    /// Approach directions per pair, evenly around the contact axis.
    pub approaches: usize,
    /// Distances from the palm to the contact centre along the approach (m).
    pub depths: Vec<f64>,
    /// Half-angle of the friction cone both normals must fall in (rad).
    pub cone: f64,
    /// Widest opening (m).
    pub max_width: f64,
    /// Opening beyond the contact distance when approaching (m).
    pub clearance: f64,
}

impl Default for SamplerConfig {
    fn default() -> Self {
        Self {
            contact_pairs: 24,
            approaches: 6,
            depths: vec![0.085, 0.095, 0.105],
            cone: 0.3,
            max_width: 0.08,
            clearance: 0.02,
        }
    }
}

/// A candidate grasp in the object's frame, with the contact pair it was built on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Candidate {
    /// The grasp (object frame).
    pub grasp: Grasp,
    /// The two contacts.
    pub contacts: [Point3<f64>; 2],
    /// Whether the open hand at the grasp is clear of the object (the sampler's `clear`).
    pub clear: bool,
}

/// A unit vector perpendicular to `v`.
pub(crate) fn perpendicular(v: &Vector3<f64>) -> Vector3<f64> {
    let other = if v.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    v.cross(&other).normalize()
}

/// A random direction within `cone` rad of the unit vector `axis`.
fn in_cone(axis: &Vector3<f64>, cone: f64, rng: &mut impl Rng) -> Vector3<f64> {
    let cos_max = cone.cos();
    let c = rng.random_range(cos_max..=1.0);
    let s = (1.0 - c * c).max(0.0).sqrt();
    let phi = rng.random_range(0.0..std::f64::consts::TAU);
    let u = perpendicular(axis);
    let w = axis.cross(&u);
    (axis * c + (u * phi.cos() + w * phi.sin()) * s).normalize()
}

/// The grasp closing along `axis` at `centre`, approaching along `approach` (⟂ axis), with
/// the palm `depth` before the centre.
pub fn grasp_at(
    centre: &Point3<f64>,
    axis: &Vector3<f64>,
    approach: &Vector3<f64>,
    depth: f64,
    width: f64,
) -> Grasp {
    let x = axis.normalize();
    let z = (approach - x * approach.dot(&x)).normalize();
    let y = z.cross(&x);
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(
        Matrix3::from_columns(&[x, y, z]),
    ));
    let pose = Isometry3::from_parts(Translation3::from(centre.coords - z * depth), rotation);
    Grasp { pose, width }
}

/// Samples candidates on `mesh` (object frame) until `config.contact_pairs` pairs have a
/// candidate for which `clear` holds (the open hand clear of the object), or the tries run
/// out.
pub fn antipodal_candidates(
    mesh: &TriangleMesh,
    config: &SamplerConfig,
    clear: impl Fn(&Grasp) -> bool,
    rng: &mut impl Rng,
) -> Result<Vec<Candidate>> {
    let tri = TriMesh::new(mesh.vertices.clone(), mesh.triangles.clone()).map_err(|e| {
        SimError::Object {
            reason: e.to_string(),
        }
    })?;
    // Area-weighted triangle choice.
    let areas: Vec<f64> = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
            0.5 * (b - a).cross(&(c - a)).norm()
        })
        .collect();
    let total: f64 = areas.iter().sum();
    if total <= 0.0 {
        return Err(SimError::Object {
            reason: "the mesh has no area".into(),
        });
    }
    let mut cumulative = Vec::with_capacity(areas.len());
    let mut acc = 0.0;
    for a in &areas {
        acc += a;
        cumulative.push(acc);
    }
    let mut out = Vec::new();
    let (mut pairs, mut blocked) = (0, 0);
    let mut tries = 0;
    while pairs < config.contact_pairs && tries < config.contact_pairs * 400 {
        tries += 1;
        let r = rng.random_range(0.0..total);
        let t = cumulative
            .partition_point(|c| *c < r)
            .min(mesh.triangles.len() - 1);
        let [a, b, c] = mesh.triangles[t].map(|i| mesh.vertices[i as usize]);
        let n1 = (b - a).cross(&(c - a));
        if n1.norm() < 1e-12 {
            continue;
        }
        let n1 = n1.normalize();
        let (mut u, mut v) = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
        if u + v > 1.0 {
            (u, v) = (1.0 - u, 1.0 - v);
        }
        let p1 = a + (b - a) * u + (c - a) * v;
        let dir = in_cone(&-n1, config.cone, rng);
        let ray = Ray::new(p1 + dir * 1e-5, dir);
        let Some(hit) = tri.cast_local_ray_and_get_normal(&ray, config.max_width, false) else {
            continue;
        };
        let p2 = ray.point_at(hit.time_of_impact);
        let n2 = hit.normal.normalize();
        let width = (p2 - p1).norm();
        // The exit face must face along the ray within the cone (parry may report either side).
        if width < 0.002
            || width > config.max_width - 0.005
            || n2.dot(&dir).abs() < config.cone.cos()
        {
            continue;
        }
        let centre = Point3::from((p1.coords + p2.coords) * 0.5);
        let axis = (p2 - p1).normalize();
        let u0 = perpendicular(&axis);
        let w0 = axis.cross(&u0);
        let offset = rng.random_range(0.0..std::f64::consts::TAU);
        let opening = (width + config.clearance).min(config.max_width);
        let mut these = Vec::with_capacity(config.approaches * config.depths.len());
        for k in 0..config.approaches {
            let theta = offset + std::f64::consts::TAU * k as f64 / config.approaches as f64;
            let approach = u0 * theta.cos() + w0 * theta.sin();
            for &depth in &config.depths {
                let grasp = grasp_at(&centre, &axis, &approach, depth, opening);
                these.push(Candidate {
                    clear: clear(&grasp),
                    grasp,
                    contacts: [p1, p2],
                });
            }
        }
        if these.iter().any(|c| c.clear) {
            pairs += 1;
        } else if blocked < config.contact_pairs {
            blocked += 1;
        } else {
            continue;
        }
        out.extend(these);
    }
    Ok(out)
}
