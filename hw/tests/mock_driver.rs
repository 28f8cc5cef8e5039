//! The mock Franka driver: it follows good streams and reacts to bad ones as a Panda does.

use hw::driver::Driver;
use hw::driver::JointCommand;
use hw::driver::mock::{Fault, LinkTiming, MockConfig, MockDriver};
use hw::messages::{GripperAction, GripperRequest, RobotMode, errors};

const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// A smooth 2 s move of joint 1 by 0.3 rad (quintic), as 1 kHz commands.
fn smooth_stream() -> Vec<JointCommand> {
    let (t_end, a) = (2.0, 0.3);
    (0..=2000)
        .map(|k| {
            let s = k as f64 / 2000.0;
            let p = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
            let v = (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / t_end;
            let acc = (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3)) / (t_end * t_end);
            let mut q = READY;
            q[0] += a * p;
            let mut dq = [0.0; 7];
            dq[0] = a * v;
            let mut ddq = [0.0; 7];
            ddq[0] = a * acc;
            JointCommand {
                sequence: k as u64,
                q,
                dq,
                ddq,
            }
        })
        .collect()
}

fn mode(d: &MockDriver) -> RobotMode {
    RobotMode::from_wire(d.state().mode).unwrap()
}

#[test]
fn a_smooth_stream_is_followed_and_ends_idle() {
    let mut d = MockDriver::new(MockConfig::default());
    for c in smooth_stream() {
        let s = d.cycle(Some(&c)).expect("a state every cycle");
        assert_eq!(s.q, c.q, "the state follows within the cycle");
        assert_eq!(d.last_applied(), c.sequence);
        assert_eq!(s.errors, 0);
    }
    assert_eq!(mode(&d), RobotMode::Moving);
    d.cycle(None);
    assert_eq!(
        mode(&d),
        RobotMode::Idle,
        "a motion that ended at rest leaves the arm idle"
    );
}

#[test]
fn a_discontinuous_stream_raises_the_named_reflex_and_the_arm_stops() {
    let mut d = MockDriver::new(MockConfig::default());
    let mut stream = smooth_stream();
    stream[1000].q[2] += 0.01;
    for c in &stream[..=1000] {
        d.cycle(Some(c));
    }
    let s = d.state();
    assert_eq!(RobotMode::from_wire(s.mode), Some(RobotMode::Reflex));
    assert_eq!(
        errors::names(s.errors),
        ["joint_motion_generator_velocity_limits_violation"]
    );
    // It brakes to a stop and ignores further commands.
    for c in &stream[1001..1400] {
        d.cycle(Some(c));
    }
    let s = d.state();
    assert!(s.dq.iter().all(|v| *v == 0.0), "still moving: {:?}", s.dq);
    assert!(d.last_applied() < 1001);
    assert!(d.recover());
    assert_eq!(mode(&d), RobotMode::Idle);
}

#[test]
fn twenty_five_lost_cycles_violate_the_communication_constraints() {
    let mut d = MockDriver::new(MockConfig::default());
    let stream = smooth_stream();
    for c in &stream[..1000] {
        d.cycle(Some(c));
    }
    for _ in 0..19 {
        d.cycle(None);
    }
    assert_eq!(
        mode(&d),
        RobotMode::Moving,
        "19 lost packets are extrapolated"
    );
    for _ in 19..25 {
        d.cycle(None);
    }
    let s = d.state();
    assert_eq!(RobotMode::from_wire(s.mode), Some(RobotMode::Reflex));
    assert!(errors::names(s.errors).contains(&"communication_constraints_violation"));
}

#[test]
fn bad_commands_and_scheduled_faults() {
    let mut d = MockDriver::new(MockConfig::default());
    let mut c = smooth_stream()[0];
    c.dq[4] = f64::NAN;
    d.cycle(Some(&c));
    assert!(errors::names(d.state().errors).contains(&"invalid_command"));

    let config = MockConfig {
        faults: vec![(50, Fault::EmergencyStop)],
        ..MockConfig::default()
    };
    let mut d = MockDriver::new(config);
    let stream = smooth_stream();
    for c in &stream[..200] {
        d.cycle(Some(c));
    }
    assert_eq!(mode(&d), RobotMode::Stopped);
    assert!(errors::names(d.state().errors).contains(&"emergency_stop"));
    // A first command far from the measured pose after recovery is refused too.
    for _ in 0..200 {
        d.cycle(None);
    }
    assert!(d.recover());
    let far = stream[1500];
    d.cycle(Some(&far));
    assert!(
        errors::names(d.state().errors)
            .contains(&"joint_position_motion_generator_start_pose_invalid")
    );

    let mut frozen = MockDriver::new(MockConfig {
        faults: vec![(3, Fault::Frozen)],
        ..MockConfig::default()
    });
    let states: Vec<_> = stream[..10].iter().map(|c| frozen.cycle(Some(c))).collect();
    assert!(states[..2].iter().all(Option::is_some));
    assert!(
        states[2..].iter().all(Option::is_none),
        "a frozen driver sends no new state"
    );
    assert!(errors::names(frozen.state().errors).contains(&"driver_frozen"));

    let bad = GripperRequest {
        action: GripperAction::Move as u32,
        width: 0.12,
        speed: 0.05,
        force: 0.0,
        epsilon_inner: 0.0,
        epsilon_outer: 0.0,
    };
    assert!(d.gripper_start(&bad).unwrap_err().contains("width"));
    let good = GripperRequest { width: 0.04, ..bad };
    d.gripper_start(&good).unwrap();
    // 4 cm at 5 cm/s: 800 cycles.
    let done = (1..=2000)
        .find_map(|k| {
            d.cycle(None);
            d.gripper_done().map(|r| (k, r))
        })
        .expect("the move ends");
    assert!((799..=801).contains(&done.0), "{done:?}");
    assert_eq!(
        (done.1.accepted, done.1.grasped, done.1.width),
        (1, 0, 0.04)
    );
}

