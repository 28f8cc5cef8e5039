//! `clutch-hw` as a child process of `clutch` (the demo and the benchmarks start one): found
//! next to the `clutch` executable, ended with SIGTERM when dropped.

use std::process::{Child, Command, Stdio};

/// A running `clutch-hw`; terminated and reaped on drop.
pub struct AdapterProcess(Child);

impl Drop for AdapterProcess {
    fn drop(&mut self) {
        // SAFETY: signalling our own child process.
        unsafe { libc::kill(self.0.id() as i32, libc::SIGTERM) };
        let _ = self.0.wait();
    }
}

impl AdapterProcess {
    /// Starts `clutch-hw` with `args`; its stderr is kept unless `quiet`.
    pub fn start(args: &[String], quiet: bool) -> Result<Self, Box<dyn std::error::Error>> {
        let exe = std::env::current_exe()?;
        let path = exe.with_file_name(format!("clutch-hw{}", std::env::consts::EXE_SUFFIX));
        if !path.is_file() {
            return Err(format!(
                "{} not found: build it with `cargo build --release -p hw`",
                path.display()
            )
            .into());
        }
        let mut command = Command::new(path);
        command.args(args).stdout(Stdio::null());
        if quiet {
            command.stderr(Stdio::null());
        }
        Ok(Self(command.spawn()?))
    }
}
