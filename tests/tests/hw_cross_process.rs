//! The adapter as a real separate process: a client (this test) hands `clutch-hw` whole
//! trajectories over iceoryx2 the way the executive does, and checks what it plays, what it
//! refuses, and how it stops.

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use clutch_tests::{bin, clutch, json_of, one_box_scene, quintic};
use hw::client::Client;
use hw::messages::{
    AdapterAction, GripperAction, GripperRequest, MotionState, Refusal, RobotMode, RobotState,
    TrajectoryAck, TrajectoryHeader, TrajectoryPoint, errors, services,
};
use iceoryx2::prelude::*;

const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
const START_TIMEOUT: Duration = Duration::from_secs(30);

/// Joint 1 moves 0.5 rad and back over `seconds`, from `READY`.
fn there_and_back(seconds: f64) -> Vec<TrajectoryPoint> {
    let mut out = READY;
    out[0] += 0.5;
    let mut commands = quintic(&READY, &out, 0.5 * seconds);
    commands.extend(quintic(&out, &READY, 0.5 * seconds).into_iter().skip(1));
    commands
        .iter()
        .map(|c| TrajectoryPoint {
            q: c.q,
            dq: c.dq,
            ddq: c.ddq,
        })
        .collect()
}

/// The header of trajectory `id` starting at `start`, planned within half of Franka's
/// velocity limits and a quarter of the rest.
fn header(id: u64, start: [f64; 7]) -> TrajectoryHeader {
    TrajectoryHeader {
        id,
        start,
        velocity_scale: 0.5,
        acceleration_scale: 0.25,
        jerk_scale: 0.25,
        position_margin: 0.001,
    }
}

struct Adapter(Child);

impl Drop for Adapter {
    fn drop(&mut self) {
        unsafe { libc::kill(self.0.id() as i32, libc::SIGTERM) };
        let _ = self.0.wait();
    }
}

fn start_adapter(args: &[&str]) -> Adapter {
    let child = Command::new(bin("hw", "clutch-hw"))
        .args(args)
        .stdout(Stdio::null())
        .spawn()
        .expect("clutch-hw starts");
    Adapter(child)
}

fn connect() -> Client {
    let c = Client::connect().expect("client connects");
    c.wait_state(START_TIMEOUT)
        .expect("clutch-hw publishes states");
    c
}

fn mode(s: &RobotState) -> Option<RobotMode> {
    RobotMode::from_wire(s.mode)
}

fn motion_state(s: &RobotState) -> Option<MotionState> {
    MotionState::from_wire(s.motion_state)
}

fn refusal(a: &TrajectoryAck) -> Option<Refusal> {
    Refusal::from_wire(a.refusal)
}

/// Sends trajectory `id` and returns the adapter's answer.
fn send(c: &Client, id: u64, points: &[TrajectoryPoint]) -> TrajectoryAck {
    c.execute(
        &header(id, points[0].q),
        points,
        Duration::from_secs(1),
        |_| {},
    )
    .unwrap()
}

/// Every state until motion `id` has ended, and the one that says how.
fn watch(c: &Client, id: u64) -> (Vec<RobotState>, RobotState) {
    let mut states = Vec::new();
    let mut end = None;
    while end.is_none() {
        c.wait_states(Duration::from_secs(1), |s| {
            states.push(s);
            if s.motion_id == id && motion_state(&s) != Some(MotionState::Running) {
                end.get_or_insert(s);
            }
        })
        .unwrap();
    }
    (states, end.unwrap())
}

