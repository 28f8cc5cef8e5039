//! Whether the adapter takes a trajectory: every check runs before anything moves, and a
//! refusal names the rule, the setpoint and the joint. The rules are Franka's own (start
//! pose, position limits, velocity, acceleration and jerk by finite differences, as the
//! robot checks them), under the limit scales the trajectory was planned with.

use kinematics::franka_rules::{START_POSE_TOLERANCE, StreamChecker, ViolationKind};
use kinematics::{FRANKA_LIMITS, SafetyScale};

use crate::messages::{
    MAX_TRAJECTORY_POINTS, Refusal, RobotMode, RobotState, TrajectoryAck, TrajectoryHeader,
    TrajectoryPoint,
};

/// A velocity or acceleration below this counts as at rest (rad/s, rad/s²).
const AT_REST: f64 = 1e-9;

/// The answer to trajectory `header` with `points` for an arm measured in `state`; `busy`
/// when another motion runs.
pub fn check(
    header: &TrajectoryHeader,
    points: &[TrajectoryPoint],
    state: &RobotState,
    busy: bool,
) -> TrajectoryAck {
    let ack = |refusal: Refusal| TrajectoryAck {
        id: header.id,
        refusal: refusal as u32,
        joint: 0,
        index: 0,
        value: 0.0,
        limit: 0.0,
    };
    let broken =
        |refusal: Refusal, index: usize, joint: usize, value: f64, limit: f64| TrajectoryAck {
            joint: joint as u32 + 1,
            index: index as u64,
            value,
            limit,
            ..ack(refusal)
        };
    if busy {
        return ack(Refusal::Busy);
    }
    if RobotMode::from_wire(state.mode) != Some(RobotMode::Idle) || state.errors != 0 {
        return ack(Refusal::NotReady);
    }
    if header.id == 0 || points.is_empty() {
        return ack(Refusal::Empty);
    }
    if points.len() > MAX_TRAJECTORY_POINTS {
        return TrajectoryAck {
            index: points.len() as u64,
            ..ack(Refusal::TooLong)
        };
    }
    let scale = SafetyScale {
        velocity: header.velocity_scale,
        acceleration: header.acceleration_scale,
        jerk: header.jerk_scale,
        torque: 1.0,
        position_margin: header.position_margin,
    };
    let Ok(limits) = FRANKA_LIMITS.scaled(&scale) else {
        return ack(Refusal::BadScale);
    };
    for (j, (&s, &m)) in header.start.iter().zip(&state.q).enumerate() {
        let off = s - m;
        if off.is_nan() || off.abs() > START_POSE_TOLERANCE {
            return broken(Refusal::StartMismatch, 0, j, off, START_POSE_TOLERANCE);
        }
    }
    for (k, p) in points.iter().enumerate() {
        let values = p.q.iter().chain(&p.dq).chain(&p.ddq);
        if let Some(i) = values.clone().position(|v| !v.is_finite()) {
            let value = values.copied().nth(i).unwrap_or(f64::NAN);
            return broken(Refusal::NotFinite, k, i % p.q.len(), value, 0.0);
        }
    }
    let mut checker = StreamChecker::new(limits, header.start);
    for (k, p) in points.iter().enumerate() {
        if let Err(v) = checker.push(&p.q) {
            return broken(refusal_of(v.kind), k, v.joint - 1, v.value, v.limit);
        }
    }
    let last = points[points.len() - 1];
    if let Some(j) = (0..last.dq.len()).find(|&j| last.dq[j].abs() > AT_REST) {
        return broken(Refusal::NotAtRest, points.len() - 1, j, last.dq[j], AT_REST);
    }
    if let Some(j) = (0..last.ddq.len()).find(|&j| last.ddq[j].abs() > AT_REST) {
        return broken(
            Refusal::NotAtRest,
            points.len() - 1,
            j,
            last.ddq[j],
            AT_REST,
        );
    }
    ack(Refusal::Accepted)
}

