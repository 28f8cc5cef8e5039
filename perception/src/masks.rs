//! Instance masks for depth frames that come without any (a real depth camera): the table
//! plane by RANSAC, the points above it clustered into objects, each object's pixels
//! labelled — and each object's label kept from one frame to the next by where it lies, so
//! that the executive's target is the same object before and after a pick.

use kinematics::camera::{DepthImage, Intrinsics, LabelImage};
use nalgebra::{Isometry3, Point3};

use crate::cloud::depth_to_pixel_cloud;
use crate::cluster::{ClusterConfig, object_clusters};
use crate::crop::centroid;
use crate::error::Result;
use crate::plane::{RansacConfig, fit_table_plane};

/// Settings of the mask maker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaskConfig {
    /// The table plane's RANSAC.
    pub ransac: RansacConfig,
    /// The clustering of the points above the table.
    pub cluster: ClusterConfig,
    /// How far an object's centroid may move between frames and keep its label (m).
    pub track_radius: f32,
}

impl Default for MaskConfig {
    /// 4 cm: an object nudged by a neighbour's pick keeps its label; objects on the table
    /// stand further apart than that, centre to centre.
    fn default() -> Self {
        Self {
            ransac: RansacConfig::default(),
            cluster: ClusterConfig::default(),
            track_radius: 0.04,
        }
    }
}

/// True when `labels` marks no object: the frame came without masks.
pub fn has_no_masks(labels: &LabelImage) -> bool {
    labels.data.iter().all(|l| *l == LabelImage::NONE)
}

/// Labels frames without masks, remembering where each labelled object was last seen.
#[derive(Debug, Clone, Default)]
pub struct MaskMaker {
    config: MaskConfig,
    seen: Vec<(u16, Point3<f32>)>,
    next: usize,
}

impl MaskMaker {
    /// A mask maker that has seen nothing yet.
    pub fn new(config: MaskConfig) -> Self {
        Self {
            config,
            seen: Vec::new(),
            next: 0,
        }
    }

    /// The instance labels of `depth` seen from `camera` (world ← optical frame): the table
    /// plane's points [`LabelImage::TABLE`], each object's an object label, the rest
    /// [`LabelImage::NONE`]. An object within `track_radius` of one the last frame labelled
    /// keeps that label (the nearest pairs first); the others get labels never used before,
    /// the largest first.
    pub fn label(
        &mut self,
        depth: &DepthImage,
        intrinsics: &Intrinsics,
        camera: &Isometry3<f64>,
    ) -> Result<LabelImage> {
        let (cloud, pixels) = depth_to_pixel_cloud(depth, None, intrinsics, camera)?;
        let plane = fit_table_plane(&cloud.points, &self.config.ransac)?;
        let mut labels = LabelImage::empty(depth.width, depth.height);
        let table = self.config.cluster.above_table;
        for (p, &px) in cloud.points.iter().zip(&pixels) {
            if plane.height(p).abs() <= table.max(self.config.ransac.threshold) {
                labels.data[px] = LabelImage::TABLE;
            }
        }
        let clusters = object_clusters(&cloud.points, &plane, &self.config.cluster);
        let centres: Vec<Point3<f32>> = clusters
            .iter()
            .map(|c| {
                let pts: Vec<Point3<f32>> = c.iter().map(|&i| cloud.points[i]).collect();
                centroid(&pts).unwrap_or_else(Point3::origin)
            })
            .collect();
        let assigned = self.assign(&centres);
        for (cluster, label) in clusters.iter().zip(&assigned) {
            for &i in cluster {
                labels.data[pixels[i]] = *label;
            }
        }
        self.seen = assigned.into_iter().zip(centres).collect();
        Ok(labels)
    }

    /// A label for each of `centres` (largest cluster first): the last frame's nearest
    /// within the track radius, else a new one.
    fn assign(&mut self, centres: &[Point3<f32>]) -> Vec<u16> {
        let r = self.config.track_radius;
        let mut pairs: Vec<(f32, usize, usize)> = Vec::new();
        for (i, c) in centres.iter().enumerate() {
            for (j, (_, s)) in self.seen.iter().enumerate() {
                let d = (c - s).norm();
                if d <= r {
                    pairs.push((d, i, j));
                }
            }
        }
        pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut labels: Vec<Option<u16>> = vec![None; centres.len()];
        let mut taken = vec![false; self.seen.len()];
        for (_, i, j) in pairs {
            if labels[i].is_none() && !taken[j] {
                labels[i] = Some(self.seen[j].0);
                taken[j] = true;
            }
        }
        labels
            .into_iter()
            .map(|l| {
                l.unwrap_or_else(|| {
                    let fresh = LabelImage::object_label(self.next);
                    self.next += 1;
                    fresh
                })
            })
            .collect()
    }
}
