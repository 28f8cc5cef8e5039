//! What the soak watches: the progress of an order (picks, the fault's effect, the
//! executive at work again), faults injected from outside, processes' memory and
//! iceoryx2's files.

use std::path::Path;
use std::time::Instant;

use executive::operator::client::Operator;
use executive::operator::messages::{OperatorAction, OperatorRequest, Progress};
use executive::pick::Stage;
use serde::Serialize;

use super::super::common::CliError;

/// iceoryx2's files: nodes, services, event sockets and shared memory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub(super) struct Resources {
    pub(super) nodes: usize,
    pub(super) services: usize,
    pub(super) events: usize,
    pub(super) shared_memory: usize,
}

/// The progress of one order, counted, and where the injected fault showed.
#[derive(Debug, Default)]
pub(super) struct Counts {
    pub(super) picks: usize,
    pub(super) picked: usize,
    pub(super) faults: usize,
    /// What the fault's effect says (`SoakFault::signature`).
    pub(super) signature: Option<&'static str>,
    /// When the effect arrived, and its event's text.
    pub(super) effect: Option<(Instant, String)>,
    /// When the next event into a stage of a pick arrived after the effect.
    pub(super) resumed: Option<Instant>,
}

impl Counts {
    pub(super) fn add(&mut self, p: &Progress) {
        let text = executive::operator::messages::read_text(&p.text);
        let to = Stage::from_index(p.to);
        match to {
            Some(Stage::Idle) => {
                if let Some((_, result)) = text.split_once(" ended: ") {
                    self.picks += 1;
                    self.picked += usize::from(result == "Picked");
                } else if text.contains("aborted") {
                    self.picks += 1;
                }
            }
            Some(Stage::Fault) => {
                self.picks += 1;
                self.faults += 1;
            }
            _ => {}
        }
        let working = !matches!(to, None | Some(Stage::Idle | Stage::Done | Stage::Fault));
        match (&self.effect, self.signature) {
            (None, Some(s)) if text.contains(s) => {
                self.effect = Some((Instant::now(), format!("{}: {text}", stage_name(to))));
            }
            (Some(_), _) if working && self.resumed.is_none() => {
                self.resumed = Some(Instant::now());
            }
            _ => {}
        }
    }
}

fn stage_name(s: Option<Stage>) -> String {
    s.map_or_else(|| "?".into(), |s| format!("→ {s:?}"))
}

/// A fault injected from outside at its time, by a thread of its own.
pub(super) struct Injector(std::thread::JoinHandle<Result<(), String>>);

impl Injector {
    /// SIGKILL to the adapter `pid` at `due`.
    pub(super) fn kill(pid: u32, due: Instant) -> Self {
        Self(std::thread::spawn(move || {
            std::thread::sleep(due.saturating_duration_since(Instant::now()));
            // SAFETY: signalling the adapter, our own child process (not yet reaped).
            unsafe { libc::kill(pid as i32, libc::SIGKILL) };
            Ok(())
        }))
    }

    /// The operator's abort at `due`, from a connection of its own.
    pub(super) fn abort(due: Instant) -> Self {
        Self(std::thread::spawn(move || {
            std::thread::sleep(due.saturating_duration_since(Instant::now()));
            let operator = Operator::connect()?;
            operator.ask(&OperatorRequest::new(OperatorAction::Abort, &[])?)?;
            Ok(())
        }))
    }

    pub(super) fn join(self) -> Result<(), CliError> {
        Ok(self.0.join().map_err(|_| "the fault injector panicked")??)
    }
}

/// Resident memory of a process (KiB; 0 when it is gone), as `/proc/PID/status` splits it:
/// its heap and stacks (anonymous), the files it maps (its binary, libraries), and the shared
/// memory it maps (iceoryx2's segments).
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub(super) struct Resident {
    pub(super) total_kib: u64,
    pub(super) anon_kib: u64,
    pub(super) file_kib: u64,
    pub(super) shmem_kib: u64,
}

/// Resident memory of process `pid` now.
pub(super) fn resident(pid: u32) -> Resident {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    let field = |name: &str| {
        status
            .lines()
            .find_map(|l| l.strip_prefix(name))
            .and_then(|v| v.split_whitespace().next()?.parse().ok())
            .unwrap_or(0)
    };
    Resident {
        total_kib: field("VmRSS:"),
        anon_kib: field("RssAnon:"),
        file_kib: field("RssFile:"),
        shmem_kib: field("RssShmem:"),
    }
}

/// clutch's iceoryx2 files now (those of its prefix): node records and services in
/// iceoryx2's folder, event sockets, shared memory.
pub(super) fn resources() -> Resources {
    let prefix = hw::service::file_prefix();
    let count = |dir: &Path, prefix: &str| {
        std::fs::read_dir(dir).map_or(0, |d| {
            d.flatten()
                .filter(|e| e.file_name().to_string_lossy().starts_with(prefix))
                .count()
        })
    };
    let root = &hw::service::root_folder();
    Resources {
        nodes: count(&root.join("nodes"), &prefix),
        services: count(&root.join("services"), &prefix),
        events: count(root, &prefix),
        shared_memory: count(Path::new("/dev/shm"), &prefix),
    }
}

impl Resources {
    pub(super) fn min(self, o: Self) -> Self {
        Self {
            nodes: self.nodes.min(o.nodes),
            services: self.services.min(o.services),
            events: self.events.min(o.events),
            shared_memory: self.shared_memory.min(o.shared_memory),
        }
    }

    pub(super) fn max(self, o: Self) -> Self {
        Self {
            nodes: self.nodes.max(o.nodes),
            services: self.services.max(o.services),
            events: self.events.max(o.events),
            shared_memory: self.shared_memory.max(o.shared_memory),
        }
    }
}
