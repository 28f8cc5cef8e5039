//! The final ranking: each grasp's quality and collision score combined, best first.

use kinematics::gripper::Grasp;

/// A grasp with its scores.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScoredGrasp {
    /// The grasp (world frame).
    pub grasp: Grasp,
    /// Probability-like quality of the grasp on the target, in [0, 1].
    pub quality: f64,
    /// Probability-like collision with the clutter, in [0, 1].
    pub collision: f64,
    /// The ranking score: quality × (1 − collision), 0 where the collision reaches the
    /// threshold.
    pub score: f64,
}

/// Combines each grasp's `quality` and `collision` and sorts them, best first (ties keep the
/// sampling order); a grasp whose collision is at or above `collides_at` scores 0.
pub fn rank(
    grasps: &[Grasp],
    quality: &[f64],
    collision: &[f64],
    collides_at: f64,
) -> Vec<ScoredGrasp> {
    let mut out: Vec<ScoredGrasp> = grasps
        .iter()
        .zip(quality.iter().zip(collision))
        .map(|(g, (&q, &c))| ScoredGrasp {
            grasp: *g,
            quality: q,
            collision: c,
            score: if c >= collides_at { 0.0 } else { q * (1.0 - c) },
        })
        .collect();
    out.sort_by(|a, b| b.score.total_cmp(&a.score));
    out
}
