//! Which cloud each network reads, and the clouds of one observation as the networks take
//! them.

use nalgebra::Point3;
use perception::cloud::LabeledCloud;
use perception::observation::TargetClouds;

use super::cloud_input::{CloudInput, centre_of};
use super::grouping::GroupSpec;
use super::manifest::{Manifest, ModelEntry, model_error};
use crate::error::Result;

/// Which cloud a network reads, with which features and grouping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cloud {
    /// The scene crop (else the target's points).
    pub scene: bool,
    /// The target mask as a fourth feature.
    pub mask: bool,
    /// Grouping sizes.
    pub spec: GroupSpec,
}

impl Cloud {
    /// The cloud of `entry`.
    pub fn of(manifest: &Manifest, entry: &ModelEntry) -> Result<Cloud> {
        let groups = &manifest.config.groups;
        match entry.cloud.as_str() {
            "object" => Ok(Cloud {
                scene: false,
                mask: false,
                spec: groups.object,
            }),
            "scene" => Ok(Cloud {
                scene: true,
                mask: entry.mask_feature,
                spec: groups.scene,
            }),
            other => Err(model_error(
                &manifest.dir.join("manifest.json"),
                format!("unknown cloud {other:?}"),
            )),
        }
    }
}

/// The clouds of one target as the networks read them.
#[derive(Debug, Clone)]
pub struct Clouds<'a> {
    /// X_o.
    pub object: &'a [Point3<f32>],
    /// X, labelled.
    pub scene: &'a LabeledCloud,
    /// The target's label in `scene`.
    pub target: u16,
    /// The centring point (mean of X_o).
    pub centre: Point3<f32>,
}

impl<'a> Clouds<'a> {
    /// The clouds of `clouds` for the target labelled `target`.
    pub fn of(clouds: &'a TargetClouds, target: u16) -> Clouds<'a> {
        Clouds::with_scene(clouds, &clouds.scene, target)
    }

    /// As [`Clouds::of`] with another scene crop (the scene without a blocker, X̂_j).
    pub fn with_scene(clouds: &'a TargetClouds, scene: &'a LabeledCloud, target: u16) -> Self {
        Clouds {
            object: &clouds.object,
            scene,
            target,
            centre: centre_of(&clouds.object),
        }
    }

    /// The encoder input of `cloud`.
    pub fn input(&self, cloud: &Cloud) -> CloudInput {
        if !cloud.scene {
            return CloudInput::new(self.object, None, &self.centre, &cloud.spec);
        }
        let mask: Option<Vec<bool>> = cloud.mask.then(|| {
            self.scene
                .labels
                .iter()
                .map(|l| *l == self.target)
                .collect()
        });
        CloudInput::new(
            &self.scene.points,
            mask.as_deref(),
            &self.centre,
            &cloud.spec,
        )
    }
}
