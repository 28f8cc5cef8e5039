//! The adapter as a real separate process: a client (this test) streams a trajectory to
//! `clutch-hw --driver mock` over iceoryx2 and watches the robot state come back.

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use clutch_tests::bin;
use hw::messages::{JointCommand, RobotMode, RobotState, errors, services};
use iceoryx2::prelude::*;

const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];

/// Joint 1 moves 0.5 rad and back over `seconds` (quintic each way), 1 kHz commands.
fn stream(seconds: f64) -> Vec<JointCommand> {
    let n = (seconds * 1000.0) as usize;
    let half = n / 2;
    let t_half = half as f64 / 1000.0;
    (0..=n)
        .map(|k| {
            let (s, dir) = if k <= half {
                (k as f64 / half as f64, 1.0)
            } else {
                ((k - half) as f64 / half as f64, -1.0)
            };
            let p = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
            let v = (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / t_half;
            let a = (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3)) / (t_half * t_half);
            let mut q = READY;
            q[0] += if dir > 0.0 { 0.5 * p } else { 0.5 * (1.0 - p) };
            let mut dq = [0.0; 7];
            dq[0] = dir * 0.5 * v;
            let mut ddq = [0.0; 7];
            ddq[0] = dir * 0.5 * a;
            JointCommand {
                sequence: k as u64,
                timestamp_ns: 0,
                q,
                dq,
                ddq,
            }
        })
        .collect()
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
        .args(["--driver", "mock"])
        .args(args)
        .stdout(Stdio::null())
        .spawn()
        .expect("clutch-hw starts");
    Adapter(child)
}

/// The client side of the contract.
struct Client {
    _node: Node<ipc::Service>,
    commands: iceoryx2::port::publisher::Publisher<ipc::Service, JointCommand, ()>,
    states: iceoryx2::port::subscriber::Subscriber<ipc::Service, RobotState, ()>,
}

fn client() -> Client {
    let node = NodeBuilder::new().create::<ipc::Service>().unwrap();
    let commands = node
        .service_builder(&ServiceName::new(services::JOINT_COMMAND).unwrap())
        .publish_subscribe::<JointCommand>()
        .subscriber_max_buffer_size(64)
        .open_or_create()
        .unwrap()
        .publisher_builder()
        .create()
        .unwrap();
    let states = node
        .service_builder(&ServiceName::new(services::ROBOT_STATE).unwrap())
        .publish_subscribe::<RobotState>()
        .open_or_create()
        .unwrap()
        .subscriber_builder()
        .create()
        .unwrap();
    Client {
        _node: node,
        commands,
        states,
    }
}

/// Publishes `commands` at 1 kHz to absolute deadlines, calling `after(sent)` after each.
fn send_paced(c: &Client, commands: &[JointCommand], mut after: impl FnMut(usize)) {
    let start = Instant::now();
    for (k, cmd) in commands.iter().enumerate() {
        let deadline = start + Duration::from_micros(1000 * k as u64);
        let now = Instant::now();
        if deadline > now {
            std::thread::sleep(deadline - now);
        }
        c.commands.send_copy(*cmd).unwrap();
        after(k + 1);
    }
}

