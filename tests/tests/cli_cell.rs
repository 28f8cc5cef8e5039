//! Cell files at the commands: a malformed one stops `clutch` and `clutch-hw` before anything
//! moves, with the file, the key and why; `clutch kin fk` reports the camera where the
//! cell mounts it.

use clutch_tests::{bin, clutch, json_of};
use std::process::Command;

const MOVED: &str = include_str!("../../cells/moved.toml");

/// `cells/moved.toml` with `from` replaced by `to`, written to a temporary file.
fn cell_with(name: &str, from: &str, to: &str) -> std::path::PathBuf {
    assert!(MOVED.contains(from), "{from}");
    let path = std::env::temp_dir().join(format!("clutch-cell-{name}-{}.toml", std::process::id()));
    std::fs::write(&path, MOVED.replacen(from, to, 1)).unwrap();
    path
}

#[test]
fn a_malformed_cell_names_the_key_and_nothing_starts() {
    for (name, from, to, said) in [
        (
            "type",
            "fx = 502.0",
            "fx = \"wide\"",
            "camera.fx: invalid type: string \"wide\", expected f64 (line ",
        ),
        (
            "unknown",
            "yaw = 0.6",
            "yaw = 0.6\nheight = 0.3",
            "drop.height: unknown field `height`",
        ),
        (
            "range",
            "jerk_scale = 0.1",
            "jerk_scale = 2.0",
            "robot.jerk_scale: 2 must lie in (0, 1]",
        ),
        (
            "over",
            "position = [0.35, -0.40, 0.40]",
            "position = [0.5, 0.1, 0.40]",
            "drop.position: [0.5, 0.1] lies over the table",
        ),
    ] {
        let path = cell_with(name, from, to);
        let file = path.to_str().unwrap();
        let out = clutch(&["--cell", file, "demo"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success());
        assert!(
            stderr.contains(&format!("cell file {file}: {said}")),
            "{name}: {stderr}"
        );
        assert!(!stderr.contains("simulated robot ready"), "{stderr}");
        let hw = Command::new(bin("hw", "clutch-hw"))
            .args(["--driver", "sim", "--cell", file])
            .output()
            .unwrap();
        let hw_err = String::from_utf8_lossy(&hw.stderr);
        assert!(!hw.status.success());
        assert!(hw_err.contains(said), "{name}: {hw_err}");
        std::fs::remove_file(&path).unwrap();
    }
}

#[test]
fn the_camera_is_where_the_cell_mounts_it() {
    let fk = |cell: Option<&str>| {
        let mut args = Vec::new();
        if let Some(c) = cell {
            args.extend(["--cell", c]);
        }
        args.extend([
            "kin", "fk", "0", "-0.785", "0", "-2.356", "0", "1.571", "0.785", "--json",
        ]);
        json_of(&clutch(&args))
    };
    let moved = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../cells/moved.toml");
    let (a, b) = (fk(None), fk(Some(moved.to_str().unwrap())));
    assert_eq!(a["hand"], b["hand"]);
    let distance: f64 = (0..3)
        .map(|i| {
            let d = a["camera"]["position"][i].as_f64().unwrap()
                - b["camera"]["position"][i].as_f64().unwrap();
            d * d
        })
        .sum::<f64>()
        .sqrt();
    // The mounts' translations differ by (−0.02, 0.005, 0.01) m in the hand frame.
    assert!(
        (distance - (0.02f64.powi(2) + 0.005f64.powi(2) + 0.01f64.powi(2)).sqrt()).abs() < 1e-6,
        "{distance}"
    );
}
