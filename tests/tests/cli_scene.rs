//! `clutch scene gen`, `clutch scene check` and `clutch render` end to end, including a
//! scene with a user's OBJ mesh.

use std::path::PathBuf;

use clutch_tests::clutch;

fn workdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("clutch-cli-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn ok(out: &std::process::Output) -> String {
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).to_string()
}

#[test]
fn generate_check_and_render_a_scene() {
    let dir = workdir("gen");
    let file = dir.join("scene.json");
    let f = file.to_str().unwrap();
    let generate = || {
        ok(&clutch(&[
            "scene",
            "gen",
            "--seed",
            "5",
            "--objects",
            "6",
            "--out",
            f,
        ]))
    };
    generate();
    let first = std::fs::read_to_string(&file).unwrap();
    generate();
    assert_eq!(
        first,
        std::fs::read_to_string(&file).unwrap(),
        "same seed, same file"
    );
    let listing = ok(&clutch(&["scene", "check", f]));
    assert!(listing.contains("valid, 6 objects"), "{listing}");
    let out = dir.join("render");
    let text = ok(&clutch(&[
        "render",
        f,
        "--out",
        out.to_str().unwrap(),
        "--corrupt-masks",
    ]));
    assert!(text.contains("6 of 6 objects visible"), "{text}");
    for name in [
        "depth.png",
        "depth.npy",
        "mask.png",
        "camera.json",
        "depth_color.png",
        "overlay.png",
    ] {
        let p = out.join(name);
        assert!(
            p.is_file() && std::fs::metadata(&p).unwrap().len() > 100,
            "{name}"
        );
    }
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("camera.json")).unwrap()).unwrap();
    assert_eq!(meta["width"], 640);
    assert_eq!(meta["labels"].as_array().unwrap().len(), 8);
    // The .npy header says float32 480×640.
    let npy = std::fs::read(out.join("depth.npy")).unwrap();
    assert!(String::from_utf8_lossy(&npy[..128]).contains("'shape': (480, 640)"));
    assert_eq!((npy.len() - 128) % 4, 0);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_scene_with_a_user_obj_renders_and_bad_files_name_the_field() {
    let dir = workdir("obj");
    // A 4 cm tetrahedron-topped box as a user mesh.
    std::fs::write(
        dir.join("wedge.obj"),
        "v -0.02 -0.02 0\nv 0.02 -0.02 0\nv 0.02 0.02 0\nv -0.02 0.02 0\nv 0 0 0.05\nf 1 3 2\nf 1 4 3\nf 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\n",
    )
    .unwrap();
    let scene = serde_json::json!({
        "version": 1,
        "table": {"center": [0.55, 0.0], "size": [0.6, 0.8], "top_height": 0.0},
        "objects": [
            {"id": 3, "mesh": {"obj": {"path": "wedge.obj", "scale": 1.5}},
             "pose": {"position": [0.55, 0.05, 0.0], "quaternion": [0, 0, 0, 1]}, "mass": 0.1, "friction": 0.7}
        ]
    });
    let file = dir.join("user.json");
    std::fs::write(&file, serde_json::to_string_pretty(&scene).unwrap()).unwrap();
    let f = file.to_str().unwrap();
    assert!(ok(&clutch(&["scene", "check", f])).contains("obj"));
    let text = ok(&clutch(&[
        "render",
        f,
        "--out",
        dir.join("r").to_str().unwrap(),
        "--no-noise",
    ]));
    assert!(text.contains("1 of 1 objects visible"), "{text}");
    // Broken variants.
    let mut bad = scene.clone();
    bad["objects"][0]["mesh"]["obj"]["path"] = "missing.obj".into();
    std::fs::write(&file, bad.to_string()).unwrap();
    let out = clutch(&["scene", "check", f]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("objects[0].mesh.obj.path") && !err.contains("panicked"),
        "{err}"
    );
    std::fs::write(&file, "{ not json").unwrap();
    let out = clutch(&["scene", "check", f]);
    assert_eq!(out.status.code(), Some(1));
    let out = clutch(&[
        "scene",
        "gen",
        "--objects",
        "0",
        "--out",
        dir.join("x.json").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(!dir.join("x.json").exists(), "no file on failure");
    std::fs::remove_dir_all(&dir).ok();
}
