//! `clutch kin fk` and `clutch kin ik` end to end, as a user runs them.

use clutch_tests::{clutch, json_of};

const READY: [&str; 7] = ["0", "-0.785", "0", "-2.356", "0", "1.571", "0.785"];

fn fk_args<'a>(q: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["kin", "fk"];
    args.extend_from_slice(q);
    args.push("--json");
    args
}

#[test]
fn fk_prints_franka_check_poses() {
    let out = clutch(&fk_args(&READY));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json_of(&out);
    let hand = &v["hand"]["position"];
    let tcp = &v["tcp"]["position"];
    for (got, want) in [
        (hand, [0.30702, 0.0, 0.59027]),
        (tcp, [0.30702, 0.0, 0.48527]),
    ] {
        for k in 0..3 {
            let g = got[k].as_f64().unwrap();
            assert!((g - want[k]).abs() < 1e-5, "{got} vs {want:?}");
        }
    }
    // The matrix is row-major: its last column is the position.
    let m = &v["grasp"]["matrix"];
    assert_eq!(m.as_array().unwrap().len(), 4);
    assert!((m[0][3].as_f64().unwrap() - 0.30702).abs() < 1e-5);
    assert_eq!(m[3][3].as_f64().unwrap(), 1.0);
    assert_eq!(v["grasp"]["quaternion"].as_array().unwrap().len(), 4);
}

#[test]
fn ik_round_trips_an_fk_pose() {
    let fk = json_of(&clutch(&fk_args(&[
        "0.3", "-0.2", "0.1", "-2.0", "0.2", "1.9", "0.4",
    ])));
    let p = &fk["grasp"]["position"];
    let q = &fk["grasp"]["quaternion"];
    let nums: Vec<String> = (0..3)
        .map(|k| p[k].to_string())
        .chain((0..4).map(|k| q[k].to_string()))
        .collect();
    let mut args = vec!["kin", "ik", "--pose"];
    args.extend(nums.iter().map(String::as_str));
    args.push("--json");
    let out = clutch(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json_of(&out);
    let sols = v["solutions"].as_array().unwrap();
    assert!(!sols.is_empty());
    let d0 = sols[0]["distance_to_seed"].as_f64().unwrap();
    for s in sols {
        assert!(s["position_error"].as_f64().unwrap() <= 1e-5);
        assert!(s["rotation_error"].as_f64().unwrap() <= 1e-4);
        assert!(s["distance_to_seed"].as_f64().unwrap() >= d0);
    }
}

/// Runs clutch, expects failure, and returns its error message.
fn expect_error(args: &[&str]) -> String {
    let out = clutch(args);
    assert!(!out.status.success(), "{args:?} succeeded");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!stderr.contains("panicked"), "{stderr}");
    if args.contains(&"--json") && out.status.code() == Some(1) {
        assert!(json_of(&out)["error"].is_string());
    }
    stderr
}

#[test]
fn bad_input_is_a_clear_error() {
    let pose = |vals: &[&str]| {
        let mut a = vec!["kin", "ik", "--json", "--pose"];
        a.extend_from_slice(vals);
        expect_error(&a)
    };
    assert!(pose(&["0.4", "nan", "0.3", "1", "0", "0", "0"]).contains("not finite"));
    assert!(pose(&["0.4", "0", "0.3", "2", "0", "0", "0"]).contains("norm"));
    assert!(pose(&["2.0", "0", "0.3", "1", "0", "0", "0"]).contains("unreachable"));
    assert!(pose(&["0.4", "0", "0.3", "1", "0"]).contains("expected 7 numbers"));
    let fk = |q: &[&str]| expect_error(&fk_args(q));
    assert!(fk(&["0", "0", "0", "-1", "0", "5", "0"]).contains("joint 6"));
    assert!(fk(&["0", "0", "0", "-1", "0", "1"]).contains("expected 7 joint values, got 6"));
    // A malformed URDF names the file and the element.
    let dir = std::env::temp_dir().join(format!("clutch-bad-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.urdf");
    std::fs::write(
        &bad,
        "<robot name=\"x\"><link name=\"panda_link0\"/></robot>",
    )
    .unwrap();
    let mut args = vec!["kin", "fk", "--urdf", bad.to_str().unwrap()];
    args.extend_from_slice(&READY);
    let err = expect_error(&args);
    assert!(
        err.contains("bad.urdf") && err.contains("joint panda_joint1"),
        "{err}"
    );
    let missing = dir.join("missing.urdf");
    let mut args = vec!["kin", "fk", "--urdf", missing.to_str().unwrap()];
    args.extend_from_slice(&READY);
    assert!(expect_error(&args).contains("missing.urdf"));
    std::fs::remove_dir_all(&dir).ok();
}
