//! `clutch plan` end to end: a seeded scene, a scene with a user OBJ, and bad requests.

use std::path::PathBuf;

use clutch_tests::{clutch, json_of};

fn workdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clutch-plan-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn the_chosen_grasp_on_a_seeded_scene_succeeds_in_physics() {
    let dir = workdir("seeded");
    let scene = dir.join("scene.json");
    let s = scene.to_str().unwrap();
    assert!(
        clutch(&["scene", "gen", "--seed", "12", "--objects", "8", "--out", s])
            .status
            .success()
    );
    // Object 7 is a blob, of a family held out of training.
    let out = clutch(&["plan", "--scene", s, "--target", "7", "--verify", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v = json_of(&out);
    assert_eq!(v["method"], "cascaded");
    assert_eq!(v["proposals"], 300);
    let chosen = &v["chosen"];
    assert!(chosen["score"].as_f64().unwrap() > 0.0);
    assert_eq!(chosen["pose"]["matrix"].as_array().unwrap().len(), 4);
    assert_eq!(v["verified"], "success", "{v}");
    // Ranked best first.
    let scores: Vec<f64> = v["grasps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| g["score"].as_f64().unwrap())
        .collect();
    assert!(scores.windows(2).all(|w| w[0] >= w[1]));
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
