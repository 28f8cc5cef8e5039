//! The operator's commands against `clutch serve`, all real processes over iceoryx2: the
//! executive (`clutch serve`), the simulated or mock robot (`clutch-hw`), and each command
//! (`clutch look | pick | clear | status | abort`) as a process of its own.

use std::io::{BufRead, BufReader};
use std::process::{Child, ChildStderr, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use clutch_tests::{bin, clutch, one_box_file};

/// The scenarios share the services' names (one executive at a time): one after the other.
#[test]
fn the_operator_drives_the_executive_over_iceoryx2() {
    bin("hw", "clutch-hw");
    without_an_executive_a_command_says_to_start_one();
    look_then_pick_runs_every_stage();
    a_blocked_target_has_its_known_blocker_removed_first();
    abort_stops_a_running_clear_and_leaves_the_executive_idle();
    a_mock_driver_reflex_brings_the_executive_to_fault_with_its_name();
    the_mock_driver_with_a_scene_camera_runs_a_pick_in_the_loop();
}

/// A running `clutch serve` (or other child) whose stderr lines arrive on a channel; killed
/// with SIGTERM and reaped on drop.
struct Running {
    child: Child,
    lines: mpsc::Receiver<String>,
}

impl Running {
    fn start(program: &std::path::Path, args: &[&str]) -> Self {
        let mut child = Command::new(program)
            .args(args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let stderr: ChildStderr = child.stderr.take().unwrap();
        let (tx, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stderr).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        Self { child, lines }
    }

    /// Waits up to a minute for a stderr line containing `what`; the lines seen.
    fn wait_for(&self, what: &str) -> String {
        let mut seen = String::new();
        while let Ok(line) = self.lines.recv_timeout(Duration::from_secs(60)) {
            seen.push_str(&line);
            seen.push('\n');
            if line.contains(what) {
                return seen;
            }
        }
        panic!("no {what:?} in\n{seen}");
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        // SAFETY: signalling our own child process.
        unsafe { libc::kill(self.child.id() as i32, libc::SIGTERM) };
        let _ = self.child.wait();
    }
}

/// `clutch serve` on `scene`, with `extra` arguments.
fn serve(scene: &std::path::Path, pictures: &std::path::Path, extra: &[&str]) -> Running {
    let mut args = vec![
        "serve",
        "--scene",
        scene.to_str().unwrap(),
        "--pictures",
        pictures.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let s = Running::start(&bin("clutch", "clutch"), &args);
    s.wait_for("ready for orders");
    s
}

fn text(out: &std::process::Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

fn without_an_executive_a_command_says_to_start_one() {
    let out = clutch(&["status"]);
    assert!(!out.status.success());
    assert!(text(&out).contains("clutch serve"), "{}", text(&out));
}

fn look_then_pick_runs_every_stage() {
    let scene = one_box_file("operator-pick");
    let pictures = scene.parent().unwrap().join("pictures");
    let _serve = serve(&scene, &pictures, &[]);
    another_users_orders_are_refused();
    let out = clutch(&["status"]);
    assert!(text(&out).contains("Idle (idle)"), "{}", text(&out));
    let out = clutch(&["look"]);
    let seen = text(&out);
    assert!(out.status.success(), "{seen}");
    assert!(seen.contains("1 objects visible"), "{seen}");
    // The box's observed top is near its true one: centred at (0.5, 0), 8 cm tall.
    let row: Vec<f64> = seen
        .lines()
        .find(|l| l.trim_start().starts_with("1 "))
        .unwrap()
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((row[2] - 0.5).abs() < 0.02 && row[3].abs() < 0.02, "{seen}");
    assert!((row[7] - 0.05).abs() < 0.01, "{seen}");
    let png = std::fs::read(pictures.join("look.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let out = clutch(&["pick", "1"]);
    let log = text(&out);
    for stage in [
        "Idle → Observe [object 1]",
        "Plan → Approach [object 1]",
        "Approach → Grasp [object 1]",
        "Grasp → Lift [object 1]",
        "→ Idle: pick of 1 ended",
    ] {
        assert!(log.contains(stage), "no {stage} in\n{log}");
    }
    // Whether the geometric planner's grasp carries the box varies (issue 7's notes); what
    // the executive reports must match the table.
    let picked = log.contains("pick of 1: picked");
    assert_eq!(out.status.success(), picked, "{log}");
    assert!(picked || log.contains("pick of 1: missed"), "{log}");
    let out = clutch(&["look"]);
    let visible = if picked {
        "0 objects visible"
    } else {
        "1 objects visible"
    };
    assert!(text(&out).contains(visible), "{log}\n{}", text(&out));
}

/// Orders from a process of another user — the system's `nobody`, its uid and gid — are
/// refused before they reach the executive (iceoryx2's files are their owner's only, and
/// clutch refuses iceoryx2's folder of another user), saying why; the executive stays idle
/// (the caller checks). Running a process as another user takes root: as any other user
/// this says so and checks nothing.
fn another_users_orders_are_refused() {
    use std::os::unix::fs::PermissionsExt;
    use std::os::unix::process::CommandExt;

    // SAFETY: geteuid has no preconditions.
    let me = unsafe { libc::geteuid() };
    if me != 0 {
        eprintln!("not root: orders from another user are not tried");
        return;
    }
    // A copy of clutch the other user may run, wherever the checkout lies.
    let dir = std::env::temp_dir().join(format!("clutch-other-user-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let exe = dir.join("clutch");
    std::fs::copy(bin("clutch", "clutch"), &exe).unwrap();
    for p in [&dir, &exe] {
        std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    for order in [&["pick", "1"][..], &["clear"], &["abort"], &["status"]] {
        let out = Command::new(&exe)
            .args(order)
            .uid(65534)
            .gid(65534)
            .current_dir(&dir)
            .output()
            .unwrap();
        let said = text(&out);
        assert!(!out.status.success(), "{order:?} as nobody: {said}");
        assert!(
            said.contains(&format!(
                "belongs to uid {me}, not to this process's uid 65534"
            )),
            "{order:?} as nobody: {said}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The target stands between three boxes: one on its −x side, two on its ±y sides, 5 mm
/// away, so that every grasp of it collides; removing the −x box frees the grasps that close
/// along x, removing either other box frees none. The executive must remove the −x box first,
/// whether the pick is its first order or follows a look (another frame, other depth noise).
fn a_blocked_target_has_its_known_blocker_removed_first() {
    let mut s = clutch_tests::one_box_scene([0.04, 0.04, 0.06], 0.5, 0.0);
    for (id, size, x, y) in [
        (2, [0.04, 0.06, 0.05], 0.455, 0.0),
        (3, [0.03, 0.03, 0.05], 0.5, -0.04),
        (4, [0.03, 0.03, 0.05], 0.5, 0.04),
    ] {
        let mut o = s.objects[0].clone();
        o.id = id;
        o.mesh = sim::objects::MeshSpec::Box { size };
        o.pose.position = [x, y, 0.0];
        s.objects.push(o);
    }
    let scene = clutch_tests::scene_file("operator-blocked", &s);
    for look_first in [false, true] {
        // The default cascade: CollisionNet passes some grasps whose fingers go into the
        // gaps, which the path check refuses; the grasps that clear the boxes hold the
        // target's top by a corner or meet its edge with one fingertip, which the choice
        // passes over.
        let _serve = serve(&scene, &scene.with_file_name("pictures"), &[]);
        if look_first {
            let look = clutch(&["look"]);
            assert!(look.status.success(), "{}", text(&look));
        }
        let out = clutch(&["pick", "1"]);
        let log = text(&out);
        assert!(
            log.contains("Plan → RankBlockers [object 1]:"),
            "look first: {look_first}\n{log}"
        );
        // Instance 2 is the −x box: first in the ranking, and the object removed.
        assert!(
            log.contains("removing object 2 first"),
            "look first: {look_first}\n{log}"
        );
        assert!(log.contains("ranking 2 α"), "{log}");
        assert!(log.contains("Observe [object 2]: attempt 1"), "{log}");
    }
}

fn abort_stops_a_running_clear_and_leaves_the_executive_idle() {
    // Three boxes well apart: the clear has two more picks to go when the first reaches
    // Approach, however fast the machine, so the abort finds it running.
    let mut s = clutch_tests::one_box_scene([0.05, 0.05, 0.08], 0.5, 0.0);
    for (id, y) in [(2, 0.2), (3, -0.2)] {
        let mut o = s.objects[0].clone();
        o.id = id;
        o.pose.position = [0.45, y, 0.0];
        s.objects.push(o);
    }
    let scene = clutch_tests::scene_file("operator-abort", &s);
    let pictures = scene.parent().unwrap().join("pictures");
    let _serve = serve(&scene, &pictures, &[]);
    let mut clear = Command::new(bin("clutch", "clutch"))
        .arg("clear")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut clear_out = BufReader::new(clear.stdout.take().unwrap()).lines();
    let mut log = String::new();
    for line in clear_out.by_ref() {
        let line = line.unwrap();
        log.push_str(&line);
        log.push('\n');
        if line.contains("→ Approach") {
            break;
        }
    }
    assert!(log.contains("→ Approach"), "{log}");
    // A second order while one runs is refused.
    let busy = clutch(&["look"]);
    assert!(!busy.status.success());
    assert!(text(&busy).contains("busy"), "{}", text(&busy));
    let out = clutch(&["abort"]);
    assert!(out.status.success(), "{}", text(&out));
    for line in clear_out {
        log.push_str(&line.unwrap());
        log.push('\n');
    }
    assert!(!clear.wait().unwrap().success(), "{log}");
    assert!(log.contains("→ Idle"), "{log}");
    assert!(log.contains("aborted by the operator"), "{log}");
    let out = clutch(&["status"]);
    assert!(text(&out).contains("Idle (idle)"), "{}", text(&out));
}

fn a_mock_driver_reflex_brings_the_executive_to_fault_with_its_name() {
    // The mock robot collides in its first motion (a reflex at the first moving cycle):
    // the executive's move to the observation pose, however long the start took.
    let _robot = Running::start(
        &bin("hw", "clutch-hw"),
        &["--driver", "mock", "--fault", "1:collision"],
    );
    _robot.wait_for("mock robot ready");
    let serve = Running::start(&bin("clutch", "clutch"), &["serve", "--connect"]);
    serve.wait_for("ready for orders");
    let out = clutch(&["look"]);
    let said = text(&out);
    assert!(!out.status.success(), "{said}");
    assert!(said.contains("joint_reflex"), "{said}");
    let out = clutch(&["status"]);
    assert!(text(&out).contains("Fault (idle)"), "{}", text(&out));
}

/// Hardware in the loop: `clutch-hw --driver mock --camera sim:SCENE --no-masks` (the mock
/// Franka, a camera rendering the scene file at the measured arm pose, depth only) and
/// `clutch serve --connect`: `clutch pick 1` finds the box by clustering, the mock's fingers
/// stop on it, and Verify sees it gone once the hand let it go in the drop zone.
fn the_mock_driver_with_a_scene_camera_runs_a_pick_in_the_loop() {
    let scene = one_box_file("operator-hil");
    let camera = format!("sim:{}", scene.to_str().unwrap());
    let robot = Running::start(
        &bin("hw", "clutch-hw"),
        &["--driver", "mock", "--camera", &camera, "--no-masks"],
    );
    robot.wait_for("mock robot ready");
    let pictures = scene.with_file_name("pictures");
    let serve = Running::start(
        &bin("clutch", "clutch"),
        &[
            "serve",
            "--connect",
            "--pictures",
            pictures.to_str().unwrap(),
        ],
    );
    serve.wait_for("ready for orders");
    let out = clutch(&["pick", "1"]);
    let log = text(&out);
    assert!(out.status.success(), "{log}");
    assert!(
        log.contains("Grasp → Lift [object 1]: fingers stopped at"),
        "{log}"
    );
    assert!(log.contains("object 1 is gone from the table"), "{log}");
    robot.wait_for("let go off the table: gone");
}
