//! Axis-aligned crops and voxel downsampling of clouds.

use std::collections::HashMap;

use nalgebra::{Point3, Vector3};

use crate::cloud::LabeledCloud;

/// Indices of the points inside the box `centre ± half` (base frame axes).
pub fn crop_box(cloud: &LabeledCloud, centre: &Point3<f32>, half: &Vector3<f32>) -> Vec<usize> {
    (0..cloud.len())
        .filter(|&i| {
            let d = cloud.points[i] - centre;
            d.x.abs() <= half.x && d.y.abs() <= half.y && d.z.abs() <= half.z
        })
        .collect()
}

/// One index per occupied voxel of side `voxel` (the first point in each), in input order.
pub fn voxel_downsample(points: &[Point3<f32>], indices: &[usize], voxel: f32) -> Vec<usize> {
    let mut seen: HashMap<[i32; 3], ()> = HashMap::with_capacity(indices.len() / 4);
    indices
        .iter()
        .copied()
        .filter(|&i| {
            let p = points[i];
            let key = [
                (p.x / voxel).floor() as i32,
                (p.y / voxel).floor() as i32,
                (p.z / voxel).floor() as i32,
            ];
            seen.insert(key, ()).is_none()
        })
        .collect()
}

/// Mean of the points.
pub fn centroid(points: &[Point3<f32>]) -> Option<Point3<f32>> {
    (!points.is_empty()).then(|| {
        Point3::from(
            points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / points.len() as f32,
        )
    })
}
