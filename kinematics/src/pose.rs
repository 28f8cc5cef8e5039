//! Poses given as numbers by a user: position plus quaternion (x, y, z, w), checked.

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};

use crate::error::{KinematicsError, Result};

/// How far from 1 a quaternion's norm may be before it is rejected instead of normalised.
pub const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;

/// Builds a pose from `[x, y, z, qx, qy, qz, qw]`: seven finite numbers and a unit quaternion.
pub fn pose_from_xyz_quat(values: &[f64]) -> Result<Isometry3<f64>> {
    const NAMES: [&str; 7] = ["x", "y", "z", "qx", "qy", "qz", "qw"];
    if values.len() != NAMES.len() {
        return Err(KinematicsError::InvalidParameter {
            what: "pose".into(),
            reason: format!(
                "expected 7 numbers (x y z qx qy qz qw), got {}",
                values.len()
            ),
        });
    }
    for (name, &v) in NAMES.iter().zip(values) {
        if !v.is_finite() {
            return Err(KinematicsError::NonFinite {
                what: format!("pose {name}"),
                value: v,
            });
        }
    }
    let (x, y, z, w) = (values[3], values[4], values[5], values[6]);
    let norm = (x * x + y * y + z * z + w * w).sqrt();
    if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
        return Err(KinematicsError::NonUnitQuaternion { x, y, z, w, norm });
    }
    Ok(Isometry3::from_parts(
        Translation3::new(values[0], values[1], values[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)),
    ))
}

/// Position error (m) and rotation error (rad) between two poses.
pub fn pose_error(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    let dp = (a.translation.vector - b.translation.vector).norm();
    let dr = a.rotation.angle_to(&b.rotation);
    (dp, dr)
}