#[test]
fn link_latency_delays_commands_and_losses_are_extrapolated() {
    let stream = smooth_stream();
    let mut late = MockDriver::new(MockConfig {
        timing: LinkTiming {
            latency_cycles: 3,
            ..LinkTiming::default()
        },
        ..MockConfig::default()
    });
    for (k, c) in stream.iter().enumerate().take(1000) {
        late.cycle(Some(c)).unwrap();
        if k >= 3 {
            assert_eq!(late.last_applied(), k as u64 - 3, "three cycles late");
        }
    }
    let mut lossy = MockDriver::new(MockConfig {
        timing: LinkTiming {
            packet_loss: 0.02,
            jitter_cycles: 2,
            jitter_probability: 0.03,
            seed: 7,
            ..LinkTiming::default()
        },
        ..MockConfig::default()
    });
    let mut applied = Vec::new();
    for c in &stream {
        lossy.cycle(Some(c)).unwrap();
        applied.push(lossy.last_applied());
    }
    applied.dedup();
    assert_eq!(
        lossy.state().errors,
        0,
        "{:?}",
        errors::names(lossy.state().errors)
    );
    assert_eq!(applied.last(), Some(&2000), "the motion is finished");
    let skipped = 2001 - applied.len();
    assert!(
        (40..=150).contains(&skipped),
        "{skipped} commands lost or late"
    );
}

#[test]
fn after_lost_packets_the_arm_brakes_to_rest() {
    let mut d = MockDriver::new(MockConfig::default());
    let stream = smooth_stream();
    for c in &stream[..700] {
        d.cycle(Some(c));
    }
    for _ in 0..300 {
        d.cycle(None);
    }
    let s = d.state();
    assert_eq!(RobotMode::from_wire(s.mode), Some(RobotMode::Reflex));
    assert!(s.dq.iter().all(|v| *v == 0.0), "{:?}", s.dq);
}

#[test]
fn a_lost_link_waits_for_the_arm_to_move() {
    let mut d = MockDriver::new(MockConfig {
        faults: vec![(5, Fault::LinkLost)],
        ..MockConfig::default()
    });
    for _ in 0..100 {
        d.cycle(None);
    }
    assert_eq!(mode(&d), RobotMode::Idle, "an idle arm has no link to lose");
    let stream = smooth_stream();
    for c in &stream[..10] {
        d.cycle(Some(c));
    }
    assert_eq!(mode(&d), RobotMode::Reflex);
    assert_eq!(
        errors::names(d.state().errors),
        ["communication_constraints_violation"]
    );
}

#[test]
fn a_stop_brakes_on_a_smooth_profile_to_rest() {
    let mut d = MockDriver::new(MockConfig::default());
    let stream = smooth_stream();
    for c in &stream[..600] {
        d.cycle(Some(c));
    }
    d.stop();
    let mut states = vec![d.state()];
    for _ in 0..200 {
        states.push(d.cycle(None).unwrap());
    }
    let last = states.last().unwrap();
    assert!(last.dq.iter().all(|v| *v == 0.0), "{:?}", last.dq);
    assert_eq!(mode(&d), RobotMode::Stopped);
    // The speed only falls, and the implied acceleration and jerk stay within Franka's
    // limits (half of them, with rounding at the last cycle).
    let v: Vec<f64> = states.iter().map(|s| s.dq[0]).collect();
    assert!(v.windows(2).all(|w| w[1] <= w[0]), "{v:?}");
    let acc: Vec<f64> = v.windows(2).map(|w| (w[1] - w[0]) / 1e-3).collect();
    assert!(acc.iter().all(|a| a.abs() <= 15.0 * 0.5 + 1e-6), "{acc:?}");
    let jerk_max = acc
        .windows(2)
        .map(|w| ((w[1] - w[0]) / 1e-3).abs())
        .fold(0.0, f64::max);
    assert!(jerk_max <= 7500.0, "jerk {jerk_max}");
}
