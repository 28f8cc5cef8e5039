//! One target's grasp planning from one observation: clouds, proposals, scores, ranking.
//! The methods are the paper's baselines until the learned cascade exists.

use kinematics::camera::{DepthImage, Intrinsics, LabelImage};
use kinematics::gripper::Gripper;
use nalgebra::{Isometry3, Point3};
use perception::cloud::depth_to_cloud;
use perception::observation::{TargetClouds, TargetConfig, perceive_target};

use super::collision::voxel::{VoxelChecker, VoxelConfig};
use super::quality::BetweenFingers;
use super::ranking::{ScoredGrasp, rank};
use super::sampler::SurfaceNormalSampler;
use crate::error::{PlannerError, Result};

/// A grasp-planning method: sampler + scorers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Surface-normal sampler, points-between-fingers quality, no collision check.
    SurfaceNormal,
    /// Surface-normal sampler and quality, voxel checker on the clutter (target excluded).
    Voxel,
    /// As `Voxel`, with the target's own cubes in the checker too.
    VoxelWithTarget,
}

impl Method {
    /// Every method, in the order of the command line.
    pub const ALL: [Method; 3] = [
        Method::SurfaceNormal,
        Method::Voxel,
        Method::VoxelWithTarget,
    ];

    /// The method's command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Method::SurfaceNormal => "surface-normal",
            Method::Voxel => "voxel",
            Method::VoxelWithTarget => "voxel-target",
        }
    }

    /// The method called `name`.
    pub fn from_name(name: &str) -> Result<Method> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| PlannerError::InvalidInput {
                what: "method".into(),
                reason: format!(
                    "unknown method {name:?}; known: {}",
                    Self::ALL.map(|m| m.name()).join(", ")
                ),
            })
    }
}

/// One observation from the wrist camera.
#[derive(Debug, Clone, Copy)]
pub struct Observation<'a> {
    /// Depth image.
    pub depth: &'a DepthImage,
    /// Instance labels of the same size.
    pub labels: &'a LabelImage,
    /// The camera's intrinsics.
    pub intrinsics: &'a Intrinsics,
    /// World ← optical frame.
    pub camera: Isometry3<f64>,
}

/// Settings of grasp planning.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GraspPlanConfig {
    /// Clouds of the target.
    pub target: TargetConfig,
    /// The sampler.
    pub sampler: SurfaceNormalSampler,
    /// The quality score.
    pub quality: BetweenFingers,
    /// The voxel checker.
    pub voxel: VoxelConfig,
}

/// What grasp planning produced.
#[derive(Debug, Clone)]
pub struct GraspPlan {
    /// The target's clouds.
    pub clouds: TargetClouds,
    /// Every proposal with its scores, best first.
    pub ranked: Vec<ScoredGrasp>,
}

/// Plans grasps for the object labelled `target` in `observation` with `method`.
pub fn plan_grasps(
    observation: &Observation<'_>,
    target: u16,
    method: Method,
    gripper: &Gripper,
    config: &GraspPlanConfig,
) -> Result<GraspPlan> {
    let cloud = depth_to_cloud(
        observation.depth,
        Some(observation.labels),
        observation.intrinsics,
        &observation.camera,
    )
    .map_err(|e| PlannerError::InvalidInput {
        what: "observation".into(),
        reason: e.to_string(),
    })?;
    let clouds = perceive_target(&cloud, target, &config.target).map_err(|e| {
        PlannerError::InvalidInput {
            what: "target".into(),
            reason: e.to_string(),
        }
    })?;
    let eye: Point3<f32> = Point3::from(observation.camera.translation.vector.cast::<f32>());
    let grasps: Vec<_> = config
        .sampler
        .sample(&clouds.object, &eye)
        .iter()
        .map(|g| config.quality.preshape(g, &clouds.object))
        .collect();
    let quality = |g: &_| config.quality.score(g, &clouds.object);
    let ranked = match method {
        Method::SurfaceNormal => rank(&grasps, quality, |_| 0.0),
        Method::Voxel | Method::VoxelWithTarget => {
            let checker = VoxelChecker::new(&clouds.cloud, target, &clouds.plane, &config.voxel);
            let with_target = method == Method::VoxelWithTarget;
            rank(&grasps, quality, |g| {
                checker.collision(gripper, g, with_target)
            })
        }
    };
    Ok(GraspPlan { clouds, ranked })
}
