//! The soak's settings, the faults its rounds take turns with, and what a round reports.

use clap::Args;
use serde::Serialize;

use super::watch::Resident;

#[derive(Debug, Args)]
pub struct SoakBenchArgs {
    /// How long to keep clearing (minutes); the round running then is finished.
    #[arg(long, default_value_t = 60.0)]
    pub(super) minutes: f64,
    /// Seed of the scenes and of the faults' times.
    #[arg(long, default_value_t = 0)]
    pub(super) seed: u64,
    /// Objects of each generated scene.
    #[arg(long, default_value_t = 3)]
    pub(super) objects: usize,
    /// Longest one order may take before it counts as hung and the soak stops (s).
    #[arg(long, default_value_t = 600.0)]
    pub(super) order_limit: f64,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
}

/// The faults the rounds take turns with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub(super) enum SoakFault {
    /// No fault: a plain clear.
    None,
    /// The link to the robot drops in a motion (the adapter's `link` fault).
    Link,
    /// A reflex, as on a collision (the adapter's `reflex` fault).
    Reflex,
    /// The adapter is killed with SIGKILL, then a new one started.
    Kill,
    /// The operator aborts the order.
    Abort,
    /// A camera frame that never comes (the adapter's `frame` fault).
    Frame,
}

pub(super) const FAULTS: [SoakFault; 6] = [
    SoakFault::None,
    SoakFault::Link,
    SoakFault::Reflex,
    SoakFault::Kill,
    SoakFault::Abort,
    SoakFault::Frame,
];

impl SoakFault {
    /// What the executive's progress says when the fault has hit it.
    pub(super) fn signature(self) -> Option<&'static str> {
        match self {
            Self::None => None,
            Self::Link => Some("the link failed"),
            Self::Reflex => Some("reflex"),
            Self::Kill => Some("no robot state"),
            Self::Abort => Some("aborted by the operator"),
            Self::Frame => Some("did not arrive"),
        }
    }

    /// The adapter's `--fault` name of a fault the adapter plays itself.
    pub(super) fn adapter_fault(self) -> Option<&'static str> {
        match self {
            Self::Link => Some("link"),
            Self::Reflex => Some("reflex"),
            Self::Frame => Some("frame"),
            Self::None | Self::Kill | Self::Abort => None,
        }
    }
}

/// One round: a scene cleared under one fault.
#[derive(Debug, Serialize)]
pub(super) struct Round {
    pub(super) scene_seed: u64,
    pub(super) fault: SoakFault,
    /// When the fault was due (s): from the adapter's start for the faults it plays, from
    /// the order's start for a kill or an abort.
    pub(super) fault_at_s: Option<f64>,
    /// The executive's progress event that showed the fault's effect (none: it did not
    /// hit, e.g. the order was over first).
    pub(super) fault_effect: Option<String>,
    /// How the clear order ended (its last progress event or the executive's status), or
    /// why it did not.
    pub(super) outcome: String,
    /// The order did not end within `--order-limit`, or the executive stopped answering:
    /// the soak stops at such a round.
    pub(super) hung: bool,
    /// Picks that ended (done, faulted or aborted) and those that took their object off
    /// the table.
    pub(super) picks: usize,
    pub(super) picked: usize,
    /// Transitions into the fault stage during the order.
    pub(super) faults_seen: usize,
    /// From the fault's effect to the executive at work again: its next stage of a pick
    /// after the effect, else the end of the successful look after the order (s).
    pub(super) recovered_s: Option<f64>,
    /// The look after the order: its answer.
    pub(super) look: String,
    pub(super) seconds: f64,
    /// `clutch serve`'s resident memory after the round.
    pub(super) serve_memory: Resident,
}

/// Resident memory of the processes (KiB).
#[derive(Debug, Serialize)]
pub(super) struct Memory {
    /// `clutch serve` after the first round (its models loaded and run) and after the last.
    pub(super) serve: [Resident; 2],
    /// The most of `clutch serve` after any round.
    pub(super) serve_max_kib: u64,
    /// The adapters of the first and the last round at their round's start and end.
    pub(super) adapter_first_round_kib: [u64; 2],
    pub(super) adapter_last_round_kib: [u64; 2],
}

pub(super) fn round_line(k: usize, r: &Round) -> String {
    format!(
        "round {k}: scene {}, fault {:?}{}{}: {} ({} of {} picks took their object); look: {}{} — {:.0} s",
        r.scene_seed,
        r.fault,
        r.fault_at_s
            .map_or(String::new(), |t| format!(" at {t:.1} s")),
        match (&r.fault_effect, r.fault) {
            (Some(e), _) => format!(" [{e}]"),
            (None, SoakFault::None) => String::new(),
            (None, _) => " [did not hit]".into(),
        },
        r.outcome,
        r.picked,
        r.picks,
        r.look,
        r.recovered_s.map_or(String::new(), |t| format!(
            ", at work again {t:.1} s after the fault"
        )),
        r.seconds
    )
}
