//! `clutch demo` end to end with real processes: the executive starts the simulated robot
//! (`clutch-hw --driver sim`) and works through a table over iceoryx2. Whether a pick
//! succeeds is not asserted yet: with the geometric grasp planner most grasps close on the
//! object without carrying it (issue 7's notes), and the outcome varies with timing.

use clutch_tests::{bin, clutch};

#[test]
fn the_demo_runs_every_stage_of_a_pick_over_real_processes() {
    bin("hw", "clutch-hw"); // `clutch demo` starts the clutch-hw next to it.
    let dir = std::env::temp_dir().join(format!("clutch-demo-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("one-box.json");
    let scene = clutch_tests::one_box_scene([0.05, 0.05, 0.08], 0.5, 0.0);
    std::fs::write(&path, serde_json::to_string(&scene).unwrap()).unwrap();
    let out = clutch(&[
        "demo",
        "--scene",
        path.to_str().unwrap(),
        "--max-picks",
        "2",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert!(stdout.contains(" of 1 objects in "), "{stdout}\n{stderr}");
    assert!(!stdout.contains("fault"), "{stdout}\n{stderr}");
    // Every stage of a pick shows in the transition log, with its reason.
    for stage in [
        "Observe → Plan",
        "Plan → Approach",
        "Approach → Grasp",
        "Grasp → Lift",
        "Idle: pick of 2 ended",
    ] {
        assert!(stderr.contains(stage), "no {stage} in\n{stderr}");
    }
}
