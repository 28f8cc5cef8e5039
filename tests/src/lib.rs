//! Helpers for clutch's cross-crate and cross-process tests: finding the workspace's
//! binaries and running them.

use std::path::PathBuf;
use std::process::{Command, Output};

/// Path of a binary of this workspace (`clutch`, `clutch-hw`) in the profile these tests were
/// built with. `cargo test --workspace` builds every binary before the tests run.
pub fn bin(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test> → target/<profile>/<name>
    let dir = exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("test executable lies in target/<profile>/deps");
    let path = dir.join(format!("{name}{}", std::env::consts::EXE_SUFFIX));
    assert!(
        path.is_file(),
        "{} not built: run the tests with `cargo test --workspace`",
        path.display()
    );
    path
}

/// Runs `clutch` with `args` and returns what it did.
pub fn clutch(args: &[&str]) -> Output {
    Command::new(bin("clutch"))
        .args(args)
        .output()
        .expect("clutch runs")
}

/// Parses a command's standard output as JSON, with the output in the panic message.
pub fn json_of(output: &Output) -> serde_json::Value {
    let text = String::from_utf8_lossy(&output.stdout);
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}
