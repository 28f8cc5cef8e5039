//! Blocking objects: when every good grasp of the target collides with the clutter, each
//! other object j is scored by how much removing it lowers the collision score of the
//! target's grasps, α_j = Σ_g q(g) · (C(X, g) − C(X̂_j, g)) / Σ_g q(g), where X̂_j is the scene
//! with j's points flattened onto the table and q the grasp's quality. CollisionNet gives C
//! on the scene crop when it is loaded (the learned methods), else the voxel checker on the
//! whole cloud; the most blocking object is removed first.

use kinematics::camera::LabelImage;
use kinematics::gripper::Gripper;
use perception::removal::without_object;

use super::collision::voxel::VoxelChecker;
use super::learned::Clouds;
use super::learned::scorer::Scorer;
use super::pipeline::{GraspPlan, GraspPlanConfig};
use super::ranking::ScoredGrasp;
use crate::error::Result;
use crate::threads::{cores, in_shares};

/// One object's blocking score.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blocker {
    /// Its instance label.
    pub label: u16,
    /// α: how much its removal frees the target's grasps, in [−1, 1]: the quality-weighted
    /// drop of the collision score when it is gone ([`rank_blockers`]), or the score-weighted
    /// share of the refused pick motions that clear the scene without it (the executive's
    /// path check).
    pub alpha: f64,
    /// Grasps of the target that collide now and are free without it (collision score
    /// ≥ 0.5 with it, < 0.5 without; or a motion refused with it, clear without).
    pub freed: usize,
}

/// The objects of `plan`'s scene other than `target`, most blocking first (ties by label),
/// scored over the target's grasps of positive quality — with `collision_net` when given.
pub fn rank_blockers(
    plan: &GraspPlan,
    target: u16,
    gripper: &Gripper,
    config: &GraspPlanConfig,
    collision_net: Option<&Scorer>,
) -> Result<Vec<Blocker>> {
    let grasps: Vec<&ScoredGrasp> = plan.ranked.iter().filter(|s| s.quality > 0.0).collect();
    let poses: Vec<_> = grasps.iter().map(|s| s.grasp).collect();
    let clouds = &plan.clouds;
    let plane = &clouds.plane;
    // C(X', g) for every grasp, X' the observed scene without `removed`, scored on the
    // calling thread only when `serial`.
    let collisions = |removed: Option<u16>, serial: bool| -> Result<Vec<f64>> {
        match collision_net {
            Some(net) => {
                let scene = match removed {
                    Some(label) => without_object(&clouds.scene, label, plane),
                    None => clouds.scene.clone(),
                };
                let context = net.context(&Clouds::with_scene(clouds, &scene, target))?;
                if serial {
                    context.on_one_thread().score(&poses)
                } else {
                    context.score(&poses)
                }
            }
            None => {
                let cloud = match removed {
                    Some(label) => without_object(&clouds.cloud, label, plane),
                    None => clouds.cloud.clone(),
                };
                let checker = VoxelChecker::new(&cloud, target, plane, &config.voxel);
                Ok(poses
                    .iter()
                    .map(|g| checker.collision(gripper, g, false))
                    .collect())
            }
        }
    };
    let total: f64 = grasps.iter().map(|s| s.quality).sum();
    let before = collisions(None, false)?;
    let searched = if collision_net.is_some() {
        &clouds.scene
    } else {
        &clouds.cloud
    };
    let labels = other_objects(&searched.labels, target);
    let blocker = |label: u16| -> Result<Blocker> {
        let after = collisions(Some(label), true)?;
        let (mut drop, mut freed) = (0.0, 0);
        for ((s, c), a) in grasps.iter().zip(&before).zip(&after) {
            drop += s.quality * (c - a);
            if *c >= 0.5 && *a < 0.5 {
                freed += 1;
            }
        }
        Ok(Blocker {
            label,
            alpha: if total > 0.0 { drop / total } else { 0.0 },
            freed,
        })
    };
    // The objects split over the cores, each scene without one encoded and scored apart.
    let mut out = in_shares(&labels, cores(), 1, "blocker ranking", |_, part| {
        part.iter().map(|&l| blocker(l)).collect::<Result<Vec<_>>>()
    })?
    .concat();
    most_blocking_first(&mut out);
    Ok(out)
}

/// The objects among `labels` (a cloud's point labels) other than `target`, each once, in
/// label order: the candidate blockers.
pub fn other_objects(labels: &[u16], target: u16) -> Vec<u16> {
    let mut out: Vec<u16> = labels
        .iter()
        .copied()
        .filter(|l| *l != target && LabelImage::object_index(*l).is_some())
        .collect();
    out.sort_unstable();
    out.dedup();
    out
}

/// Sorts `blockers` most blocking first, ties by label.
pub fn most_blocking_first(blockers: &mut [Blocker]) {
    blockers.sort_by(|a, b| b.alpha.total_cmp(&a.alpha).then(a.label.cmp(&b.label)));
}
