//! `clutch plan` end to end: a seeded scene, a scene with a user OBJ, and bad requests.

use std::path::PathBuf;

use clutch_tests::{clutch, json_of};

fn workdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clutch-plan-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Every object of a seeded scene of eight planned and its chosen grasp tried in physics:
/// most of them hold. One object's verdict is not a test of the planner (the cascade's first
/// choice holds about 70 % of targets, `clutch eval`, and any one grasp can flip with the
/// physics: seed 13's blob held under physics version 4 and drops under 5); a broken cascade
/// or hand sinks the count. 7 of the 8 hold under physics version 5.
#[test]
fn the_chosen_grasps_on_a_seeded_scene_mostly_succeed_in_physics() {
    let dir = workdir("seeded");
    let scene = dir.join("scene.json");
    let s = scene.to_str().unwrap();
    assert!(
        clutch(&["scene", "gen", "--seed", "13", "--objects", "8", "--out", s])
            .status
            .success()
    );
    let mut verdicts = Vec::new();
    for target in 1..=8 {
        let t = target.to_string();
        let out = clutch(&["plan", "--scene", s, "--target", &t, "--verify", "--json"]);
        assert!(
            out.status.success(),
            "target {target}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v = json_of(&out);
        assert_eq!(v["method"], "cascaded");
        // 200 latents and 100 surface-normal proposals a round, 1 to 3 rounds.
        let proposals = v["proposals"].as_u64().unwrap();
        assert!([300, 600, 900].contains(&proposals), "{proposals}");
        let grasps = v["grasps"].as_array().unwrap();
        if !grasps.is_empty() {
            let chosen = &v["chosen"];
            assert!(chosen["score"].as_f64().unwrap() > 0.0);
            assert_eq!(chosen["pose"]["matrix"].as_array().unwrap().len(), 4);
        }
        // Ranked best first.
        let scores: Vec<f64> = grasps
            .iter()
            .map(|g| g["score"].as_f64().unwrap())
            .collect();
        assert!(scores.windows(2).all(|w| w[0] >= w[1]));
        verdicts.push(v["verified"].as_str().unwrap_or("none").to_string());
    }
    eprintln!("verdicts of the chosen grasps: {verdicts:?}");
    let held = verdicts.iter().filter(|v| *v == "success").count();
    assert!(held >= 5, "{held} of 8 chosen grasps held: {verdicts:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_user_obj_plans_the_same_and_bad_requests_fail() {
    let dir = workdir("obj");
    // A 5 × 5 × 7 cm box written as an OBJ by the user.
    let obj = "v -0.025 -0.025 0\nv 0.025 -0.025 0\nv 0.025 0.025 0\nv -0.025 0.025 0\n\
               v -0.025 -0.025 0.07\nv 0.025 -0.025 0.07\nv 0.025 0.025 0.07\nv -0.025 0.025 0.07\n\
               f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
    std::fs::write(dir.join("block.obj"), obj).unwrap();
    let scene = serde_json::json!({
        "version": 1,
        "table": {"center": [0.55, 0.0], "size": [0.6, 0.8], "top_height": 0.0},
        "objects": [
            {"id": 4, "mesh": {"obj": {"path": "block.obj", "scale": 1.0}},
             "pose": {"position": [0.55, 0.0, 0.0], "quaternion": [0, 0, 0, 1]}, "mass": 0.15, "friction": 0.8}
        ]
    });
    let file = dir.join("user.json");
    std::fs::write(&file, scene.to_string()).unwrap();
    let f = file.to_str().unwrap();
    let out = clutch(&["plan", "--scene", f, "--target", "4", "--verify", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json_of(&out);
    assert!(v["chosen"].is_object(), "{v}");
    let outcome = v["verified"].as_str().unwrap();
    assert!(
        ["success", "colliding", "blocked", "missed", "dropped"].contains(&outcome),
        "{v}"
    );
    // A target id that is not in the scene, an unknown method, a missing file.
    let out = clutch(&["plan", "--scene", f, "--target", "9", "--json"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        json_of(&out)["error"]
            .as_str()
            .unwrap()
            .contains("no object with that id")
    );
    let out = clutch(&[
        "plan", "--scene", f, "--target", "4", "--method", "magic", "--json",
    ]);
    assert!(
        json_of(&out)["error"]
            .as_str()
            .unwrap()
            .contains("unknown method")
    );
    let out = clutch(&[
        "plan",
        "--scene",
        "/nonexistent.json",
        "--target",
        "4",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    std::fs::remove_dir_all(&dir).ok();
}

/// A long box with a tall one close along its side: every grasp closes across the long box's
/// width, and each pick motion runs a finger into the wall. With no collision scorer
/// (`geometric-free`) the path check is the only judgement, and it names the wall — not the
/// far box — as the object in the way.
#[test]
fn a_target_walled_in_names_the_object_in_the_way() {
    let dir = workdir("walled");
    let boxed = |id: u32, size: [f64; 3], at: [f64; 2]| {
        serde_json::json!({"id": id, "mesh": {"box": {"size": size}},
            "pose": {"position": [at[0], at[1], 0.0], "quaternion": [0, 0, 0, 1]},
            "mass": 0.2, "friction": 0.8})
    };
    let scene = serde_json::json!({
        "version": 1,
        "table": {"center": [0.55, 0.0], "size": [0.6, 0.8], "top_height": 0.0},
        "objects": [
            boxed(1, [0.12, 0.05, 0.06], [0.5, 0.0]),
            boxed(2, [0.16, 0.04, 0.16], [0.5, 0.055]),
            boxed(3, [0.05, 0.05, 0.05], [0.45, -0.25]),
        ]
    });
    let file = dir.join("walled.json");
    std::fs::write(&file, scene.to_string()).unwrap();
    let f = file.to_str().unwrap();
    let out = clutch(&[
        "plan",
        "--scene",
        f,
        "--target",
        "1",
        "--method",
        "geometric-free",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json_of(&out);
    assert!(v["chosen"].is_null(), "{v}");
    let why = v["unchosen"].as_str().unwrap();
    assert!(why.contains("run the arm into the scene"), "{why}");
    assert!(why.contains("in the way: object 2 (α"), "{why}");
    assert!(!why.contains("object 3"), "{why}");
    std::fs::remove_dir_all(&dir).ok();
}