/// Waits until the adapter publishes states; returns the latest.
fn wait_for_state(c: &Client) -> RobotState {
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let mut last = None;
        while let Some(s) = c.states.receive().unwrap() {
            last = Some(*s);
        }
        if let Some(s) = last {
            return s;
        }
        assert!(Instant::now() < deadline, "clutch-hw published no state");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// The scenarios share the contract's service names, so they run one after the other.
#[test]
fn the_adapter_process_follows_streams_and_stops_on_silence() {
    ten_second_stream_is_followed_without_a_lost_message();
    commands_stopping_mid_motion_stop_the_arm_with_a_named_fault();
    a_killed_client_stops_the_arm();
    a_new_adapter_starts_after_the_old_one_is_killed();
}

/// Not a test on its own: run by `a_killed_client_stops_the_arm` as the client process,
/// which streams a long motion until it is killed.
#[test]
#[ignore = "a helper process for the cross-process test"]
fn client_process_streams_until_killed() {
    if std::env::var_os("CLUTCH_CLIENT_PROCESS").is_none() {
        return;
    }
    let c = client();
    wait_for_state(&c);
    let commands = stream(20.0);
    send_paced(&c, &commands, |_| {});
}

fn a_killed_client_stops_the_arm() {
    let _adapter = start_adapter(&[]);
    let observer = client();
    wait_for_state(&observer);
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
    // Wait until the arm moves, then kill the client mid-motion.
    let deadline = Instant::now() + Duration::from_secs(20);
    while RobotMode::from_wire(wait_for_state(&observer).mode) != Some(RobotMode::Moving) {
        assert!(
            Instant::now() < deadline,
            "the client never started the arm"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(1500));
    unsafe { libc::kill(child.id() as i32, libc::SIGKILL) };
    let _ = child.wait();
    std::thread::sleep(Duration::from_millis(300));
    let s = wait_for_state(&observer);
    assert_eq!(
        RobotMode::from_wire(s.mode),
        Some(RobotMode::Reflex),
        "{:?}",
        errors::names(s.errors)
    );
    assert!(
        s.errors != 0 && s.dq.iter().all(|v| *v == 0.0),
        "{:?} {:?}",
        errors::names(s.errors),
        s.dq
    );
}

fn a_new_adapter_starts_after_the_old_one_is_killed() {
    let old = start_adapter(&[]);
    let c = client();
    wait_for_state(&c);
    unsafe { libc::kill(old.0.id() as i32, libc::SIGKILL) };
    std::thread::sleep(Duration::from_millis(100));
    drop(old);
    let _new = start_adapter(&[]);
    // Fresh states flow again from the new process.
    let first = wait_for_state(&c);
    std::thread::sleep(Duration::from_millis(50));
    let later = wait_for_state(&c);
    assert!(
        later.sequence > first.sequence,
        "the new adapter publishes no new state"
    );
}

fn ten_second_stream_is_followed_without_a_lost_message() {
    let _adapter = start_adapter(&[]);
    let c = client();
    wait_for_state(&c);
    let commands = stream(10.0);
    let mut states: Vec<(usize, RobotState)> = Vec::with_capacity(12_000);
    send_paced(&c, &commands, |sent| {
        while let Some(s) = c.states.receive().unwrap() {
            states.push((sent, *s));
        }
    });
    for _ in 0..100 {
        std::thread::sleep(Duration::from_millis(1));
        while let Some(s) = c.states.receive().unwrap() {
            states.push((commands.len(), *s));
        }
    }
    let moving: Vec<&(usize, RobotState)> = states
        .iter()
        .filter(|(_, s)| s.errors == 0 && RobotMode::from_wire(s.mode) == Some(RobotMode::Moving))
        .collect();
    assert!(
        states.iter().all(|(_, s)| s.errors == 0),
        "errors: {:?}",
        states
            .iter()
            .map(|(_, s)| errors::names(s.errors))
            .find(|e| !e.is_empty())
    );
    // Every command was applied, in order: the applied sequence numbers have no gap.
    let mut applied: Vec<u64> = moving.iter().map(|(_, s)| s.last_command).collect();
    applied.dedup();
    assert_eq!(applied.first(), Some(&0));
    assert_eq!(applied.last(), Some(&(commands.len() as u64 - 1)));
    // No message is lost in transport: the adapter received every command sent.
    let received = states.iter().map(|(_, s)| s.received).max().unwrap();
    assert_eq!(
        received,
        commands.len() as u64,
        "commands lost between the processes"
    );
    // Commands that arrived after their cycle was extrapolated are skipped, as on a Panda;
    // they must stay rare and never reach the 20 in a row that stop the arm.
    let skipped: u64 = applied.windows(2).map(|w| w[1] - w[0] - 1).sum();
    eprintln!("late commands skipped: {skipped} of {}", commands.len());
    assert!(
        skipped * 100 <= commands.len() as u64,
        "{skipped} late commands"
    );
    // A state that applied a new command carries exactly that command (others extrapolate).
    for w in moving.windows(2) {
        let (prev, s) = (&w[0].1, &w[1].1);
        if s.sequence == prev.sequence + 1 && s.last_command != prev.last_command {
            assert_eq!(s.q, commands[s.last_command as usize].q);
        }
    }
    // Lag: commands sent when the state arrived minus commands applied.
    let mut lags: Vec<i64> = moving
        .iter()
        .map(|(sent, s)| *sent as i64 - (s.last_command as i64 + 1))
        .collect();
    lags.sort_unstable();
    let median = lags[lags.len() / 2];
    eprintln!(
        "lag in cycles: median {median}, p99 {}, max {}",
        lags[lags.len() * 99 / 100],
        lags.last().unwrap()
    );
    // Measured: median 2–3 cycles from the client's send to its read of the state (the phase
    // offset of the two loops on each side, plus the adapter's one-command jitter reserve).
    assert!(
        median <= 3 && *lags.last().unwrap() <= 6,
        "the state trails the commands by {median} cycles"
    );
}

fn commands_stopping_mid_motion_stop_the_arm_with_a_named_fault() {
    let _adapter = start_adapter(&[]);
    let c = client();
    wait_for_state(&c);
    let commands = stream(2.0);
    send_paced(&c, &commands[..700], |_| {});
    // The client goes silent while the arm moves.
    std::thread::sleep(Duration::from_millis(300));
    let s = wait_for_state(&c);
    assert_eq!(RobotMode::from_wire(s.mode), Some(RobotMode::Reflex));
    assert!(
        errors::names(s.errors).contains(&"communication_constraints_violation"),
        "{:?}",
        errors::names(s.errors)
    );
    assert!(
        s.dq.iter().all(|v| *v == 0.0),
        "the arm did not stop: {:?}",
        s.dq
    );
}
