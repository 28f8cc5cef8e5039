//! Clearing the table: observe, pick the next target — the operator's order, or else the most
//! visible object — and go on until nothing is left, the picks run out, or a pick ends in a
//! fault or an abort. Used by `clutch demo` and by the operator's `clutch clear`.

use crate::pick::{Executive, PickReport, PickResult};
use crate::robot::RobotError;

/// How a clear run ended.
#[derive(Debug, Clone)]
pub struct ClearReport {
    /// Every pick, in order.
    pub picks: Vec<PickReport>,
    /// Objects still seen on the table at the end (none after a fault or an abort).
    pub left: Option<usize>,
}

impl ClearReport {
    /// How many picks took their object off the table.
    pub fn picked(&self) -> usize {
        self.picks
            .iter()
            .filter(|p| p.result == PickResult::Picked)
            .count()
    }
}

/// Clears the table in `order` (instance labels; empty: most visible first), at most
/// `max_picks` picks; `each` sees every pick as it ends. An object that has no grasp is not
/// tried again; one of `order` no longer seen is skipped.
pub fn clear(
    executive: &mut Executive,
    order: &[u16],
    max_picks: usize,
    mut each: impl FnMut(&PickReport),
) -> Result<ClearReport, RobotError> {
    let mut picks: Vec<PickReport> = Vec::new();
    let hopeless = |picks: &[PickReport], label: u16| {
        picks
            .iter()
            .any(|p| p.target == label && p.result == PickResult::NoGrasp)
    };
    while picks.len() < max_picks {
        let visible = Executive::visible(&executive.look()?);
        let next = if order.is_empty() {
            visible
                .iter()
                .map(|(l, _)| *l)
                .find(|l| !hopeless(&picks, *l))
        } else {
            order.iter().copied().find(|l| {
                visible.iter().any(|(v, _)| v == l)
                    && !hopeless(&picks, *l)
                    && !picks
                        .iter()
                        .any(|p| p.target == *l && p.result == PickResult::Picked)
            })
        };
        let Some(label) = next else { break };
        let report = executive.pick(label);
        each(&report);
        let stop = matches!(report.result, PickResult::Fault(_) | PickResult::Aborted);
        picks.push(report);
        if stop {
            return Ok(ClearReport { picks, left: None });
        }
    }
    let left = Executive::visible(&executive.look()?).len();
    Ok(ClearReport {
        picks,
        left: Some(left),
    })
}
