//! `clutch demo` end to end with real processes: the executive starts the simulated robot
//! (`clutch-hw --driver sim`) and clears a table over iceoryx2.

use clutch_tests::{bin, clutch};

#[test]
fn the_demo_clears_a_one_box_table() {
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
        "4",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("cleared 1 of 1 objects"),
        "{stdout}\n{stderr}"
    );
    assert!(stdout.contains("0 still on the table"), "{stdout}");
    // Every stage of a pick shows in the transition log, with its reason.
    for stage in [
        "Observe → Plan",
        "Plan → Approach",
        "Approach → Grasp",
        "Grasp → Lift",
        "Verify → Done",
    ] {
        assert!(stderr.contains(stage), "no {stage} in\n{stderr}");
    }
}
