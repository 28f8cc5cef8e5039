//! The adapter as a real separate process: a client (this test) talks to `clutch-hw` over
//! iceoryx2 the way the executive does — answering each robot state with the next setpoint —
//! and checks what comes back.

use std::process::{Child, Command, Stdio};
use std::time::Duration;

use clutch_tests::{bin, clutch, json_of, one_box_scene, quintic};
use hw::client::Client;
use hw::messages::{
    AdapterAction, GripperAction, GripperRequest, JointCommand, RobotMode, RobotState, errors,
    services,
};
use iceoryx2::prelude::*;

const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
const START_TIMEOUT: Duration = Duration::from_secs(30);

/// Joint 1 moves 0.5 rad and back over `seconds`.
fn there_and_back(seconds: f64) -> Vec<JointCommand> {
    let mut out = READY;
    out[0] += 0.5;
    let mut commands = quintic(&READY, &out, 0.5 * seconds);
    commands.extend(quintic(&out, &READY, 0.5 * seconds).into_iter().skip(1));
    commands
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

/// The scenarios share the contract's service names, so they run one after the other.
#[test]
fn the_adapter_process_follows_streams_and_stops_on_faults() {
    ten_second_stream_to_the_sim_is_followed_without_a_lost_message();
    silence_mid_motion_raises_communication_constraints();
    a_killed_client_trips_the_watchdog_and_the_arm_stops();
    bad_messages_are_rejected_and_nothing_crashes();
    a_new_adapter_starts_after_the_old_one_is_killed();
    the_bench_command_measures_the_loop();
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
    assert_eq!(r["commands_sent"], r["commands_received"]);
    assert!(r["commands_sent"].as_u64().unwrap() >= 2000);
    assert_eq!(r["states_lost"], 0);
    assert_eq!(r["errors"].as_array().unwrap().len(), 0, "{r}");
    let p50 = r["round_trip_us"]["p50"].as_f64().unwrap();
    assert!(p50 > 0.0 && p50 < 1000.0, "{r}");
}

/// Not a test on its own: run by `a_killed_client_trips_the_watchdog_and_the_arm_stops` as
/// the client process, which streams a long motion until it is killed.
#[test]
#[ignore = "a helper process for the cross-process test"]
fn client_process_streams_until_killed() {
    if std::env::var_os("CLUTCH_CLIENT_PROCESS").is_none() {
        return;
    }
    let c = connect();
    c.stream(&there_and_back(20.0), |_| true).unwrap();
}

fn ten_second_stream_to_the_sim_is_followed_without_a_lost_message() {
    let dir = std::env::temp_dir().join(format!("clutch-hw-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene_path = dir.join("one-box.json");
    let scene = one_box_scene([0.05, 0.05, 0.08], 0.5, 0.0);
    std::fs::write(&scene_path, serde_json::to_string(&scene).unwrap()).unwrap();
    let args = ["--driver", "sim", "--scene", scene_path.to_str().unwrap()];
    let _adapter = start_adapter(&args);
    let c = connect();

    let commands = there_and_back(10.0);
    let report = c.stream(&commands, |_| true).unwrap();
    let states = &report.states;
    assert!(
        states.iter().all(|s| s.errors == 0),
        "errors: {:?}",
        states
            .iter()
            .map(|s| errors::names(s.errors))
            .find(|e| !e.is_empty())
    );
    // No message lost: the adapter received every command, and each state (from the second
    // on) applied exactly the command sent in answer to the state before — within one cycle.
    let last = states.last().unwrap();
    let first_received = states[0].received;
    eprintln!(
        "received {} sent {} last applied {} states {}",
        last.received - first_received,
        report.sent,
        last.last_command,
        states.len()
    );
    assert_eq!(last.received - first_received, report.sent, "commands lost");
    assert_eq!(
        last.last_command,
        commands.len() as u64 - 1,
        "the motion did not finish"
    );
    // The client answers state k with command k (counted from the first state); a state it
    // answered too late shows as an extrapolated cycle.
    let first = report.first_sequence.unwrap();
    let mut late = 0;
    for w in states.windows(2) {
        assert_eq!(w[1].sequence, w[0].sequence + 1, "a state was lost");
        let Some(k) = w[0].sequence.checked_sub(first) else {
            continue;
        };
        if w[1].last_command == k && mode(&w[1]) == Some(RobotMode::Moving) {
            assert_eq!(
                w[1].q, commands[k as usize].q,
                "the state is the command's position"
            );
        } else if k > 0 && k < commands.len() as u64 && mode(&w[0]) == Some(RobotMode::Moving) {
            // Missed while the arm moved: extrapolated. One missed while it rested (at the
            // turn of there-and-back, where it goes idle) is not, and changes nothing.
            late += 1;
        }
    }
    let extrapolated = last.extrapolated - states[0].extrapolated;
    eprintln!(
        "10 s at 1 kHz: {} commands, {late} states not following within one cycle, {extrapolated} extrapolated cycles",
        report.sent
    );
    assert_eq!(
        late, extrapolated,
        "every miss is an extrapolated (late) cycle"
    );
    // How many cycles come late is the machine's scheduling, measured by `clutch bench hw`;
    // here only that the stream is followed at all, not replaced by extrapolation.
    assert!(
        late * 2 < report.sent,
        "{late} of {} cycles late: the stream is not followed",
        report.sent
    );
    let mut rt: Vec<u64> = states
        .iter()
        .map(|s| s.round_trip_ns)
        .filter(|v| *v > 0)
        .collect();
    rt.sort_unstable();
    eprintln!(
        "round trip state → command: median {} µs, p99 {} µs, max {} µs",
        rt[rt.len() / 2] / 1000,
        rt[rt.len() * 99 / 100] / 1000,
        rt.last().unwrap() / 1000
    );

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

fn silence_mid_motion_raises_communication_constraints() {
    // A watchdog longer than Franka's 20 lost packets: the robot's own reflex comes first.
    let _adapter = start_adapter(&["--driver", "mock", "--watchdog-ms", "100"]);
    let c = connect();
    let commands = there_and_back(2.0);
    c.stream(&commands[..700], |_| true).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let s = c.wait_state(Duration::from_secs(1)).unwrap();
    assert_eq!(mode(&s), Some(RobotMode::Reflex));
    assert_eq!(
        errors::names(s.errors),
        ["communication_constraints_violation"]
    );
    assert!(
        s.dq.iter().all(|v| *v == 0.0),
        "the arm did not stop: {:?}",
        s.dq
    );
}

fn a_killed_client_trips_the_watchdog_and_the_arm_stops() {
    let _adapter = start_adapter(&["--driver", "mock"]);
    let observer = connect();
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "client_process_streams_until_killed",
            "--exact",
            "--ignored",
            "--nocapture",
        ])
        .env("CLUTCH_CLIENT_PROCESS", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + START_TIMEOUT;
    while mode(&observer.wait_state(Duration::from_secs(1)).unwrap()) != Some(RobotMode::Moving) {
        assert!(
            std::time::Instant::now() < deadline,
            "the client never started the arm"
        );
    }
    std::thread::sleep(Duration::from_millis(1500));
    unsafe { libc::kill(child.id() as i32, libc::SIGKILL) };
    let _ = child.wait();
    std::thread::sleep(Duration::from_millis(300));
    let s = observer.wait_state(Duration::from_secs(1)).unwrap();
    assert_eq!(mode(&s), Some(RobotMode::Reflex));
    assert_eq!(errors::names(s.errors), ["watchdog_setpoints_stopped"]);
    assert!(
        s.dq.iter().all(|v| *v == 0.0),
        "the arm did not stop: {:?}",
        s.dq
    );
    // Recovering clears the fault; the arm is idle again.
    let r = observer
        .request(AdapterAction::Recover, Duration::from_secs(1))
        .unwrap();
    assert_eq!(
        (RobotMode::from_wire(r.mode), r.errors),
        (Some(RobotMode::Idle), 0)
    );
}

fn bad_messages_are_rejected_and_nothing_crashes() {
    let mut adapter = start_adapter(&["--driver", "mock"]);
    let c = connect();
    // A NaN setpoint: refused with invalid_command, the arm does not move.
    let mut bad = there_and_back(1.0)[0];
    bad.q[3] = f64::NAN;
    c.send(&bad).unwrap();
    std::thread::sleep(Duration::from_millis(20));
    let s = c.wait_state(Duration::from_secs(1)).unwrap();
    assert_eq!(errors::names(s.errors), ["invalid_command"]);
    assert_eq!(s.q, READY);
    // A payload of the wrong length cannot even open the service.
    let node = NodeBuilder::new().create::<ipc::Service>().unwrap();
    let wrong = node
        .service_builder(&ServiceName::new(services::JOINT_COMMAND).unwrap())
        .publish_subscribe::<[f64; 6]>()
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
    // The adapter is still there and answers.
    let r = c
        .request(AdapterAction::Recover, Duration::from_secs(1))
        .unwrap();
    assert_eq!(r.errors, 0);
    assert!(adapter.0.try_wait().unwrap().is_none(), "clutch-hw exited");
}

fn a_new_adapter_starts_after_the_old_one_is_killed() {
    let old = start_adapter(&["--driver", "mock"]);
    let c = connect();
    unsafe { libc::kill(old.0.id() as i32, libc::SIGKILL) };
    std::thread::sleep(Duration::from_millis(100));
    drop(old);
    let mut new = start_adapter(&["--driver", "mock"]);
    // Fresh states flow again from the new process, and it follows a motion.
    c.wait_state(START_TIMEOUT).unwrap();
    let report = c.stream(&there_and_back(1.0), |_| true).unwrap();
    let last = report.states.last().unwrap();
    assert_eq!(last.errors, 0, "{:?}", errors::names(last.errors));
    assert_eq!(last.q, READY);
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
