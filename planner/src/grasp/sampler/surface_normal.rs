//! The surface-normal baseline sampler: a random point of the observed target, the gripper
//! approaching along the estimated surface normal, a random standoff, and a roll that closes
//! the fingers along a principal axis of the target (whole, or around the point) seen from
//! the approach, jittered — or, for a share of the samples, any roll.

use kinematics::gripper::Grasp;
use nalgebra::{
    Isometry3, Matrix3, Point3, Rotation3, SymmetricEigen, Translation3, UnitQuaternion, Vector3,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::grasp::normals::Normals;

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
    /// Share of the samples with a uniformly random roll; the others close along a
    /// principal axis.
    pub random_roll_share: f64,
    /// Radius of the neighbourhood whose principal axes a sample may close along (m).
    pub local_radius: f64,
    /// Largest jitter of an axis-aligned roll, either way (rad).
    pub roll_jitter: f64,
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
            random_roll_share: 0.25,
            local_radius: 0.04,
            roll_jitter: 0.1,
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
        let mut normals = Normals::new(object, self.neighbours, viewpoint);
        let whole = covariance(object.iter(), &centroid(object.iter()));
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        (0..self.samples)
            .map(|_| {
                let i = rng.random_range(0..object.len());
                let p = object[i].cast::<f64>();
                let n = normals.at(i).cast::<f64>();
                // Approach along −n: the gripper's z points into the surface.
                let z = -n;
                let other = if z.x.abs() < 0.9 {
                    Vector3::x()
                } else {
                    Vector3::y()
                };
                let x0 = z.cross(&other).normalize();
                let roll = if rng.random_bool(self.random_roll_share) {
                    rng.random_range(0.0..std::f64::consts::TAU)
                } else {
                    let cov = if rng.random_bool(0.5) {
                        whole
                    } else {
                        let r2 = (self.local_radius * self.local_radius) as f32;
                        let near = || {
                            object
                                .iter()
                                .filter(|q| (*q - object[i]).norm_squared() < r2)
                        };
                        covariance(near(), &centroid(near()))
                    };
                    let axis = major_axis_across(&cov, &z);
                    // Close along the major axis or the minor one, jittered.
                    let quarter = if rng.random_bool(0.5) {
                        0.0
                    } else {
                        std::f64::consts::FRAC_PI_2
                    };
                    let jitter = rng.random_range(-self.roll_jitter..=self.roll_jitter);
                    x0.cross(&axis).dot(&z).atan2(x0.dot(&axis)) + quarter + jitter
                };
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

/// The mean of `points`.
fn centroid<'a>(points: impl Iterator<Item = &'a Point3<f32>>) -> Point3<f64> {
    let (sum, n) = points.fold((Vector3::zeros(), 0usize), |(s, n), p| {
        (s + p.coords.cast::<f64>(), n + 1)
    });
    Point3::from(sum / n.max(1) as f64)
}

/// The scatter matrix of `points` about `mean`.
fn covariance<'a>(
    points: impl Iterator<Item = &'a Point3<f32>>,
    mean: &Point3<f64>,
) -> Matrix3<f64> {
    points.fold(Matrix3::zeros(), |c, p| {
        let d = p.cast::<f64>() - mean;
        c + d * d.transpose()
    })
}

/// The direction of largest spread of `cov` in the plane across the unit `approach`.
fn major_axis_across(cov: &Matrix3<f64>, approach: &Vector3<f64>) -> Vector3<f64> {
    let across = Matrix3::identity() - approach * approach.transpose();
    let eig = SymmetricEigen::new(across * cov * across);
    let (i, _) = eig.eigenvalues.argmax();
    eig.eigenvectors.column(i).into_owned()
}
