//! A geometric grasp-quality score for the baselines: how much of the target lies between
//! the finger pads, and none of it inside the fingers or the palm.

use kinematics::gripper::Grasp;
use nalgebra::Point3;

/// The "points between the fingers" score.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BetweenFingers {
    /// Points between the pads that count as a full score.
    pub full_at: usize,
    /// Half-width of the pads along the grasp's y (m).
    pub pad_half_width: f64,
    /// Extent of the pads along the approach, from the palm (m).
    pub pad_depth: [f64; 2],
    /// Thickness of a finger beyond its pad (m).
    pub finger_thickness: f64,
    /// Depth of the palm along the approach (m): points closer than this hit the hand.
    pub palm_depth: f64,
    /// How far past the first point met the fingertips must reach for a full score (m).
    pub tip_reach: f64,
}

impl Default for BetweenFingers {
    fn default() -> Self {
        Self {
            full_at: 40,
            pad_half_width: 0.01,
            pad_depth: [0.07, 0.112],
            finger_thickness: 0.02,
            palm_depth: 0.066,
            tip_reach: 0.04,
        }
    }
}

impl BetweenFingers {
    /// Score in [0, 1] of `grasp` on the target's points: the share of `full_at` points
    /// between the pads, times how deep the pads reach past the first point met along the
    /// approach (full at `tip_reach`), times how centred the points are between the pads,
    /// and zero when the points between span the whole
    /// opening or a point lies inside a finger or the palm.
    pub fn score(&self, grasp: &Grasp, object: &[Point3<f32>]) -> f64 {
        let inv = grasp.pose.inverse();
        let half = 0.5 * grasp.width;
        let mut between = 0usize;
        let mut first = f64::INFINITY;
        let (mut x_lo, mut x_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in object {
            let q = inv * p.cast::<f64>();
            let (ax, ay) = (q.x.abs(), q.y.abs());
            let in_pads =
                q.z >= self.pad_depth[0] && q.z <= self.pad_depth[1] && ay <= self.pad_half_width;
            if in_pads && ax < half - 0.002 {
                between += 1;
                first = first.min(q.z);
                x_lo = x_lo.min(q.x);
                x_hi = x_hi.max(q.x);
            } else if (in_pads && ax <= half + self.finger_thickness)
                || (q.z > 0.0 && q.z < self.palm_depth && ax <= 0.105 && ay <= 0.03)
            {
                // Inside a finger or the palm.
                return 0.0;
            }
        }
        if between == 0 || x_hi - x_lo > grasp.width - 0.01 {
            return 0.0;
        }
        let count = (between as f64 / self.full_at as f64).min(1.0);
        let reach = ((self.pad_depth[1] - first) / self.tip_reach).clamp(0.0, 1.0);
        // Off-centre grasps push the object aside before both pads touch it.
        let centring = (1.0 - (0.5 * (x_lo + x_hi)).abs() / half).clamp(0.0, 1.0);
        count * reach * centring
    }
}
