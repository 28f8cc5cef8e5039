//! How poses and joint vectors are printed: JSON objects and plain-text lines.

use nalgebra::Isometry3;
use serde::Serialize;

/// A pose as printed: position, quaternion (x, y, z, w) and the row-major 4x4 matrix.
#[derive(Debug, Serialize)]
pub struct PoseOut {
    /// Position (m).
    pub position: [f64; 3],
    /// Unit quaternion, x y z w.
    pub quaternion: [f64; 4],
    /// Homogeneous transform, one array per row.
    pub matrix: [[f64; 4]; 4],
}

impl From<&Isometry3<f64>> for PoseOut {
    fn from(pose: &Isometry3<f64>) -> Self {
        let t = pose.translation.vector;
        let q = pose.rotation.coords;
        let m = pose.to_homogeneous();
        Self {
            position: [t.x, t.y, t.z],
            quaternion: [q.x, q.y, q.z, q.w],
            matrix: std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)])),
        }
    }
}

impl PoseOut {
    /// One line: `x y z | qx qy qz qw`.
    pub fn line(&self) -> String {
        let [x, y, z] = self.position.map(tidy);
        let [qx, qy, qz, qw] = self.quaternion.map(tidy);
        format!("{x:9.5} {y:9.5} {z:9.5} | {qx:8.5} {qy:8.5} {qz:8.5} {qw:8.5}")
    }
}

/// Zero for values that would print as -0.00000.
fn tidy(v: f64) -> f64 {
    if v.abs() < 5e-6 { 0.0 } else { v }
}

/// A joint vector as one line of fixed-width numbers.
pub fn joints_line(q: &[f64]) -> String {
    q.iter()
        .map(|v| format!("{:8.4}", tidy(*v)))
        .collect::<Vec<_>>()
        .join(" ")
}
