//! `clutch-hw --driver franka` against franka-sim, a MuJoCo server that speaks Franka's own
//! FCI protocol (robot server version 10, an FR3) and the Franka Hand's, started here on
//! loopback from `tests/franka_sim/setup` (pinned Python packages; the arm compiled from the
//! project's Panda URDF). Nothing stands in between: the adapter's franka-rs client talks
//! to the server's sockets, and this test talks to the adapter over iceoryx2 as the
//! executive does.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::time::{Duration, Instant};

use clutch_tests::bin;
use hw::client::Client;
use hw::messages::{
    AdapterAction, GripperAction, GripperRequest, MotionState, Refusal, RobotMode, RobotState,
    TrajectoryAck, TrajectoryHeader, TrajectoryPoint, errors,
};
use kinematics::{JointVector, SafetyScale};
use planner::motion::joint::JointTrajectory;
use planner::motion::limits::MotionLimits;

const READY: JointVector = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
/// What franka-sim says when it takes a new client (it serves one at a time).
const READY_FOR_CLIENT: &str = "Server ready for new client connection";
/// The virtual object franka-sim's hand holds between its fingers (m).
const OBJECT_WIDTH: f64 = 0.04;

/// A child process, ended (SIGTERM, then SIGKILL) when dropped; its output in `log`.
struct Process {
    child: Child,
    log: PathBuf,
}

impl Process {
    fn start(command: &mut Command, log: PathBuf) -> Self {
        let file = std::fs::File::create(&log).expect("log file");
        let child = command
            .stdout(file.try_clone().expect("log file"))
            .stderr(file)
            .spawn()
            .unwrap_or_else(|e| panic!("{command:?}: {e}"));
        Self { child, log }
    }

    fn output(&self) -> String {
        let mut text = String::new();
        if let Ok(mut f) = std::fs::File::open(&self.log) {
            let _ = f.read_to_string(&mut text);
        }
        text
    }

    /// How many times the output has said `line` so far.
    fn said(&self, line: &str) -> usize {
        self.output().matches(line).count()
    }

    /// Waits until the output says `line`; panics with the output if the process ends
    /// first or `timeout` passes.
    fn wait_for(&mut self, line: &str, timeout: Duration) {
        self.wait_for_more(line, 0, timeout);
    }

