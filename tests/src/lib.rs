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
    Command::new(bin("executive", "clutch"))
        .args(args)
        .output()
        .expect("clutch runs")
}

/// Parses a command's standard output as JSON, with the output in the panic message.
pub fn json_of(output: &Output) -> serde_json::Value {
    let text = String::from_utf8_lossy(&output.stdout);
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}