/// The scenarios share the contract's service names, so they run one after the other.
#[test]
fn the_adapter_process_plays_trajectories_and_stops_on_faults() {
    let scenarios: [(&str, fn()); 7] = [
        (
            "a ten-second trajectory",
            a_ten_second_trajectory_to_the_sim_is_played_setpoint_by_setpoint,
        ),
        (
            "bad trajectories",
            bad_trajectories_are_refused_by_name_and_nothing_moves,
        ),
        ("a stop", a_stop_brakes_the_motion_within_a_cycle),
        (
            "a dropped link",
            a_dropped_robot_link_fails_the_motion_with_its_name,
        ),
        (
            "a killed client",
            a_killed_client_leaves_the_motion_to_finish_as_planned,
        ),
        (
            "a new adapter",
            a_new_adapter_starts_after_the_old_one_is_killed,
        ),
        ("bench hw", the_bench_command_measures_the_loop),
    ];
    for (name, scenario) in scenarios {
        let started = Instant::now();
        scenario();
        eprintln!("{name}: {:.1} s", started.elapsed().as_secs_f64());
    }
}

fn the_bench_command_measures_the_loop() {
    bin("hw", "clutch-hw"); // `clutch bench hw` runs the clutch-hw next to it.
    let out = clutch(&["bench", "hw", "--seconds", "2", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r = json_of(&out);
    assert_eq!(r["setpoints_sent"], r["setpoints_applied"], "{r}");
    assert!(r["setpoints_sent"].as_u64().unwrap() >= 1000, "{r}");
    assert_eq!(r["setpoints_lost"], 0, "{r}");
    assert_eq!(r["states_lost"], 0, "{r}");
    assert_eq!(r["errors"].as_array().unwrap().len(), 0, "{r}");
    let p50 = r["period_jitter_us"]["p50"].as_f64().unwrap();
    assert!((0.0..1000.0).contains(&p50), "{r}");
}

/// Not a test on its own: run by `a_killed_client_leaves_the_motion_to_finish_as_planned` as
/// the client process, which hands over a motion and waits until it is killed.
#[test]
#[ignore = "a helper process for the cross-process test"]
fn client_process_sends_a_motion_and_waits() {
    if std::env::var_os("CLUTCH_CLIENT_PROCESS").is_none() {
        return;
    }
    let c = connect();
    let ack = send(&c, 41, &there_and_back(3.0));
    assert_eq!(refusal(&ack), Some(Refusal::Accepted), "{}", ack.reason());
    std::thread::sleep(Duration::from_secs(60));
}

fn a_ten_second_trajectory_to_the_sim_is_played_setpoint_by_setpoint() {
    let dir = std::env::temp_dir().join(format!("clutch-hw-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene_path = dir.join("one-box.json");
    let scene = one_box_scene([0.05, 0.05, 0.08], 0.5, 0.0);
    std::fs::write(&scene_path, serde_json::to_string(&scene).unwrap()).unwrap();
    let args = ["--driver", "sim", "--scene", scene_path.to_str().unwrap()];
    let _adapter = start_adapter(&args);
    let c = connect();

    let points = there_and_back(10.0);
    let ack = send(&c, 1, &points);
    assert_eq!(refusal(&ack), Some(Refusal::Accepted), "{}", ack.reason());
    let (states, end) = watch(&c, 1);
    assert_eq!(motion_state(&end), Some(MotionState::Finished));
    assert!(
        states.iter().all(|s| s.errors == 0),
        "errors: {:?}",
        states
            .iter()
            .map(|s| errors::names(s.errors))
            .find(|e| !e.is_empty())
    );
    // Every setpoint applied, in its own cycle: each state of the motion is the position of
    // the last setpoint handed out before it, no state is missing, none extrapolated.
    assert_eq!(end.motion_index, points.len() as u64);
    assert_eq!(end.q, READY);
    let ours: Vec<&RobotState> = states.iter().filter(|s| s.motion_id == 1).collect();
    for w in ours.windows(2) {
        assert_eq!(w[1].sequence, w[0].sequence + 1, "a state was lost");
    }
    for s in &ours {
        if s.motion_index > 0 && motion_state(s) == Some(MotionState::Running) {
            assert_eq!(s.q, points[s.motion_index as usize - 1].q, "state {s:?}");
        }
    }
    assert_eq!(
        ours.last().unwrap().applied - ours[0].applied + ours[0].motion_index,
        points.len() as u64
    );
    assert_eq!(ours.last().unwrap().extrapolated, ours[0].extrapolated);

    // The camera: the box seen from the ready pose, labelled as object 0.
    let (box_pixels, table_pixels) = c
        .capture(Duration::from_secs(10), |frame| {
            let count = |label: u16| frame.labels.iter().filter(|l| **l == label).count();
            assert!(frame.depth.iter().any(|d| *d > 0.3 && *d < 1.5));
            (count(2), count(1))
        })
        .unwrap();
    eprintln!("camera frame: {box_pixels} box pixels, {table_pixels} table pixels");
    assert!(box_pixels > 200 && table_pixels > 10 * box_pixels);

    // The gripper closes on nothing: not grasped; a width out of range is refused.
    let grasp = GripperRequest {
        action: GripperAction::Grasp as u32,
        width: 0.04,
        speed: 0.1,
        force: 20.0,
        epsilon_inner: 0.005,
        epsilon_outer: 0.005,
    };
    let r = c.gripper(&grasp, Duration::from_secs(10)).unwrap();
    assert_eq!((r.accepted, r.grasped), (1, 0), "{r:?}");
    assert!(r.width < 0.002, "closed to {}", r.width);
    let r = c
        .gripper(
            &GripperRequest {
                width: 0.2,
                ..grasp
            },
            Duration::from_secs(2),
        )
        .unwrap();
    assert_eq!(r.accepted, 0);
}

fn bad_trajectories_are_refused_by_name_and_nothing_moves() {
    let mut adapter = start_adapter(&["--driver", "mock"]);
    let c = connect();
    let good = there_and_back(2.0);
    // Not where the arm is.
    let mut elsewhere = header(1, READY);
    elsewhere.start[2] += 0.05;
    let a = c
        .execute(&elsewhere, &good, Duration::from_secs(1), |_| {})
        .unwrap();
    assert_eq!(refusal(&a), Some(Refusal::StartMismatch), "{}", a.reason());
    assert_eq!(a.joint, 3);
    // A NaN, a jump, a motion that ends moving, a bad scale.
    let mut nan = good.clone();
    nan[300].q[3] = f64::NAN;
    let a = send(&c, 2, &nan);
    assert_eq!((refusal(&a), a.index), (Some(Refusal::NotFinite), 300));
    let mut jump = good.clone();
    jump[900].q[1] += 0.01;
    let a = send(&c, 3, &jump);
    assert!(
        a.reason().starts_with(
            "joint_motion_generator_velocity_limits_violation at setpoint 900: joint 2"
        ),
        "{}",
        a.reason()
    );
    let a = send(&c, 4, &good[..1000]);
    assert_eq!(refusal(&a), Some(Refusal::NotAtRest), "{}", a.reason());
    let bad_scale = TrajectoryHeader {
        velocity_scale: 0.0,
        ..header(5, READY)
    };
    let a = c
        .execute(&bad_scale, &good, Duration::from_secs(1), |_| {})
        .unwrap();
    assert_eq!(refusal(&a), Some(Refusal::BadScale));
    // Nothing moved.
    let s = c.wait_state(Duration::from_secs(1)).unwrap();
    assert_eq!((s.q, s.errors, mode(&s)), (READY, 0, Some(RobotMode::Idle)));
    // A second trajectory while one runs: refused as busy; the first goes on to its end.
    let a = send(&c, 6, &good);
    assert_eq!(refusal(&a), Some(Refusal::Accepted), "{}", a.reason());
    let a = send(&c, 7, &good);
    assert_eq!(refusal(&a), Some(Refusal::Busy), "{}", a.reason());
    let (_, end) = watch(&c, 6);
    assert_eq!(
        (motion_state(&end), end.q),
        (Some(MotionState::Finished), READY)
    );
    // A payload of another type cannot even open the service.
    let node = NodeBuilder::new().create::<ipc::Service>().unwrap();
    let wrong = node
        .service_builder(&ServiceName::new(services::TRAJECTORY).unwrap())
        .request_response::<[f64], u64>()
        .open();
    let e = match wrong {
        Ok(_) => panic!("a wrong payload type was accepted"),
        Err(e) => format!("{e:?}"),
    };
    assert!(e.contains("Incompatible"), "{e}");
    // A gripper width out of range: refused.
    let r = c
        .gripper(
            &GripperRequest {
                action: GripperAction::Move as u32,
                width: 0.09,
                speed: 0.05,
                force: 0.0,
                epsilon_inner: 0.0,
                epsilon_outer: 0.0,
            },
            Duration::from_secs(1),
        )
        .unwrap();
    assert_eq!(r.accepted, 0);
    assert!(adapter.0.try_wait().unwrap().is_none(), "clutch-hw exited");
}

fn a_stop_brakes_the_motion_within_a_cycle() {
    let _adapter = start_adapter(&["--driver", "mock"]);
    let c = connect();
    let points = there_and_back(2.0);
    assert_eq!(refusal(&send(&c, 1, &points)), Some(Refusal::Accepted));
    std::thread::sleep(Duration::from_millis(400));
    let before = c.wait_state(Duration::from_secs(1)).unwrap();
    assert_eq!(motion_state(&before), Some(MotionState::Running));
    let r = c
        .request(AdapterAction::Stop, Duration::from_secs(1))
        .unwrap();
    assert_eq!(RobotMode::from_wire(r.mode), Some(RobotMode::Stopped));
    // The adapter answered in the cycle it braked in: the next state shows the motion
    // stopped, and no setpoint was applied after it.
    let (states, end) = watch(&c, 1);
    assert_eq!(motion_state(&end), Some(MotionState::Stopped));
    let stopped_at = end.motion_index;
    assert!(stopped_at < points.len() as u64 - 500, "{stopped_at}");
    // It brakes smoothly to rest: the speed only falls.
    std::thread::sleep(Duration::from_millis(500));
    let mut after = states;
    c.receive_states(|s| after.push(s)).unwrap();
    let speed = |s: &RobotState| s.dq.iter().map(|v| v * v).sum::<f64>().sqrt();
    let braking: Vec<f64> = after
        .iter()
        .filter(|s| s.sequence >= end.sequence)
        .map(speed)
        .collect();
    assert!(
        braking.windows(2).all(|w| w[1] <= w[0] + 1e-12),
        "{braking:?}"
    );
    assert_eq!(*braking.last().unwrap(), 0.0);
    assert!(
        after
            .iter()
            .all(|s| s.motion_index <= stopped_at || s.sequence < end.sequence)
    );
    // Recovered, it takes the next motion from where it stopped.
    let r = c
        .request(AdapterAction::Recover, Duration::from_secs(1))
        .unwrap();
    assert_eq!(
        (RobotMode::from_wire(r.mode), r.errors),
        (Some(RobotMode::Idle), 0)
    );
}

fn a_dropped_robot_link_fails_the_motion_with_its_name() {
    let _adapter = start_adapter(&["--driver", "mock", "--fault", "3000:link"]);
    let c = connect();
    let points = there_and_back(8.0);
    assert_eq!(refusal(&send(&c, 1, &points)), Some(Refusal::Accepted));
    let (_, end) = watch(&c, 1);
    assert_eq!(motion_state(&end), Some(MotionState::Failed));
    assert_eq!(
        errors::names(end.errors),
        ["communication_constraints_violation"]
    );
    std::thread::sleep(Duration::from_millis(500));
    let s = c.wait_state(Duration::from_secs(1)).unwrap();
    assert!(
        s.dq.iter().all(|v| *v == 0.0),
        "the arm did not stop: {:?}",
        s.dq
    );
    // A new motion is refused until the fault is cleared.
    let a = c
        .execute(
            &header(2, s.q),
            &[TrajectoryPoint {
                q: s.q,
                dq: [0.0; 7],
                ddq: [0.0; 7],
            }],
            Duration::from_secs(1),
            |_| {},
        )
        .unwrap();
    assert_eq!(refusal(&a), Some(Refusal::NotReady));
}

/// The adapter owns the motion once it took it: a client that dies mid-motion leaves it to
/// finish exactly as planned, with no fault.
fn a_killed_client_leaves_the_motion_to_finish_as_planned() {
    let _adapter = start_adapter(&["--driver", "mock"]);
    let observer = connect();
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "client_process_sends_a_motion_and_waits",
            "--exact",
            "--ignored",
            "--nocapture",
        ])
        .env("CLUTCH_CLIENT_PROCESS", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + START_TIMEOUT;
    while observer
        .wait_state(Duration::from_secs(1))
        .unwrap()
        .motion_id
        != 41
    {
        assert!(
            Instant::now() < deadline,
            "the client never started the arm"
        );
    }
    std::thread::sleep(Duration::from_millis(500));
    unsafe { libc::kill(child.id() as i32, libc::SIGKILL) };
    let _ = child.wait();
    let (_, end) = watch(&observer, 41);
    assert_eq!(motion_state(&end), Some(MotionState::Finished));
    assert_eq!((end.q, end.errors), (READY, 0));
    assert_eq!(end.motion_index, there_and_back(3.0).len() as u64);
}

fn a_new_adapter_starts_after_the_old_one_is_killed() {
    let old = start_adapter(&["--driver", "mock"]);
    let c = connect();
    unsafe { libc::kill(old.0.id() as i32, libc::SIGKILL) };
    std::thread::sleep(Duration::from_millis(100));
    drop(old);
    let started = hw::clock::now_ns();
    let mut new = start_adapter(&["--driver", "mock"]);
    // Fresh states flow again from the new process (a state the old one left in the
    // subscriber's buffer is older than its start), and it plays a motion.
    let deadline = Instant::now() + START_TIMEOUT;
    while c.wait_state(START_TIMEOUT).unwrap().timestamp_ns < started {
        assert!(Instant::now() < deadline, "no state of the new adapter");
    }
    assert_eq!(
        refusal(&send(&c, 9, &there_and_back(3.0))),
        Some(Refusal::Accepted)
    );
    let (_, end) = watch(&c, 9);
    assert_eq!(end.errors, 0, "{:?}", errors::names(end.errors));
    assert_eq!(end.q, READY);
    // A second adapter next to a live one is refused, and the live one goes on.
    let second = Command::new(bin("hw", "clutch-hw"))
        .args(["--driver", "mock"])
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&second.stderr);
    assert!(!second.status.success(), "{said}");
    assert!(
        said.contains("another clutch-hw is already running"),
        "{said}"
    );
    assert!(
        new.0.try_wait().unwrap().is_none(),
        "the live adapter exited"
    );
    c.wait_state(START_TIMEOUT).unwrap();
}

/// Bad settings stop `clutch-hw` before it opens anything, saying what is wrong.
#[test]
fn clutch_hw_refuses_bad_settings_with_the_reason() {
    let dir = std::env::temp_dir().join(format!("clutch-hw-config-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.json");
    std::fs::write(&bad, r#"{"driver": "mock", "mock": {"packet_loss": 1.5}}"#).unwrap();
    let missing_scene = dir.join("missing.json");
    std::fs::write(
        &missing_scene,
        r#"{"driver": "sim", "sim": {"scene": "nowhere.json"}}"#,
    )
    .unwrap();
    let cases: [(&[&str], &str); 5] = [
        (
            &["--config", bad.to_str().unwrap()],
            "mock.packet_loss: 1.5 outside 0–1",
        ),
        (
            &["--config", missing_scene.to_str().unwrap()],
            "nowhere.json",
        ),
        (&["--driver", "robot"], "unknown driver robot"),
        (
            &["--driver", "mock", "--fault", "10:boom"],
            "unknown fault boom",
        ),
        (&["--driver", "mock", "--realtime", "120"], "outside 1–99"),
    ];
    for (args, expected) in cases {
        let out = Command::new(bin("hw", "clutch-hw"))
            .args(args)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} was accepted");
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
}
