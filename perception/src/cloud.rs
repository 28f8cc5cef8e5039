//! Back-projection of a depth image into a labelled point cloud in the base frame.

use kinematics::camera::{DepthImage, Intrinsics, LabelImage};
use nalgebra::{Isometry3, Point3};

use crate::error::{PerceptionError, Result};

/// Points in the base frame (f32) with the instance label each came from.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LabeledCloud {
    /// Points (m, base frame).
    pub points: Vec<Point3<f32>>,
    /// Label per point ([`LabelImage::NONE`] when no mask was given).
    pub labels: Vec<u16>,
}

/// Where one label's points lie.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabelExtent {
    /// Their mean (m).
    pub centroid: Point3<f64>,
    /// Smallest coordinates (m).
    pub min: Point3<f64>,
    /// Largest coordinates (m).
    pub max: Point3<f64>,
}

impl LabeledCloud {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when there is no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The points carrying `label`.
    pub fn with_label(&self, label: u16) -> Vec<Point3<f32>> {
        self.points
            .iter()
            .zip(&self.labels)
            .filter(|(_, l)| **l == label)
            .map(|(p, _)| *p)
            .collect()
    }

    /// Centroid and axis-aligned bounds (min, max) of the points carrying `label`, or None
    /// when there is none.
    pub fn extent_of(&self, label: u16) -> Option<LabelExtent> {
        let mut it = self
            .points
            .iter()
            .zip(&self.labels)
            .filter(|(_, l)| **l == label)
            .map(|(p, _)| p.cast::<f64>());
        let first = it.next()?;
        let (mut sum, mut lo, mut hi, mut n) = (first.coords, first, first, 1usize);
        for p in it {
            sum += p.coords;
            lo = lo.inf(&p);
            hi = hi.sup(&p);
            n += 1;
        }
        Some(LabelExtent {
            centroid: Point3::from(sum / n as f64),
            min: lo,
            max: hi,
        })
    }

    /// The subset at `indices`.
    pub fn select(&self, indices: &[usize]) -> LabeledCloud {
        LabeledCloud {
            points: indices.iter().map(|&i| self.points[i]).collect(),
            labels: indices.iter().map(|&i| self.labels[i]).collect(),
        }
    }
}

/// Turns every valid depth pixel (inside the camera's range) into a base-frame point,
/// labelled from `labels` if given. `camera` is world ← optical frame.
pub fn depth_to_cloud(
    depth: &DepthImage,
    labels: Option<&LabelImage>,
    intrinsics: &Intrinsics,
    camera: &Isometry3<f64>,
) -> Result<LabeledCloud> {
    depth_to_pixel_cloud(depth, labels, intrinsics, camera).map(|(cloud, _)| cloud)
}

/// As [`depth_to_cloud`], with the pixel index each point came from.
pub fn depth_to_pixel_cloud(
    depth: &DepthImage,
    labels: Option<&LabelImage>,
    intrinsics: &Intrinsics,
    camera: &Isometry3<f64>,
) -> Result<(LabeledCloud, Vec<usize>)> {
    intrinsics
        .validate()
        .map_err(|e| PerceptionError::Observation {
            reason: e.to_string(),
        })?;
    if depth.width != intrinsics.width
        || depth.height != intrinsics.height
        || depth.data.len() != intrinsics.pixel_count()
    {
        return Err(PerceptionError::Observation {
            reason: format!(
                "depth image {}×{} does not match the intrinsics' {}×{}",
                depth.width, depth.height, intrinsics.width, intrinsics.height
            ),
        });
    }
    if let Some(l) = labels
        && (l.width != depth.width || l.height != depth.height || l.data.len() != depth.data.len())
    {
        return Err(PerceptionError::Observation {
            reason: format!(
                "mask {}×{} does not match the depth image",
                l.width, l.height
            ),
        });
    }
    let m = camera.to_homogeneous().cast::<f32>();
    let (fx, fy, cx, cy) = (
        intrinsics.fx as f32,
        intrinsics.fy as f32,
        intrinsics.cx as f32,
        intrinsics.cy as f32,
    );
    let (lo, hi) = (intrinsics.min_depth as f32, intrinsics.max_depth as f32);
    let mut cloud = LabeledCloud::default();
    let mut pixels = Vec::with_capacity(depth.data.len());
    cloud.points.reserve(depth.data.len());
    cloud.labels.reserve(depth.data.len());
    let w = depth.width as usize;
    // Each column's and row's ray slope once, not per pixel.
    let across: Vec<f32> = (0..w).map(|u| (u as f32 - cx) / fx).collect();
    for (v, row) in depth.data.chunks_exact(w).enumerate() {
        let down = (v as f32 - cy) / fy;
        for (u, &z) in row.iter().enumerate() {
            if !(z.is_finite() && z >= lo && z <= hi) {
                continue;
            }
            let i = v * w + u;
            let (x, y) = (across[u] * z, down * z);
            cloud.points.push(Point3::new(
                m[(0, 0)] * x + m[(0, 1)] * y + m[(0, 2)] * z + m[(0, 3)],
                m[(1, 0)] * x + m[(1, 1)] * y + m[(1, 2)] * z + m[(1, 3)],
                m[(2, 0)] * x + m[(2, 1)] * y + m[(2, 2)] * z + m[(2, 3)],
            ));
            cloud
                .labels
                .push(labels.map_or(LabelImage::NONE, |l| l.data[i]));
            pixels.push(i);
        }
    }
    Ok((cloud, pixels))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_labels_extent_is_its_points_mean_and_bounds() {
        let cloud = LabeledCloud {
            points: vec![
                Point3::new(0.0, 0.0, 0.0),
                Point3::new(0.2, 0.4, 0.1),
                Point3::new(9.0, 9.0, 9.0),
            ],
            labels: vec![2, 2, 3],
        };
        let e = cloud.extent_of(2).unwrap();
        assert!((e.centroid - Point3::new(0.1, 0.2, 0.05)).norm() < 1e-6);
        assert!((e.max - e.min - nalgebra::Vector3::new(0.2, 0.4, 0.1)).norm() < 1e-6);
        assert!(cloud.extent_of(4).is_none());
    }
}
