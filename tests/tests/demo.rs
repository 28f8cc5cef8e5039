//! `clutch demo` end to end with real processes: the executive starts the simulated robot
//! (`clutch-hw --driver sim`) and works through a table over iceoryx2: a single pick that
//! succeeds, the quick start clearing the demo table, the fault drills, and frames without
//! instance masks.

use clutch_tests::{bin, clutch, one_box_file};
use kinematics::cell::Cell;

/// The scenarios share the contract's service names (one simulated robot at a time), so
/// they run one after the other.
#[test]
fn the_demo_over_real_processes() {
    the_demo_runs_every_stage_of_a_pick();
    the_quick_start_clears_the_demo_table();
    a_moved_cell_clears_the_demo_table();
    a_killed_adapter_brings_the_executive_to_fault_without_hanging();
    a_reflex_brings_the_executive_to_fault_with_its_name();
    a_dropped_link_is_recovered_and_the_pick_goes_on();
    a_stopped_executive_leaves_the_motion_to_finish_as_planned();
    bench_clear_accounts_for_every_object_of_a_pile();
    frames_without_masks_are_segmented_by_the_executive();
    the_log_is_json_for_scripts();
}

/// `clutch --log json demo`: every transition a JSON object on its own line, with its time,
/// stages and object inside the pick's span; `CLUTCH_LOG=warn` leaves the transitions out.
fn the_log_is_json_for_scripts() {
    let path = one_box_file("demo-json-log");
    let mut args = vec!["--log", "json"];
    args.extend(demo_args(&path, &["--max-picks", "1"]));
    let out = clutch(&args);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    let events: Vec<serde_json::Value> = stderr
        .lines()
        .filter(|l| l.starts_with('{'))
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect();
    let done = events
        .iter()
        .find(|e| e["from"] == "Verify" && e["to"] == "Done")
        .unwrap_or_else(|| panic!("no Verify → Done event: {stderr}"));
    assert_eq!(done["object"], 1, "{done}");
    assert_eq!(done["span"]["name"], "pick", "{done}");
    assert!(done["at_s"].as_f64().unwrap() > 0.0, "{done}");
    assert!(!stderr.lines().any(|l| l.starts_with("[")), "{stderr}");
    let quiet = std::process::Command::new(bin("clutch", "clutch"))
        .args(demo_args(&path, &["--max-picks", "1"]))
        .env("CLUTCH_LOG", "warn")
        .output()
        .unwrap();
    let quiet_err = String::from_utf8_lossy(&quiet.stderr);
    assert!(quiet.status.success(), "{quiet_err}");
    assert!(!quiet_err.contains("Verify → Done"), "{quiet_err}");
}

/// `clutch demo --no-masks`: the simulated camera sends depth only, as a real one; the
/// executive finds the box by clustering above the table plane, picks it, and its Verify
/// sees it gone.
fn frames_without_masks_are_segmented_by_the_executive() {
    let path = one_box_file("demo-no-masks");
    let out = clutch(&demo_args(&path, &["--max-picks", "2", "--no-masks"]));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    the_box_is_gone(&stdout, &stderr);
}

/// The one box picked within the two attempts, and gone from the table at Verify.
fn the_box_is_gone(stdout: &str, stderr: &str) {
    assert!(
        ["in 1 picks", "in 2 picks"]
            .iter()
            .any(|n| stdout.contains(&format!("cleared 1 of 1 objects {n}"))),
        "{stdout}\n{stderr}"
    );
    assert!(
        stderr.contains("Verify → Done: object 1 is gone from the table"),
        "{stderr}"
    );
}

