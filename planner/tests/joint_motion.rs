//! Joint trajectories: property tests over random start/goal pairs against Franka's rules
//! and an independent time-optimality bound.

use kinematics::franka_rules::StreamChecker;
use kinematics::{DOF, JointVector};
use planner::motion::{JointTrajectory, Motion, MotionLimits, Segment, SegmentKind, SegmentPath};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Time-optimal rest-to-rest duration of one joint moving `d` under limits v, a, j —
/// the third-order profile in closed form, written independently of Ruckig.
fn single_joint_min_time(d: f64, v: f64, a: f64, j: f64) -> f64 {
    let d = d.abs();
    if d == 0.0 {
        return 0.0;
    }
    // Time and distance to accelerate from rest to speed w (and, symmetric, back to rest).
    let ramp = |w: f64| -> (f64, f64) {
        let t = if w >= a * a / j {
            w / a + a / j
        } else {
            2.0 * (w / j).sqrt()
        };
        (t, 0.5 * w * t)
    };
    let (t_acc, d_acc) = ramp(v);
    if 2.0 * d_acc <= d {
        return 2.0 * t_acc + (d - 2.0 * d_acc) / v;
    }
    // The peak speed w < v with d = w · t_acc(w).
    let w_trap = 0.5 * a * (-a / j + (a * a / (j * j) + 4.0 * d / a).sqrt());
    let w = if w_trap >= a * a / j {
        w_trap
    } else {
        (0.5 * d * j.sqrt()).powf(2.0 / 3.0)
    };
    2.0 * ramp(w).0
}

fn random_config(rng: &mut ChaCha8Rng, limits: &MotionLimits) -> JointVector {
    let l = &limits.joint;
    std::array::from_fn(|j| rng.random_range(l.q_min[j]..l.q_max[j]))
}

fn motion_of(traj: JointTrajectory, start: JointVector) -> Motion {
    let mut m = Motion::new(start);
    m.push(Segment {
        kind: SegmentKind::Transit,
        opening: 0.08,
        path: SegmentPath::Joint(traj),
    })
    .unwrap();
    m
}

fn lower_bound(from: &JointVector, to: &JointVector, limits: &MotionLimits) -> f64 {
    let l = &limits.joint;
    (0..DOF)
        .map(|k| single_joint_min_time(to[k] - from[k], l.dq_max[k], l.ddq_max[k], l.dddq_max[k]))
        .fold(0.0, f64::max)
}

fn assert_stream_ok(motion: &Motion, limits: &MotionLimits) {
    let samples: Vec<JointVector> = motion.stream().map(|s| s.q).collect();
    if let Err(v) = StreamChecker::check_stream(limits.joint, *motion.start(), &samples) {
        panic!(
            "stream from {:?} to {:?} breaks Franka's rules: {v}",
            motion.start(),
            motion.goal()
        );
    }
    let last = samples.last().unwrap();
    let err = last
        .iter()
        .zip(motion.goal())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(err <= 1e-6, "goal missed by {err}");
}

#[test]
fn thousand_random_moves_pass_the_checker_and_are_time_optimal() {
    let limits = MotionLimits::default();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut worst_ratio = 1.0f64;
    for _ in 0..1000 {
        let from = random_config(&mut rng, &limits);
        let to = random_config(&mut rng, &limits);
        let traj = JointTrajectory::plan(&from, &to, &limits).unwrap();
        let bound = lower_bound(&from, &to, &limits);
        let t = traj.duration();
        assert!(
            t >= bound * (1.0 - 1e-9),
            "duration {t} under the bound {bound}"
        );
        worst_ratio = worst_ratio.max(t / bound);
        assert_stream_ok(&motion_of(traj, from), &limits);
    }
    eprintln!("worst duration / lower bound over 1000 moves: {worst_ratio:.6}");
}

#[test]
fn single_joint_moves_match_the_closed_form_within_one_percent() {
    let limits = MotionLimits::default();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for i in 0..200 {
        let from = random_config(&mut rng, &limits);
        let mut to = from;
        let j = i % DOF;
        let other = random_config(&mut rng, &limits);
        to[j] = other[j];
        let traj = JointTrajectory::plan(&from, &to, &limits).unwrap();
        let bound = lower_bound(&from, &to, &limits);
        let ratio = traj.duration() / bound;
        assert!((1.0 - 1e-9..=1.01).contains(&ratio), "joint {j}: {ratio}");
        assert_stream_ok(&motion_of(traj, from), &limits);
    }
}

#[test]
fn waypoint_motions_pass_the_checker() {
    let limits = MotionLimits::default();
    let home = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let observe = [0.0, -0.3, 0.0, -1.9, 0.0, 1.6, 0.785];
    let pregrasp = [0.4, 0.1, 0.1, -2.1, 0.0, 2.2, 0.5];
    let traj = JointTrajectory::plan_through(&[home, observe, pregrasp], &limits).unwrap();
    // Passing through the observation pose without stopping beats stopping there.
    let stop = JointTrajectory::plan(&home, &observe, &limits)
        .unwrap()
        .duration()
        + JointTrajectory::plan(&observe, &pregrasp, &limits)
            .unwrap()
            .duration();
    assert!(
        traj.duration() <= stop + 1e-9,
        "{} vs {stop}",
        traj.duration()
    );
    let motion = motion_of(traj, home);
    assert_stream_ok(&motion, &limits);
    let passes = motion
        .stream()
        .any(|s| s.q.iter().zip(&observe).all(|(a, b)| (a - b).abs() < 1e-3));
    assert!(passes, "the motion does not pass the observation pose");
}

#[test]
fn bad_joint_goals_are_errors() {
    let limits = MotionLimits::default();
    let home = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let mut outside = home;
    outside[3] = 0.3;
    assert!(JointTrajectory::plan(&home, &outside, &limits).is_err());
    let mut nan = home;
    nan[0] = f64::NAN;
    assert!(JointTrajectory::plan(&home, &nan, &limits).is_err());
    assert!(JointTrajectory::plan_through(&[home], &limits).is_err());
}
