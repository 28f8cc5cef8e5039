//! `clutch-hw` as a child process of `clutch` (the demo and the benchmarks start one): found
//! next to the `clutch` executable, ended with SIGTERM when dropped or when `clutch` dies.

use std::os::unix::process::CommandExt;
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
    /// The process id.
    pub fn pid(&self) -> u32 {
        self.0.id()
    }

    /// Starts `clutch-hw` with `args`; its stderr is kept unless `quiet`. Refused while
    /// another adapter runs: the executive would drive that one instead.
    pub fn start(args: &[String], quiet: bool) -> Result<Self, Box<dyn std::error::Error>> {
        if hw::client::Client::adapter_running()? {
            return Err(
                "a clutch-hw is already running (another demo or serve?): stop it, \
                        or order that one with `clutch serve --connect`"
                    .into(),
            );
        }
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
        // SAFETY: prctl is async-signal-safe; it only asks the kernel to send SIGTERM to
        // the child when this process ends, so that no adapter outlives a killed `clutch`.
        unsafe {
            command.pre_exec(|| {
                if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) == 0 {
                    Ok(())
                } else {
                    Err(std::io::Error::last_os_error())
                }
            });
        }
        Ok(Self(command.spawn()?))
    }
}
