//! `clutch motion plan` end to end.

use clutch_tests::{clutch, json_of};

const READY: [&str; 7] = ["0", "-0.785", "0", "-2.356", "0", "1.571", "0.785"];

fn plan(extra: &[&str]) -> std::process::Output {
    let mut args = vec!["motion", "plan", "--json", "--from"];
    args.extend_from_slice(&READY);
    args.extend_from_slice(extra);
    clutch(&args)
}

fn floats(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn a_joint_move_reports_duration_limits_and_peaks() {
    let out = plan(&["--to", "1.0", "-0.3", "0.5", "-1.8", "0.2", "2.0", "0.0"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json_of(&out);
    assert!(v["duration"].as_f64().unwrap() > 0.5);
    assert!(v["franka_check"].as_str().unwrap().starts_with("passed"));
    for kind in ["velocity", "acceleration", "jerk"] {
        let limit = floats(&v["limits"][kind]);
        let peak = floats(&v["peak"][kind]);
        for (p, l) in peak.iter().zip(&limit) {
            assert!(*p <= l * (1.0 + 1e-6), "{kind} peak {p} over {l}");
        }
    }
    // A quarter of Franka's accelerations by default.
    assert!((floats(&v["limits"]["acceleration"])[0] - 3.75).abs() < 1e-9);
    let goal = floats(&v["goal"]);
    assert!((goal[3] + 1.8).abs() < 1e-9);
}

#[test]
fn a_pose_gives_pregrasp_approach_and_lift() {
    let out = plan(&["--to-pose", "0.5", "0.05", "0.2", "1", "0", "0", "0"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json_of(&out);
    let kinds: Vec<&str> = v["segments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["transit", "approach", "lift"]);
    assert!(v["franka_check"].as_str().unwrap().starts_with("passed"));
}

#[test]
fn bad_requests_fail_cleanly() {
    for (extra, expect) in [
        (vec!["--to", "0", "0", "0", "0.5", "0", "0", "0"], "joint 4"),
        (
            vec![
                "--to",
                "0",
                "0",
                "0",
                "-1",
                "0",
                "1",
                "0",
                "--acceleration-scale",
                "2",
            ],
            "acceleration",
        ),
        (
            vec!["--to-pose", "1.5", "0", "0.2", "1", "0", "0", "0"],
            "unreachable",
        ),
        (
            vec![
                "--to-pose",
                "0.5",
                "0",
                "0.2",
                "1",
                "0",
                "0",
                "0",
                "--approach",
                "-1",
            ],
            "approach distance",
        ),
    ] {
        let out = plan(&extra);
        assert_eq!(out.status.code(), Some(1), "{extra:?}");
        let err = json_of(&out)["error"].as_str().unwrap().to_string();
        assert!(err.contains(expect), "{extra:?}: {err}");
    }
}