    /// Waits until the output has said `line` more than `times` times; panics with the
    /// output if the process ends first or `timeout` passes.
    fn wait_for_more(&mut self, line: &str, times: usize, timeout: Duration) {
        let start = Instant::now();
        loop {
            if self.said(line) > times {
                return;
            }
            if let Ok(Some(status)) = self.child.try_wait() {
                panic!(
                    "ended ({status}) before saying {line:?}:\n{}",
                    self.output()
                );
            }
            assert!(
                start.elapsed() < timeout,
                "no {line:?} in {timeout:?}:\n{}",
                self.output()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        unsafe { libc::kill(self.child.id() as i32, libc::SIGTERM) };
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(5) {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn work_dir() -> PathBuf {
    let dir = root().join("target/franka-sim");
    std::fs::create_dir_all(&dir).expect("target/franka-sim");
    dir
}

/// Installs franka-sim and compiles the arm's MJCF (tests/franka_sim/setup); the server's
/// path.
fn setup() -> PathBuf {
    let out = Command::new(root().join("tests/franka_sim/setup"))
        .arg(work_dir())
        .output()
        .expect("tests/franka_sim/setup runs");
    assert!(
        out.status.success(),
        "tests/franka_sim/setup failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    PathBuf::from(String::from_utf8_lossy(&out.stdout).trim())
}

/// franka-sim on loopback (ports 1337 and 1338), checking the motion limits as the robot
/// does, its hand holding a virtual object of [`OBJECT_WIDTH`].
fn start_server(server: &Path) -> Process {
    let mut p = Process::start(
        Command::new(server)
            .args(["--enforce-motion-limits", "--gripper-object-width"])
            .arg(OBJECT_WIDTH.to_string())
            .env("FR3_MJCF", work_dir().join("panda.xml")),
        work_dir().join("server.log"),
    );
    p.wait_for(READY_FOR_CLIENT, Duration::from_secs(60));
    p
}

fn start_adapter(extra: &[&str], log: &str) -> Process {
    let mut p = Process::start(
        Command::new(bin("hw", "clutch-hw"))
            .args(["--driver", "franka", "--robot", "127.0.0.1"])
            .args(extra),
        work_dir().join(log),
    );
    p.wait_for("franka robot at 127.0.0.1 ready", Duration::from_secs(60));
    p
}

fn connect() -> Client {
    let c = Client::connect().expect("client connects");
    c.wait_state(Duration::from_secs(10))
        .expect("clutch-hw publishes states");
    c
}

/// The newest state.
fn now(c: &Client) -> RobotState {
    let mut last = None;
    c.wait_states(Duration::from_secs(1), |s| last = Some(s))
        .expect("states");
    c.receive_states(|s| last = Some(s)).expect("states");
    last.expect("a state")
}

/// A jerk-limited motion (the planner's) from `from` to `to` at 1 kHz, and its header.
fn motion(id: u64, from: JointVector, to: JointVector) -> (TrajectoryHeader, Vec<TrajectoryPoint>) {
    let scale = SafetyScale::default();
    let limits = MotionLimits::new(scale, 0.1).unwrap();
    let plan = JointTrajectory::plan(&from, &to, &limits).unwrap();
    let n = (plan.duration() / 1e-3).ceil() as usize;
    let points = (0..=n)
        .map(|k| {
            let s = plan.sample((k as f64 * 1e-3).min(plan.duration()));
            TrajectoryPoint {
                q: s.q,
                dq: s.dq,
                ddq: s.ddq,
            }
        })
        .collect();
    let header = TrajectoryHeader {
        id,
        start: from,
        velocity_scale: scale.velocity,
        acceleration_scale: scale.acceleration,
        jerk_scale: scale.jerk,
        position_margin: scale.position_margin,
    };
    (header, points)
}

/// Sends a motion, then watches it to its end: the answer, and every state until then.
fn run(
    c: &Client,
    header: &TrajectoryHeader,
    points: &[TrajectoryPoint],
) -> (TrajectoryAck, Vec<RobotState>) {
    let mut states = Vec::new();
    let ack = c
        .execute(header, points, Duration::from_secs(2), |s| states.push(s))
        .expect("an answer");
    if ack.refusal != Refusal::Accepted as u32 {
        return (ack, states);
    }
    let deadline = Instant::now() + Duration::from_secs_f64(points.len() as f64 * 1e-3 + 10.0);
    loop {
        let mut ended = false;
        c.wait_states(Duration::from_secs(1), |s| {
            ended |= s.motion_id == header.id
                && MotionState::from_wire(s.motion_state) != Some(MotionState::Running);
            states.push(s);
        })
        .expect("states");
        if ended {
            return (ack, states);
        }
        assert!(
            Instant::now() < deadline,
            "motion {} never ended",
            header.id
        );
    }
}

fn max_abs(a: &JointVector, b: &JointVector) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn grasp(c: &Client, action: GripperAction, width: f64) -> (bool, bool, f64) {
    let r = c
        .gripper(
            &GripperRequest {
                action: action as u32,
                width,
                speed: 0.05,
                force: 20.0,
                epsilon_inner: 0.005,
                epsilon_outer: 0.005,
            },
            Duration::from_secs(20),
        )
        .expect("the hand answers");
    (r.accepted == 1, r.grasped == 1, r.width)
}

#[test]
fn the_franka_driver_drives_franka_sim_over_fci() {
    // With nothing listening the driver says so and the adapter does not start.
    let out = Command::new(bin("hw", "clutch-hw"))
        .args([
            "--driver",
            "franka",
            "--robot",
            "127.0.0.1:9",
            "--no-gripper",
        ])
        .output()
        .expect("clutch-hw runs");
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{text}");
    assert!(
        text.contains("cannot connect to the robot at 127.0.0.1:9"),
        "{text}"
    );

    let server = setup();
    let mut server = start_server(&server);
    let served = {
        let adapter = start_adapter(&[], "adapter.log");
        let c = connect();
        let start = now(&c);
        assert_eq!(RobotMode::from_wire(start.mode), Some(RobotMode::Idle));

        // A jerk-limited motion to the ready pose, tracked.
        let (header, points) = motion(1, start.q, READY);
        let (ack, states) = run(&c, &header, &points);
        assert_eq!(ack.refusal, Refusal::Accepted as u32, "{}", ack.reason());
        let end = *states.last().unwrap();
        assert_eq!(
            MotionState::from_wire(end.motion_state),
            Some(MotionState::Finished),
            "errors {:?}\n{}",
            errors::names(end.errors),
            adapter.output()
        );
        let tracking = states
            .iter()
            .filter(|s| s.motion_id == 1 && s.motion_index > 0)
            .map(|s| {
                max_abs(
                    &s.q,
                    &points[(s.motion_index as usize - 1).min(points.len() - 1)].q,
                )
            })
            .fold(0.0, f64::max);
        std::thread::sleep(Duration::from_millis(500));
        let settled = now(&c);
        let off = max_abs(&settled.q, &READY);
        eprintln!(
            "motion of {:.2} s to the ready pose: largest tracking error {tracking:.5} rad, {off:.5} rad off the goal 0.5 s after",
            points.len() as f64 * 1e-3
        );
        assert!(tracking < 0.05, "tracking error {tracking} rad");
        assert!(off < 0.005, "{off} rad off the ready pose");

        // The hand: a grasp of the object's width holds it, a narrower one does not.
        let (accepted, held, width) = grasp(&c, GripperAction::Grasp, OBJECT_WIDTH);
        eprintln!(
            "grasp of {OBJECT_WIDTH} m: accepted {accepted}, held {held}, fingers at {width:.4} m"
        );
        assert!(accepted && held, "grasp of the object's width");
        assert!((width - OBJECT_WIDTH).abs() < 0.005, "fingers at {width}");
        assert!(grasp(&c, GripperAction::Move, 0.08).0, "open");
        let (_, held, _) = grasp(&c, GripperAction::Grasp, 0.02);
        assert!(!held, "a 2 cm grasp of a 4 cm object holds nothing");

        // The FR3's joint 6 stops at 0.5409 rad (the Panda's at -0.0175), and its velocity
        // limit narrows towards there: the robot's own limits refuse a motion to 0.3 rad as
        // fast as the Panda may go before anything moves.
        let mut low = READY;
        low[5] = 0.3;
        let (header, points) = motion(2, now(&c).q, low);
        let (ack, _) = run(&c, &header, &points);
        assert!(
            [
                Refusal::VelocityLimits as u32,
                Refusal::PositionLimits as u32
            ]
            .contains(&ack.refusal),
            "{}",
            ack.reason()
        );
        assert_eq!(ack.joint, 6, "{}", ack.reason());
        eprintln!("with the robot's limits: refused, {}", ack.reason());
        server.said(READY_FOR_CLIENT)
    };
    // The server takes the next client once it has let go of this one.
    server.wait_for_more(READY_FOR_CLIENT, served, Duration::from_secs(20));
    // An adapter told to trust the Panda's limits lets it through: the robot stops it with a
    // reflex of its own, by name (the FR3's joint velocity limits narrow towards the ends of
    // the joints' ranges, so its velocity limit may trip before the position limit), and
    // recovers on request.
    let adapter = start_adapter(
        &["--robot-limits", "panda", "--no-gripper"],
        "adapter-panda.log",
    );
    let c = connect();
    let mut low = READY;
    low[5] = 0.3;
    let (header, points) = motion(3, now(&c).q, low);
    let (ack, states) = run(&c, &header, &points);
    assert_eq!(ack.refusal, Refusal::Accepted as u32, "{}", ack.reason());
    let end = *states.last().unwrap();
    assert_eq!(
        MotionState::from_wire(end.motion_state),
        Some(MotionState::Failed),
        "{}",
        adapter.output()
    );
    let reflex = now(&c);
    assert_eq!(RobotMode::from_wire(reflex.mode), Some(RobotMode::Reflex));
    assert!(
        reflex.errors & (errors::POSITION_LIMITS | errors::VELOCITY_LIMITS) != 0,
        "errors {:?}",
        errors::names(reflex.errors)
    );
    eprintln!(
        "with the Panda's limits: the robot's reflex {:?} at joint 6 = {:.4} rad",
        errors::names(reflex.errors),
        reflex.q[5]
    );
    let r = c
        .request(AdapterAction::Recover, Duration::from_secs(10))
        .expect("recover answered");
    assert_eq!(r.errors & errors::INVALID_COMMAND, 0, "recovery refused");
    std::thread::sleep(Duration::from_millis(200));
    let recovered = now(&c);
    assert_eq!(RobotMode::from_wire(recovered.mode), Some(RobotMode::Idle));
    assert_eq!(recovered.errors, 0, "{:?}", errors::names(recovered.errors));
    // And moves again.
    let (header, points) = motion(4, recovered.q, READY);
    let (ack, states) = run(&c, &header, &points);
    assert_eq!(ack.refusal, Refusal::Accepted as u32, "{}", ack.reason());
    assert_eq!(
        MotionState::from_wire(states.last().unwrap().motion_state),
        Some(MotionState::Finished)
    );
}
