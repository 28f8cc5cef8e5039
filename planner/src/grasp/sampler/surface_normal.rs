//! The surface-normal baseline sampler: a random point of the observed target, the gripper
//! approaching along the estimated surface normal, a random standoff and roll.

use kinematics::gripper::Grasp;
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::grasp::normals::estimate_normals;

/// Settings of the surface-normal sampler.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceNormalSampler {
    /// Grasps to propose.
    pub samples: usize,
    /// Range of the palm's distance from the surface point along the normal (m); the
    /// fingertips are 0.105 m from the palm.
    pub standoff: [f64; 2],
    /// Opening (m).
    pub width: f64,
    /// Neighbours for the normal estimate.
    pub neighbours: usize,
    /// Seed.
    pub seed: u64,
}

impl Default for SurfaceNormalSampler {
    fn default() -> Self {
        Self {
            samples: 200,
            standoff: [0.07, 0.11],
            width: 0.08,
            neighbours: 16,
            seed: 0,
        }
    }
}

impl SurfaceNormalSampler {
    /// Proposes grasps on `object` (the target's points), normals facing `viewpoint`.
    pub fn sample(&self, object: &[Point3<f32>], viewpoint: &Point3<f32>) -> Vec<Grasp> {
        if object.is_empty() {
            return Vec::new();
        }
        let normals = estimate_normals(object, self.neighbours, viewpoint);
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        (0..self.samples)
            .map(|_| {
                let i = rng.random_range(0..object.len());
                let p = object[i].cast::<f64>();
                let n = normals[i].cast::<f64>();
                // Approach along −n: the gripper's z points into the surface.
                let z = -n;
                let other = if z.x.abs() < 0.9 {
                    Vector3::x()
                } else {
                    Vector3::y()
                };
                let x0 = z.cross(&other).normalize();
                let roll = rng.random_range(0.0..std::f64::consts::TAU);
                let x =
                    UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_unchecked(z), roll) * x0;
                let y = z.cross(&x);
                let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
                let standoff = rng.random_range(self.standoff[0]..self.standoff[1]);
                let origin = p - z * standoff;
                Grasp {
                    pose: Isometry3::from_parts(
                        Translation3::from(origin.coords),
                        UnitQuaternion::from_rotation_matrix(&r),
                    ),
                    width: self.width,
                }
            })
            .collect()
    }
}
