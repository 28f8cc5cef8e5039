//! The stream checker must reject what a Franka rejects, with Franka's error names.

use kinematics::franka_rules::{StreamChecker, ViolationKind};
use kinematics::pose::pose_error;
use kinematics::{FRANKA_LIMITS, IkConfig, IkSolver, JointVector, PandaModel};
use nalgebra::Translation3;

const READY: JointVector = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

fn at_rest(n: usize) -> Vec<JointVector> {
    vec![READY; n]
}

#[test]
fn a_stream_at_rest_passes() {
    assert_eq!(
        StreamChecker::check_stream(FRANKA_LIMITS, READY, &at_rest(100)),
        Ok(100)
    );
}

#[test]
fn a_jump_of_ten_milliradians_in_one_cycle_fails() {
    let mut stream = at_rest(10);
    let mut jumped = READY;
    jumped[2] += 0.01;
    stream.push(jumped);
    let v = StreamChecker::check_stream(FRANKA_LIMITS, READY, &stream).unwrap_err();
    assert_eq!(v.kind, ViolationKind::VelocityLimits);
    assert_eq!((v.cycle, v.joint), (10, 3));
    assert!(
        v.to_string()
            .starts_with("joint_motion_generator_velocity_limits_violation at cycle 10")
    );
    // A smaller jump stays under the velocity limit but is a velocity discontinuity.
    let mut small = at_rest(10);
    let mut step = READY;
    step[2] += 0.001;
    small.push(step);
    let v = StreamChecker::check_stream(FRANKA_LIMITS, READY, &small).unwrap_err();
    assert_eq!(
        v.kind.franka_name(),
        "joint_motion_generator_velocity_discontinuity"
    );
}

#[test]
fn a_velocity_over_the_limit_fails() {
    // Joint 1 ramps its acceleration up at 5000 rad/s³ to 10 rad/s², then keeps accelerating:
    // jerk and acceleration stay legal until the speed passes 2.175 rad/s.
    let dt = 1e-3;
    let (mut q, mut v, mut a) = (READY, 0.0, 0.0);
    let mut stream = vec![q];
    for _ in 0..400 {
        a = f64::min(a + 5000.0 * dt, 10.0);
        v += a * dt;
        q[0] += v * dt;
        stream.push(q);
    }
    let err = StreamChecker::check_stream(FRANKA_LIMITS, READY, &stream).unwrap_err();
    assert_eq!(err.kind, ViolationKind::VelocityLimits, "{err}");
    assert_eq!(err.joint, 1);
    assert!(err.value > 2.175);
}

#[test]
fn a_first_command_five_centimetres_from_the_measured_pose_fails() {
    let model = PandaModel::load_default().unwrap();
    let ik = IkSolver::new(model.clone(), FRANKA_LIMITS, IkConfig::default()).unwrap();
    let shifted = Translation3::new(0.05, 0.0, 0.0) * model.grasp_pose(&READY);
    let q = ik.solve_nearest(&shifted, &READY).unwrap().q;
    let (dp, _) = pose_error(&model.grasp_pose(&q), &model.grasp_pose(&READY));
    assert!((dp - 0.05).abs() < 1e-6);
    let v = StreamChecker::check_stream(FRANKA_LIMITS, READY, &[q, q, q]).unwrap_err();
    assert_eq!(
        v.kind.franka_name(),
        "joint_position_motion_generator_start_pose_invalid"
    );
    assert_eq!(v.cycle, 0);
}

#[test]
fn positions_outside_the_limits_and_nan_fail() {
    let mut out = READY;
    out[3] = FRANKA_LIMITS.q_max[3] + 1e-4;
    let mut checker = StreamChecker::new(FRANKA_LIMITS, out);
    assert_eq!(
        checker.push(&out).unwrap_err().kind,
        ViolationKind::PositionLimits
    );
    let mut checker = StreamChecker::new(FRANKA_LIMITS, READY);
    checker.push(&READY).unwrap();
    let mut nan = READY;
    nan[6] = f64::NAN;
    assert_eq!(
        checker.push(&nan).unwrap_err().kind,
        ViolationKind::NotFinite
    );
    // A rejected command leaves the checker as it was.
    assert_eq!(checker.cycles(), 1);
    checker.push(&READY).unwrap();
}