fn refusal_of(kind: ViolationKind) -> Refusal {
    match kind {
        ViolationKind::StartPoseInvalid => Refusal::StartPoseInvalid,
        ViolationKind::PositionLimits => Refusal::PositionLimits,
        ViolationKind::VelocityLimits => Refusal::VelocityLimits,
        ViolationKind::VelocityDiscontinuity => Refusal::VelocityDiscontinuity,
        ViolationKind::AccelerationDiscontinuity => Refusal::AccelerationDiscontinuity,
        ViolationKind::NotFinite => Refusal::NotFinite,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

    fn header() -> TrajectoryHeader {
        TrajectoryHeader {
            id: 1,
            start: READY,
            velocity_scale: 0.5,
            acceleration_scale: 0.25,
            jerk_scale: 0.1,
            position_margin: 0.001,
        }
    }

    /// 2 s of joint 4 moving by `amplitude` rad on a quintic, from rest to rest.
    fn quintic(amplitude: f64) -> Vec<TrajectoryPoint> {
        (0..=2000)
            .map(|k| {
                let s = k as f64 / 2000.0;
                let mut p = TrajectoryPoint {
                    q: READY,
                    dq: [0.0; 7],
                    ddq: [0.0; 7],
                };
                p.q[3] += amplitude * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
                p.dq[3] =
                    amplitude * (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / 2.0;
                p
            })
            .collect()
    }

    fn idle() -> RobotState {
        RobotState {
            q: READY,
            ..RobotState::zeroed()
        }
    }

    fn refusal(a: TrajectoryAck) -> Refusal {
        Refusal::from_wire(a.refusal).unwrap()
    }

    #[test]
    fn a_smooth_motion_from_where_the_arm_is_is_accepted() {
        let ack = check(&header(), &quintic(0.2), &idle(), false);
        assert_eq!(refusal(ack), Refusal::Accepted, "{}", ack.reason());
    }

    #[test]
    fn each_broken_rule_is_refused_by_name_before_anything_moves() {
        let good = quintic(0.2);
        let h = header();
        assert_eq!(refusal(check(&h, &good, &idle(), true)), Refusal::Busy);
        let reflex = RobotState {
            mode: RobotMode::Reflex as u32,
            ..idle()
        };
        assert_eq!(refusal(check(&h, &good, &reflex, false)), Refusal::NotReady);
        assert_eq!(refusal(check(&h, &[], &idle(), false)), Refusal::Empty);
        let zero = TrajectoryHeader { id: 0, ..h };
        assert_eq!(refusal(check(&zero, &good, &idle(), false)), Refusal::Empty);
        let scale = TrajectoryHeader {
            jerk_scale: 1.5,
            ..h
        };
        assert_eq!(
            refusal(check(&scale, &good, &idle(), false)),
            Refusal::BadScale
        );
        let mut elsewhere = idle();
        elsewhere.q[1] += 0.01;
        let a = check(&h, &good, &elsewhere, false);
        assert_eq!((refusal(a), a.joint), (Refusal::StartMismatch, 2));
        let mut nan = good.clone();
        nan[700].ddq[5] = f64::NAN;
        let a = check(&h, &nan, &idle(), false);
        assert_eq!((refusal(a), a.index, a.joint), (Refusal::NotFinite, 700, 6));
        // Twice as far in the same time breaks the halved velocity limit of joint 4.
        let a = check(&h, &quintic(2.0), &idle(), false);
        assert_eq!((refusal(a), a.joint), (Refusal::VelocityLimits, 4));
        assert!(
            a.reason().contains("velocity_limits_violation at setpoint"),
            "{}",
            a.reason()
        );
        let mut jump = good.clone();
        jump[1000].q[0] += 2e-6;
        let a = check(&h, &jump, &idle(), false);
        assert_eq!(
            (refusal(a), a.index, a.joint),
            (Refusal::AccelerationDiscontinuity, 1000, 1)
        );
        let mut moving = good.clone();
        moving.truncate(1000);
        assert_eq!(
            refusal(check(&h, &moving, &idle(), false)),
            Refusal::NotAtRest
        );
        let too_long = vec![good[0]; MAX_TRAJECTORY_POINTS + 1];
        assert_eq!(
            refusal(check(&h, &too_long, &idle(), false)),
            Refusal::TooLong
        );
    }
}
