//! Axis-aligned crops and voxel downsampling of clouds.

use std::collections::HashSet;
use std::hash::{BuildHasherDefault, Hasher};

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
    let mut seen: HashSet<[i32; 3], BuildHasherDefault<VoxelHasher>> =
        HashSet::with_capacity_and_hasher(indices.len() / 4, Default::default());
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
            seen.insert(key)
        })
        .collect()
}

/// A multiply-and-rotate hash of voxel keys (the Fx hash): the standard hasher's
/// resistance to crafted keys costs a third of the downsampling, and voxel keys of a depth
/// frame are not crafted.
#[derive(Debug, Default, Clone, Copy)]
struct VoxelHasher(u64);

impl Hasher for VoxelHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.0 = (self.0.rotate_left(5) ^ u64::from_le_bytes(word))
                .wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
        }
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

/// Mean of the points.
pub fn centroid(points: &[Point3<f32>]) -> Option<Point3<f32>> {
    (!points.is_empty()).then(|| {
        Point3::from(
            points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / points.len() as f32,
        )
    })
}
