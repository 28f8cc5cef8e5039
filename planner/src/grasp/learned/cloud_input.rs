//! The networks' view of a cloud: centred on the mean of the target's points, as f32 rows
//! (x, y, z[, mask]), with its grouping; and grasps as 4×4 poses in that centred frame.
//! Mirrored by training/clutch_train/data.py.

use kinematics::gripper::Grasp;
use nalgebra::{Point3, Vector3};

use super::grouping::{GroupSpec, Groups, group};

/// The centring point: the mean of the target's points, summed in f64, rounded to f32.
pub fn centre_of(object: &[Point3<f32>]) -> Point3<f32> {
    let n = object.len().max(1) as f64;
    let sum = object
        .iter()
        .fold(Vector3::<f64>::zeros(), |s, p| s + p.coords.cast::<f64>());
    Point3::from((sum / n).cast::<f32>())
}

/// One cloud ready for an encoder.
#[derive(Debug, Clone)]
pub struct CloudInput {
    /// Points, `n × features` row-major, centred.
    pub points: Vec<f32>,
    /// Number of points.
    pub n: usize,
    /// 3, or 4 with the target mask.
    pub features: usize,
    /// The grouping indices.
    pub groups: Groups,
}

impl CloudInput {
    /// `points` centred on `centre`, with `mask` (1 for the target's points) as a fourth
    /// feature when given, grouped by `spec`.
    pub fn new(
        points: &[Point3<f32>],
        mask: Option<&[bool]>,
        centre: &Point3<f32>,
        spec: &GroupSpec,
    ) -> CloudInput {
        let centred: Vec<Point3<f32>> = points.iter().map(|p| p - centre.coords).collect();
        let groups = group(&centred, spec);
        let features = if mask.is_some() { 4 } else { 3 };
        let mut flat = Vec::with_capacity(points.len() * features);
        for (i, p) in centred.iter().enumerate() {
            flat.extend_from_slice(&[p.x, p.y, p.z]);
            if let Some(m) = mask {
                flat.push(if m[i] { 1.0 } else { 0.0 });
            }
        }
        CloudInput {
            points: flat,
            n: points.len(),
            features,
            groups,
        }
    }
}

/// `grasps` as 4×4 row-major f32 poses with the translation relative to `centre`.
pub fn centred_poses(grasps: &[Grasp], centre: &Point3<f32>) -> Vec<f32> {
    let c = centre.coords.cast::<f64>();
    let mut out = Vec::with_capacity(grasps.len() * 16);
    for g in grasps {
        let mut m = g.pose.to_homogeneous();
        for r in 0..3 {
            m[(r, 3)] -= c[r];
        }
        out.extend((0..16).map(|k| m[(k / 4, k % 4)] as f32));
    }
    out
}
