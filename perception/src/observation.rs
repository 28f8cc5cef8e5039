//! One observation to the planner's inputs: the table plane, the target's cloud X_o and the
//! scene crop X around it, each down-sampled by farthest-point sampling.

use kinematics::camera::LabelImage;
use nalgebra::{Point3, Vector3};

use crate::cloud::LabeledCloud;
use crate::crop::{centroid, crop_box, voxel_downsample};
use crate::error::{PerceptionError, Result};
use crate::fps::farthest_point_sampling;
use crate::plane::{Plane, RansacConfig, drop_below, fit_table_plane};

/// Settings of the target pipeline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetConfig {
    /// Half-extents of the scene crop around the target's centroid (m).
    pub crop_half_extents: Vector3<f32>,
    /// Points in the scene crop X.
    pub scene_points: usize,
    /// Points in the target cloud X_o.
    pub object_points: usize,
    /// Voxel size of the downsampling before farthest-point sampling (m).
    pub voxel: f32,
    /// Points more than this under the table are dropped (m).
    pub below_table: f32,
    /// The table plane's RANSAC.
    pub ransac: RansacConfig,
    /// Seed of the sampling.
    pub seed: u64,
}

impl Default for TargetConfig {
    fn default() -> Self {
        Self {
            crop_half_extents: Vector3::new(0.2, 0.2, 0.2),
            scene_points: 4096,
            object_points: 1024,
            voxel: 0.005,
            below_table: 0.01,
            ransac: RansacConfig::default(),
            seed: 0,
        }
    }
}

/// What the planner gets for one target.
#[derive(Debug, Clone, PartialEq)]
pub struct TargetClouds {
    /// The table plane.
    pub plane: Plane,
    /// The whole cloud above the table, labelled (for X̂_j and path checks).
    pub cloud: LabeledCloud,
    /// X_o: the target's points, `object_points` of them.
    pub object: Vec<Point3<f32>>,
    /// X: the scene crop around the target, `scene_points` of them, labelled.
    pub scene: LabeledCloud,
    /// The target's centroid.
    pub centroid: Point3<f32>,
}

/// Table plane, target cloud and scene crop for the object labelled `target`.
pub fn perceive_target(
    cloud: &LabeledCloud,
    target: u16,
    config: &TargetConfig,
) -> Result<TargetClouds> {
    if target == LabelImage::NONE || target == LabelImage::TABLE {
        return Err(PerceptionError::Target {
            label: target,
            reason: "is not an object label".into(),
        });
    }
    let plane = fit_table_plane(&cloud.points, &config.ransac)?;
    let cloud = drop_below(cloud, &plane, config.below_table);
    let object_all = cloud.with_label(target);
    let centre = centroid(&object_all).ok_or_else(|| PerceptionError::Target {
        label: target,
        reason: "no point of the target is visible".into(),
    })?;
    // X_o and X are sampled apart: the scene crop on a second thread.
    let (object, scene) = std::thread::scope(|scope| {
        let scene = scope.spawn(|| {
            let crop = crop_box(&cloud, &centre, &config.crop_half_extents);
            let crop = voxel_downsample(&cloud.points, &crop, config.voxel);
            let cropped = cloud.select(&crop);
            let picks = farthest_point_sampling(&cropped.points, config.scene_points, config.seed);
            cropped.select(&picks)
        });
        let all: Vec<usize> = (0..object_all.len()).collect();
        let object_idx = voxel_downsample(&object_all, &all, config.voxel * 0.5);
        let object_pts: Vec<Point3<f32>> = object_idx.iter().map(|&i| object_all[i]).collect();
        let object: Vec<Point3<f32>> =
            farthest_point_sampling(&object_pts, config.object_points, config.seed)
                .into_iter()
                .map(|i| object_pts[i])
                .collect();
        (object, scene.join())
    });
    let scene = scene.map_err(|_| PerceptionError::Target {
        label: target,
        reason: "the scene crop's sampling thread panicked".into(),
    })?;
    Ok(TargetClouds {
        plane,
        cloud,
        object,
        scene,
        centroid: centre,
    })
}
