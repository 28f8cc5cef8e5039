//! Helpers for clutch's cross-crate and cross-process tests: building and finding the
//! workspace's binaries, and running them.

use std::path::PathBuf;
use std::process::{Command, Output};
use std::sync::Mutex;

/// Path of the binary `name` of package `package`, built (or found up to date) in the same
/// profile as these tests. `cargo test` does not build other packages' binaries for this
/// crate, so the first call per binary runs `cargo build` for it.
pub fn bin(package: &str, name: &str) -> PathBuf {
    static BUILT: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test> → target/<profile>/<name>
    let profile_dir = exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("test executable lies in target/<profile>/deps");
    let path = profile_dir.join(format!("{name}{}", std::env::consts::EXE_SUFFIX));
    let mut built = BUILT.lock().unwrap_or_else(|e| e.into_inner());
    if !built.iter().any(|b| b == name) {
        let profile = profile_dir
            .file_name()
            .and_then(|p| p.to_str())
            .expect("profile folder name");
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.args(["build", "--quiet", "-p", package, "--bin", name]);
        cmd.current_dir(env!("CARGO_MANIFEST_DIR"));
        match profile {
            "debug" => {}
            "release" => {
                cmd.arg("--release");
            }
            other => {
                cmd.args(["--profile", other]);
            }
        }
        let status = cmd.status().expect("cargo runs");
        assert!(status.success(), "cargo build of {name} failed");
        built.push(name.to_string());
    }
    assert!(
        path.is_file(),
        "{} missing after cargo build",
        path.display()
    );
    path
}

/// Runs `clutch` with `args` and returns what it did.
pub fn clutch(args: &[&str]) -> Output {
    Command::new(bin("clutch", "clutch"))
        .args(args)
        .output()
        .expect("clutch runs")
}

/// Parses a command's standard output as JSON, with the output in the panic message.
pub fn json_of(output: &Output) -> serde_json::Value {
    let text = String::from_utf8_lossy(&output.stdout);
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

/// A rest-to-rest quintic move from `from` to `to` over `seconds`, as 1 kHz setpoints
/// numbered from 0 (the first equals `from`, the last `to`).
pub fn quintic(from: &[f64; 7], to: &[f64; 7], seconds: f64) -> Vec<hw::driver::JointCommand> {
    let n = (seconds * 1000.0).round() as usize;
    (0..=n)
        .map(|k| {
            let s = k as f64 / n as f64;
            let p = 10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5);
            let v = (30.0 * s.powi(2) - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / seconds;
            let a = (60.0 * s - 180.0 * s.powi(2) + 120.0 * s.powi(3)) / (seconds * seconds);
            let mut c = hw::driver::JointCommand {
                sequence: k as u64,
                q: [0.0; 7],
                dq: [0.0; 7],
                ddq: [0.0; 7],
            };
            for j in 0..7 {
                let d = to[j] - from[j];
                c.q[j] = from[j] + d * p;
                c.dq[j] = d * v;
                c.ddq[j] = d * a;
            }
            c
        })
        .collect()
}

/// A scene of one upright box (`size`, m) on the default table, centred at (`x`, `y`).
pub fn one_box_scene(size: [f64; 3], x: f64, y: f64) -> sim::Scene {
    let text = format!(
        r#"{{"version": 1,
            "table": {{"center": [0.55, 0.0], "size": [0.6, 0.8], "top_height": 0.0}},
            "objects": [{{"id": 7, "mesh": {{"box": {{"size": [{}, {}, {}]}}}},
                          "pose": {{"position": [{x}, {y}, 0.0], "quaternion": [0, 0, 0, 1]}},
                          "mass": 0.2, "friction": 0.8}}]}}"#,
        size[0], size[1], size[2]
    );
    sim::Scene::from_json(&text, std::path::Path::new("."), "one-box").expect("valid scene")
}

/// Writes `scene` as `scene.json` into a fresh folder `clutch-<name>-<pid>` of the temporary
/// directory; its path (pictures and other outputs can go beside it).
pub fn scene_file(name: &str, scene: &sim::Scene) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("clutch-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary folder");
    let path = dir.join("scene.json");
    std::fs::write(&path, serde_json::to_string(scene).expect("scene as JSON"))
        .expect("scene file written");
    path
}

/// [`scene_file`] of the 5 × 5 × 8 cm box at (0.5, 0) that the end-to-end tests pick.
pub fn one_box_file(name: &str) -> PathBuf {
    scene_file(name, &one_box_scene([0.05, 0.05, 0.08], 0.5, 0.0))
}
