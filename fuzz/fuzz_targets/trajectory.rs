//! A trajectory as the adapter receives it: a header and setpoints of arbitrary numbers (NaN,
//! infinities, huge values included), checked against Franka's rules for an arm at rest at the
//! ready pose: every setpoint passes or one is refused with its reason; it never panics.
#![no_main]

use hw::adapter::validate::Validation;
use hw::messages::{RobotState, TrajectoryHeader, TrajectoryPoint};
use kinematics::FRANKA_LIMITS;
use kinematics::franka_rules::START_POSE_TOLERANCE;
use libfuzzer_sys::fuzz_target;

const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// The bytes as f64s, eight at a time; what is left over is dropped.
fn numbers(data: &[u8]) -> Vec<f64> {
    data.chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("eight bytes")))
        .collect()
}

fuzz_target!(|data: &[u8]| {
    let v = numbers(data);
    if v.len() < 4 {
        return;
    }
    let header = TrajectoryHeader {
        id: 1,
        start: READY,
        velocity_scale: v[0],
        acceleration_scale: v[1],
        jerk_scale: v[2],
        position_margin: v[3],
    };
    let points: Vec<TrajectoryPoint> = v[4..]
        .chunks_exact(21)
        .take(2000)
        .map(|c| TrajectoryPoint {
            q: std::array::from_fn(|j| READY[j] + c[j]),
            dq: std::array::from_fn(|j| c[7 + j]),
            ddq: std::array::from_fn(|j| c[14 + j]),
        })
        .collect();
    let state = RobotState {
        q: READY,
        ..RobotState::zeroed()
    };
    if let Ok(mut check) = Validation::start(
        &header,
        points.len(),
        &state,
        &FRANKA_LIMITS,
        START_POSE_TOLERANCE,
        false,
    ) {
        let _ = check.advance(&points, points.len(), &state, &|_| None);
    }
});
