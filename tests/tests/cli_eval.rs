//! `clutch eval` end to end on one held-out scene: the files it writes, the cascade's curve
//! matched against the geometric planner's operating point, the thresholds, the first
//! choices tried alone, bad flags.

use clutch_tests::clutch;

/// Runs `clutch eval` on one 3-object held-out scene (objects of every family) into a fresh
/// folder; its results.json.
fn eval(name: &str, extra: &[&str]) -> serde_json::Value {
    let dir = std::env::temp_dir().join(format!("clutch-eval-{name}-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let mut args = vec![
        "eval",
        "--scenes",
        "1",
        "--objects",
        "3",
        "--seed",
        "6",
        "--out",
        d,
    ];
    args.extend_from_slice(extra);
    let out = clutch(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    if extra.contains(&"--first-choice-only") {
        assert!(!dir.join("curves.csv").exists() && !dir.join("chart.png").exists());
    } else {
        let csv = std::fs::read_to_string(dir.join("curves.csv")).unwrap();
        assert!(csv.starts_with("method,threshold,success,coverage,selected\n"));
        assert!(dir.join("chart.png").exists());
    }
    let results = std::fs::read_to_string(dir.join("results.json")).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    serde_json::from_str(&results).unwrap()
}

#[test]
fn the_cascade_is_matched_against_the_geometric_operating_point() {
    let r = eval("matched", &["--methods", "cascaded,geometric"]);
    assert_eq!(r["quality_threshold"], 0.3);
    assert_eq!(r["sampling_rounds"], 3);
    let methods = r["methods"].as_array().unwrap();
    let (cascade, geometric) = (&methods[0], &methods[1]);
    assert_eq!(cascade["method"], "cascaded");
    assert!(cascade["proposals_scored"].as_u64().unwrap() > 0);
    assert!(
        geometric.get("matched").is_none(),
        "the reference is not matched against itself"
    );
    let matched = &cascade["matched"];
    assert_eq!(matched["reference"], "geometric");
    // On this scene the geometric planner lifts some of its grasps and the cascade has both
    // points: each one of its curve's, covering (succeeding) at least as much as the
    // geometric planner's full output.
    assert!(geometric["success"].as_f64().unwrap() > 0.0, "{geometric}");
    let curve = cascade["curve"].as_array().unwrap();
    for (key, field, of) in [
        ("at_its_coverage", "coverage", "coverage"),
        ("at_its_success", "success", "success"),
    ] {
        let p = &matched[key];
        assert!(curve.contains(p), "{key}: {p}");
        assert!(p[field].as_f64().unwrap() >= geometric[of].as_f64().unwrap() - 1e-12);
    }
}

#[test]
fn a_higher_quality_threshold_lets_fewer_grasps_through() {
    let all = eval("low", &["--methods", "cascaded"]);
    let few = eval(
        "high",
        &["--methods", "cascaded", "--quality-threshold", "0.95"],
    );
    assert_eq!(few["quality_threshold"], 0.95);
    let scored = |r: &serde_json::Value| r["methods"][0]["proposals_scored"].as_u64().unwrap();
    assert!(
        scored(&few) < scored(&all),
        "{} {}",
        scored(&few),
        scored(&all)
    );
    assert!(
        all["methods"][0].get("matched").is_none(),
        "no reference run"
    );
}

#[test]
fn the_first_choices_alone_are_the_full_runs_first_choices() {
    let full = eval("full", &["--methods", "cascaded"]);
    let fast = eval("fast", &["--methods", "cascaded", "--first-choice-only"]);
    assert_eq!(full["every_grasp"], true);
    assert_eq!(fast["every_grasp"], false);
    let (f, q) = (&full["methods"][0], &fast["methods"][0]);
    for key in ["targets", "first_pick", "chosen", "none_chosen", "unchosen"] {
        assert_eq!(f[key], q[key], "{key}");
    }
    assert_eq!(
        f["by_split"][0]["first_pick"],
        q["by_split"][0]["first_pick"]
    );
    assert!(f["success"].is_number() && f["auc"].is_number());
    for key in ["success", "coverage", "auc", "proposals_scored", "outcomes"] {
        assert!(q[key].is_null(), "{key}: {}", q[key]);
    }
    assert!(q["by_shape"][0]["success"].is_null());
    assert_eq!(q["curve"].as_array().map(Vec::len), Some(0));
}

#[test]
fn bad_flags_are_clear_errors() {
    for (args, says) in [
        (&["--quality-threshold", "1.5"][..], "(0, 1]"),
        (&["--collision-threshold", "0"][..], "(0, 1]"),
        (&["--sampling-rounds", "0"][..], "must be ≥ 1"),
        (&["--reference", "nope"][..], "unknown method"),
        (&["--methods", "cascaded,bogus"][..], "unknown method"),
    ] {
        let mut all = vec!["eval", "--scenes", "1", "--out", "/nonexistent/clutch-eval"];
        all.extend_from_slice(args);
        let out = clutch(&all);
        assert!(!out.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(says), "{args:?}: {err}");
    }
}