/// `clutch bench clear --pile` on one pile of three: at least one object picked, and every
/// object accounted for — cleared, left on the table, or knocked off.
fn bench_clear_accounts_for_every_object_of_a_pile() {
    let out = clutch(&[
        "bench",
        "clear",
        "--scenes",
        "1",
        "--pile",
        "--pile-objects",
        "3",
        "--json",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let s = &v["scenes"][0];
    let n = |k: &str| s[k].as_u64().unwrap_or_else(|| panic!("no {k} in {s}"));
    assert_eq!(s["layout"], "pile");
    assert_eq!(n("objects"), 3);
    assert!(n("picked") >= 1, "{s}");
    assert!(n("picked_first_attempt") <= n("picked") && n("picked") <= n("picks"));
    assert_eq!(n("cleared") + n("left") + n("knocked_off"), 3, "{s}");
    assert!(n("attempts") >= n("picks"), "{s}");
}

/// `clutch demo` on the scene at `path`, its pictures beside it, with `extra` flags.
fn demo_args<'a>(path: &'a std::path::Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["demo", "--scene", path.to_str().unwrap()];
    args.extend(["--pictures", path.parent().unwrap().to_str().unwrap()]);
    args.extend(extra);
    args
}

/// One pick of `clutch demo` on a one-box scene named `name` with the robot playing `fault`.
fn drill(name: &str, fault: &str) -> std::process::Output {
    let path = one_box_file(name);
    clutch(&demo_args(&path, &["--max-picks", "1", "--fault", fault]))
}

/// A one-pick `clutch demo` on a one-box scene named `name`, started and read until its log
/// shows `stage`: the process, the rest of its log, and the log so far.
fn demo_until(
    name: &str,
    stage: &str,
) -> (
    std::process::Child,
    std::io::Lines<std::io::BufReader<std::process::ChildStderr>>,
    String,
) {
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};

    let path = one_box_file(name);
    let mut demo = Command::new(bin("clutch", "clutch"))
        .args(demo_args(&path, &["--max-picks", "1"]))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(demo.stderr.take().unwrap()).lines();
    let mut log = String::new();
    for line in lines.by_ref() {
        let line = line.unwrap();
        log.push_str(&line);
        log.push('\n');
        if line.contains(stage) {
            break;
        }
    }
    assert!(log.contains(stage), "the pick never started:\n{log}");
    (demo, lines, log)
}

/// The robot stops with a reflex mid-pick: the executive stops in Fault and names it.
fn a_reflex_brings_the_executive_to_fault_with_its_name() {
    let out = drill("demo-reflex", "2500:reflex");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(stderr.contains("→ Fault"), "{stderr}");
    assert!(stderr.contains("joint_reflex"), "{stderr}");
}

/// The link to the robot drops mid-pick (`communication_constraints_violation`, as when
/// setpoints stop arriving): the executive recovers the arm at rest and goes on with the
/// motion from where it stopped, and the pick runs to its end.
fn a_dropped_link_is_recovered_and_the_pick_goes_on() {
    let out = drill("demo-link", "3000:link");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert!(!stdout.contains("fault"), "{stdout}\n{stderr}");
    assert!(
        stderr.contains("the link failed")
            && stderr.contains("communication_constraints_violation"),
        "{stderr}"
    );
    assert!(stderr.contains("Idle: pick of 1 ended"), "{stderr}");
}

/// The executive process is stopped (SIGSTOP) for 200 ms mid-transit and continued: the
/// adapter plays the motion on from its own copy, so it finishes as planned — no fault,
/// nothing resumed — and the pick runs to its end.
fn a_stopped_executive_leaves_the_motion_to_finish_as_planned() {
    use std::io::Read;
    use std::time::Duration;

    let (mut demo, lines, mut log) = demo_until("demo-sigstop", "Plan → Approach");
    std::thread::sleep(Duration::from_millis(300));
    let pid = demo.id() as i32;
    unsafe { libc::kill(pid, libc::SIGSTOP) };
    std::thread::sleep(Duration::from_millis(200));
    unsafe { libc::kill(pid, libc::SIGCONT) };
    for line in lines {
        log.push_str(&line.unwrap());
        log.push('\n');
    }
    let mut stdout = String::new();
    demo.stdout
        .take()
        .unwrap()
        .read_to_string(&mut stdout)
        .unwrap();
    let status = demo.wait().unwrap();
    assert!(status.success(), "{stdout}\n{log}");
    the_box_is_gone(&stdout, &log);
    assert!(
        !log.contains("Fault") && !log.contains("link failed"),
        "{log}"
    );
    assert!(stdout.contains("(0 resumed after a lost link)"), "{stdout}");
    // The stop fell inside the approach's motion: it ran on for longer than the stop began.
    let at = |stage: &str| -> f64 {
        let line = log.lines().find(|l| l.contains(stage)).unwrap();
        line[1..line.find(" s]").unwrap()].trim().parse().unwrap()
    };
    let approach = at("Approach → Grasp") - at("Plan → Approach");
    assert!(approach > 0.7, "the approach took {approach} s:\n{log}");
}

