//! Whether the adapter takes a trajectory: every check runs before anything moves, a share of
//! the setpoints per cycle, and a refusal names the rule, the setpoint and the joint. The rules are Franka's own (start
//! pose, position limits, velocity, acceleration and jerk by finite differences, as the
//! robot checks them), under the limit scales the trajectory was planned with.

#[cfg(test)]
use kinematics::franka_rules::START_POSE_TOLERANCE;
use kinematics::franka_rules::{CONTROL_PERIOD, StreamChecker, ViolationKind};
use kinematics::{FRANKA_LIMITS, JointLimits, JointVector, SafetyScale};

use crate::messages::{
    MAX_TRAJECTORY_POINTS, Refusal, RobotMode, RobotState, TrajectoryAck, TrajectoryHeader,
    TrajectoryPoint,
};

/// A velocity or acceleration below this counts as at rest (rad/s, rad/s²).
const AT_REST: f64 = 1e-9;

/// A trajectory being checked, a share of its setpoints per cycle, so that however long it
/// is, no cycle of the loop spends more than that share's time on it.
#[derive(Debug, Clone)]
pub struct Validation {
    header: TrajectoryHeader,
    start_tolerance: f64,
    checker: StreamChecker,
    next: usize,
}

impl TrajectoryAck {
    /// The answer to the trajectory `id`: `refusal`, with no rule broken.
    fn of(id: u64, refusal: Refusal) -> Self {
        Self {
            id,
            refusal: refusal as u32,
            joint: 0,
            index: 0,
            value: 0.0,
            limit: 0.0,
        }
    }

    /// A refusal for setpoint `index`'s 0-based `joint`, at `value` against `limit`.
    fn broken(
        id: u64,
        refusal: Refusal,
        index: usize,
        joint: usize,
        value: f64,
        limit: f64,
    ) -> Self {
        Self {
            joint: joint as u32 + 1,
            index: index as u64,
            value,
            limit,
            ..Self::of(id, refusal)
        }
    }
}

impl Validation {
    /// Starts checking trajectory `header` of `len` setpoints for an arm measured in
    /// `state` whose own limits are `robot` (`busy`: another motion runs): the refusal when
    /// the header alone rules it out. The setpoints must keep within Franka's limits under
    /// the header's scales and within the robot's, and start within `start_tolerance` of the
    /// measured configuration.
    pub fn start(
        header: &TrajectoryHeader,
        len: usize,
        state: &RobotState,
        robot: &JointLimits,
        start_tolerance: f64,
        busy: bool,
    ) -> Result<Self, TrajectoryAck> {
        let id = header.id;
        if busy {
            return Err(TrajectoryAck::of(id, Refusal::Busy));
        }
        ready(header, state, start_tolerance)?;
        if id == 0 || len == 0 {
            return Err(TrajectoryAck::of(id, Refusal::Empty));
        }
        if len > MAX_TRAJECTORY_POINTS {
            return Err(TrajectoryAck {
                index: len as u64,
                ..TrajectoryAck::of(id, Refusal::TooLong)
            });
        }
        let scale = SafetyScale {
            velocity: header.velocity_scale,
            acceleration: header.acceleration_scale,
            jerk: header.jerk_scale,
            torque: 1.0,
            position_margin: header.position_margin,
        };
        let limits = FRANKA_LIMITS
            .scaled(&scale)
            .map_err(|_| TrajectoryAck::of(id, Refusal::BadScale))?
            .within(robot);
        Ok(Self {
            header: *header,
            start_tolerance,
            checker: StreamChecker::new(limits, header.start),
            next: 0,
        })
    }

    /// How many setpoints have passed so far.
    pub fn checked(&self) -> usize {
        self.next
    }

    /// Checks up to `budget` more of `points` (the whole trajectory, the same each call); the
    /// answer once every setpoint has passed or one has broken a rule, for an arm measured in
    /// `state` by then. `envelope` is the robot's velocity range at a position where it
    /// depends on the position ([`crate::driver::Driver::velocity_limits`]).
    pub fn advance(
        &mut self,
        points: &[TrajectoryPoint],
        budget: usize,
        state: &RobotState,
        envelope: &dyn Fn(&JointVector) -> Option<(JointVector, JointVector)>,
    ) -> Option<TrajectoryAck> {
        let id = self.header.id;
        let end = (self.next + budget).min(points.len());
        for (k, p) in points.iter().enumerate().take(end).skip(self.next) {
            let values = p.q.iter().chain(&p.dq).chain(&p.ddq);
            if let Some(i) = values.clone().position(|v| !v.is_finite()) {
                let value = values.copied().nth(i).unwrap_or(f64::NAN);
                return Some(TrajectoryAck::broken(
                    id,
                    Refusal::NotFinite,
                    k,
                    i % p.q.len(),
                    value,
                    0.0,
                ));
            }
            if let Err(v) = self.checker.push(&p.q) {
                return Some(TrajectoryAck::broken(
                    id,
                    refusal_of(v.kind),
                    k,
                    v.joint - 1,
                    v.value,
                    v.limit,
                ));
            }
            if k > 0
                && let Some((lower, upper)) = envelope(&points[k - 1].q)
            {
                // The velocity as the robot derives it from the positions commanded.
                for j in 0..p.q.len() {
                    let v = (p.q[j] - points[k - 1].q[j]) / CONTROL_PERIOD;
                    if v > upper[j] || v < lower[j] {
                        let limit = if v > upper[j] { upper[j] } else { lower[j] };
                        return Some(TrajectoryAck::broken(
                            id,
                            Refusal::VelocityLimits,
                            k,
                            j,
                            v,
                            limit,
                        ));
                    }
                }
            }
        }
        self.next = end;
        if end < points.len() {
            return None;
        }
        let last = points[end - 1];
        let moving = (0..last.dq.len())
            .map(|j| (j, last.dq[j]))
            .chain((0..last.ddq.len()).map(|j| (j, last.ddq[j])))
            .find(|(_, v)| v.abs() > AT_REST);
        if let Some((j, v)) = moving {
            return Some(TrajectoryAck::broken(
                id,
                Refusal::NotAtRest,
                end - 1,
                j,
                v,
                AT_REST,
            ));
        }
        // The arm may have been stopped or faulted while the checks ran: judged again as it
        // is now.
        Some(
            ready(&self.header, state, self.start_tolerance).map_or_else(
                |refusal| refusal,
                |()| TrajectoryAck::of(id, Refusal::Accepted),
            ),
        )
    }
}

