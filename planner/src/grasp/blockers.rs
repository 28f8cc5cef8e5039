//! Blocking objects: when every good grasp of the target collides with the clutter, each
//! other object j is scored by how much removing it lowers the collision score of the
//! target's grasps, α_j = Σ_g q(g) · (C(X, g) − C(X̂_j, g)) / Σ_g q(g), where X̂_j is the scene
//! with j's points flattened onto the table and q the grasp's quality. The voxel checker
//! gives C until the learned CollisionNet exists; the most blocking object is removed first.

use kinematics::camera::LabelImage;
use kinematics::gripper::Gripper;
use perception::removal::without_object;

use super::collision::voxel::VoxelChecker;
use super::pipeline::{GraspPlan, GraspPlanConfig};

/// One object's blocking score.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blocker {
    /// Its instance label.
    pub label: u16,
    /// α: the quality-weighted drop of the collision score when it is gone, in [−1, 1].
    pub alpha: f64,
    /// Grasps of the target that collide now and are free without it.
    pub freed: usize,
}

/// The objects of `plan`'s scene other than `target`, most blocking first (ties by label),
/// scored over the target's grasps of positive quality.
pub fn rank_blockers(
    plan: &GraspPlan,
    target: u16,
    gripper: &Gripper,
    config: &GraspPlanConfig,
) -> Vec<Blocker> {
    let grasps: Vec<_> = plan.ranked.iter().filter(|s| s.quality > 0.0).collect();
    let total: f64 = grasps.iter().map(|s| s.quality).sum();
    let cloud = &plan.clouds.cloud;
    let plane = &plan.clouds.plane;
    let now = VoxelChecker::new(cloud, target, plane, &config.voxel);
    let before: Vec<f64> = grasps
        .iter()
        .map(|s| now.collision(gripper, &s.grasp, false))
        .collect();
    let mut labels: Vec<u16> = cloud
        .labels
        .iter()
        .copied()
        .filter(|l| *l != target && LabelImage::object_index(*l).is_some())
        .collect();
    labels.sort_unstable();
    labels.dedup();
    let mut out: Vec<Blocker> = labels
        .into_iter()
        .map(|label| {
            let without = without_object(cloud, label, plane);
            let checker = VoxelChecker::new(&without, target, plane, &config.voxel);
            let (mut drop, mut freed) = (0.0, 0);
            for (s, c) in grasps.iter().zip(&before) {
                let after = checker.collision(gripper, &s.grasp, false);
                drop += s.quality * (c - after);
                if *c > after {
                    freed += 1;
                }
            }
            Blocker {
                label,
                alpha: if total > 0.0 { drop / total } else { 0.0 },
                freed,
            }
        })
        .collect();
    out.sort_by(|a, b| b.alpha.total_cmp(&a.alpha).then(a.label.cmp(&b.label)));
    out
}