fn the_demo_runs_every_stage_of_a_pick() {
    bin("hw", "clutch-hw"); // `clutch demo` starts the clutch-hw next to it.
    let path = one_box_file("demo-stages");
    let pictures = path.parent().unwrap();
    let recording = pictures.join("run.rrd");
    let rrd = recording.to_str().unwrap();
    let out = clutch(&demo_args(&path, &["--max-picks", "2", "--rerun", rrd]));
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    // The Rerun recording of the run is complete, under its name.
    assert!(
        stdout.contains(&format!("rerun recording: {rrd}")),
        "{stdout}"
    );
    let bytes = std::fs::read(&recording).unwrap();
    assert!(bytes.len() > 10_000, "{} bytes", bytes.len());
    assert!(!pictures.join("run.rrd.part").exists());
    the_box_is_gone(&stdout, &stderr);
    assert!(!stdout.contains("fault"), "{stdout}\n{stderr}");
    // Every stage of a pick shows in the transition log, with its reason.
    for stage in [
        "Observe → Plan",
        "Plan → Approach",
        "Approach → Grasp",
        "Grasp → Lift",
        "Idle: pick of 1 ended",
    ] {
        assert!(stderr.contains(stage), "no {stage} in\n{stderr}");
    }
    // Each planning left its grasps picture.
    let png = std::fs::read(pictures.join("plan-001-object-1-grasps.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

/// `clutch demo` as the README's quick start runs it: the demo table, every object gone.
fn the_quick_start_clears_the_demo_table() {
    let dir = std::env::temp_dir().join(format!("clutch-quick-start-{}", std::process::id()));
    demo_clears_five(&["demo", "--pictures", dir.to_str().unwrap()]);
}

/// Runs `clutch` with `args`, checks that it cleared all five objects of the demo table with
/// none left or knocked off; its standard output and error.
fn demo_clears_five(args: &[&str]) -> (String, String) {
    let out = clutch(args);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("cleared 5 of 5 objects")
            && stdout.contains(", 0 still on the table, 0 knocked off"),
        "{stdout}\n{stderr}"
    );
    (stdout, stderr)
}

/// `clutch --cell cells/moved.toml demo`: a smaller table 5 cm higher and shifted, the drop
/// zone on the other side and the camera re-mounted. The simulator is built from the same
/// cell (the demo table moved onto its table, frames through its camera mount), every object
/// is picked and let go at the cell's drop zone, and the cell written next to the scene reads
/// back as the one given.
fn a_moved_cell_clears_the_demo_table() {
    let cell_file = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../cells/moved.toml");
    let pictures = std::env::temp_dir().join(format!("clutch-moved-cell-{}", std::process::id()));
    let (stdout, stderr) = demo_clears_five(&[
        "--cell",
        cell_file.to_str().unwrap(),
        "demo",
        "--pictures",
        pictures.to_str().unwrap(),
    ]);
    let dropped = stderr
        .lines()
        .filter(|l| l.contains("left the table") && l.contains("hand at (0.35, -0.40, 0.40) m"))
        .count();
    assert_eq!(dropped, 5, "{stderr}");
    let written = stdout
        .split("cell ")
        .nth(1)
        .and_then(|rest| rest.split(')').next())
        .unwrap_or_else(|| panic!("no cell file named: {stdout}"));
    let given = Cell::load(&cell_file).unwrap();
    assert_eq!(Cell::load(written.as_ref()).unwrap(), given);
}

/// The adapter dies mid-pick: the executive stops with a fault that says why, and exits
/// instead of hanging.
fn a_killed_adapter_brings_the_executive_to_fault_without_hanging() {
    use std::time::{Duration, Instant};

    bin("hw", "clutch-hw");
    // Once the arm is on its way to the grasp, kill the adapter (the demo's child).
    let (mut demo, lines, mut log) = demo_until("demo-killed", "Plan → Approach");
    let children =
        std::fs::read_to_string(format!("/proc/{}/task/{}/children", demo.id(), demo.id()))
            .unwrap();
    for pid in children.split_whitespace() {
        unsafe { libc::kill(pid.parse().unwrap(), libc::SIGKILL) };
    }
    let started = Instant::now();
    for line in lines {
        log.push_str(&line.unwrap());
        log.push('\n');
    }
    let status = loop {
        if let Some(s) = demo.try_wait().unwrap() {
            break s;
        }
        assert!(
            started.elapsed() < Duration::from_secs(30),
            "the executive hangs:\n{log}"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(!status.success(), "{log}");
    assert!(log.contains("→ Fault"), "{log}");
    assert!(log.contains("no robot state"), "{log}");
}