/// Refused unless the arm is idle without faults, within `tolerance` of where the trajectory
/// starts.
fn ready(
    header: &TrajectoryHeader,
    state: &RobotState,
    tolerance: f64,
) -> Result<(), TrajectoryAck> {
    let id = header.id;
    if RobotMode::from_wire(state.mode) != Some(RobotMode::Idle) || state.errors != 0 {
        return Err(TrajectoryAck::of(id, Refusal::NotReady));
    }
    for (j, (&s, &m)) in header.start.iter().zip(&state.q).enumerate() {
        let off = s - m;
        if off.is_nan() || off.abs() > tolerance {
            return Err(TrajectoryAck::broken(
                id,
                Refusal::StartMismatch,
                0,
                j,
                off,
                tolerance,
            ));
        }
    }
    Ok(())
}

/// The answer to trajectory `header` with `points` for an arm measured in `state`; `busy`
/// when another motion runs: every check at once.
#[cfg(test)]
pub fn check(
    header: &TrajectoryHeader,
    points: &[TrajectoryPoint],
    state: &RobotState,
    busy: bool,
) -> TrajectoryAck {
    match Validation::start(
        header,
        points.len(),
        state,
        &FRANKA_LIMITS,
        START_POSE_TOLERANCE,
        busy,
    ) {
        Ok(mut v) => v
            .advance(points, points.len(), state, &|_| None)
            .expect("every setpoint checked"),
        Err(refusal) => refusal,
    }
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

    /// The check of [`header`]'s trajectory of `len` setpoints begun on an idle arm whose
    /// own limits are `limits`.
    fn validation(len: usize, limits: &JointLimits) -> Validation {
        Validation::start(&header(), len, &idle(), limits, START_POSE_TOLERANCE, false).unwrap()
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
    fn the_robots_own_narrower_limits_bound_a_trajectory_too() {
        // Joint 4 ends 0.4 rad higher, at -1.956 rad: inside the Panda's range, above this
        // robot's (an FR3's joint 4 ends at -0.1458; here at -2.0).
        let points = quintic(0.4);
        let mut robot = FRANKA_LIMITS;
        robot.q_max[3] = -2.0;
        let check_with = |limits: &JointLimits| {
            let mut v = validation(points.len(), limits);
            v.advance(&points, points.len(), &idle(), &|_| None)
                .unwrap()
        };
        assert_eq!(refusal(check_with(&FRANKA_LIMITS)), Refusal::Accepted);
        let a = check_with(&robot);
        assert_eq!(refusal(a), Refusal::PositionLimits);
        assert_eq!((a.joint, a.limit), (4, -2.0));
    }

    #[test]
    fn a_position_dependent_velocity_envelope_bounds_a_trajectory() {
        // Joint 4's upper velocity bound falls to zero 0.3 rad above the start: the quintic
        // of 0.4 rad runs into it, the one of 0.2 rad does not.
        let envelope = |q: &JointVector| {
            let mut upper = [10.0; 7];
            upper[3] = (2.0 * 5.0 * (READY[3] + 0.3 - q[3]).max(0.0)).sqrt();
            Some(([-10.0; 7], upper))
        };
        let run = |points: &[TrajectoryPoint]| {
            let mut v = validation(points.len(), &FRANKA_LIMITS);
            v.advance(points, points.len(), &idle(), &envelope).unwrap()
        };
        assert_eq!(refusal(run(&quintic(0.2))), Refusal::Accepted);
        let a = run(&quintic(0.4));
        assert_eq!(refusal(a), Refusal::VelocityLimits);
        assert_eq!(a.joint, 4);
        assert!(a.value > a.limit, "{}", a.reason());
    }

    #[test]
    fn checked_a_share_per_cycle_a_trajectory_gets_the_same_answer() {
        let mut jump = quintic(0.2);
        jump[1500].q[0] += 2e-6;
        for points in [quintic(0.2), jump] {
            let whole = check(&header(), &points, &idle(), false);
            let mut v = validation(points.len(), &FRANKA_LIMITS);
            let mut cycles = 1;
            let sliced = loop {
                if let Some(a) = v.advance(&points, 300, &idle(), &|_| None) {
                    break a;
                }
                assert_eq!(v.checked(), 300 * cycles);
                cycles += 1;
            };
            assert_eq!(sliced, whole);
            assert!(cycles > 1);
        }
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
