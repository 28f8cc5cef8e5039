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

    /// How many objects were taken off the table: the picks' targets and the blockers
    /// picked out of their way.
    pub fn cleared(&self) -> usize {
        let removed = self
            .picks
            .iter()
            .flat_map(|p| &p.blockers)
            .filter(|(_, r)| *r == PickResult::Picked)
            .count();
        self.picked() + removed
    }

    /// Of the `objects` on the table at the start, how many left it without being picked
    /// (knocked off, or dropped on the way): neither cleared nor still seen at the end. None
    /// after a fault or an abort (nothing was looked at).
    pub fn knocked_off(&self, objects: usize) -> Option<usize> {
        self.left
            .map(|left| objects.saturating_sub(self.cleared() + left))
    }
}

/// Whether `label` found no grasp since the last object `picks` took off the table.
fn hopeless(picks: &[PickReport], label: u16) -> bool {
    picks
        .iter()
        .rev()
        .take_while(|p| p.result != PickResult::Picked)
        .any(|p| p.target == label && p.result == PickResult::NoGrasp)
}

/// How many picks of `label` ended with the object still on the table.
fn misses(picks: &[PickReport], label: u16) -> usize {
    picks
        .iter()
        .filter(|p| p.target == label && p.result == PickResult::Missed)
        .count()
}

/// The next object to pick of those `visible` (most visible first): the first of `order`
/// not yet picked or missed — each gets one pick of two attempts, as the paper counts them —
/// or, without an order, the visible object missed the fewest times, so that one object that
/// keeps slipping does not use up the picks; never one that is [`hopeless`].
fn next_target(picks: &[PickReport], visible: &[u16], order: &[u16]) -> Option<u16> {
    let open = |l: &u16| !hopeless(picks, *l);
    if order.is_empty() {
        visible
            .iter()
            .copied()
            .filter(open)
            .min_by_key(|l| misses(picks, *l))
    } else {
        order.iter().copied().find(|l| {
            visible.contains(l)
                && open(l)
                && !picks.iter().any(|p| {
                    p.target == *l && matches!(p.result, PickResult::Picked | PickResult::Missed)
                })
        })
    }
}

/// Clears the table in `order` (instance labels; empty: most visible first), at most
/// `max_picks` picks; `each` sees every pick as it ends (see [`next_target`]). An object that
/// has no grasp is not tried again until another has been picked (the scene it was planned in
/// has changed); one of `order` no longer seen is skipped.
pub fn clear(
    executive: &mut Executive,
    order: &[u16],
    max_picks: usize,
    mut each: impl FnMut(&PickReport),
) -> Result<ClearReport, RobotError> {
    let mut picks: Vec<PickReport> = Vec::new();
    while picks.len() < max_picks {
        let visible: Vec<u16> = Executive::visible(&executive.look()?)
            .iter()
            .map(|(l, _)| *l)
            .collect();
        let next = next_target(&picks, &visible, order);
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

#[cfg(test)]
mod tests {
    use super::*;

    fn pick(target: u16, result: PickResult) -> PickReport {
        PickReport {
            target,
            attempts: 1,
            score: 0.0,
            result,
            stage_seconds: Vec::new(),
            blockers: Vec::new(),
        }
    }

    #[test]
    fn objects_gone_without_a_pick_count_as_knocked_off() {
        let mut with_removal = pick(2, PickResult::Picked);
        with_removal.blockers.push((3, PickResult::Picked));
        let report = ClearReport {
            picks: vec![with_removal, pick(4, PickResult::Missed)],
            left: Some(1),
        };
        // Six objects: 2 and 3 cleared, one still seen, three gone without a pick.
        assert_eq!(report.cleared(), 2);
        assert_eq!(report.knocked_off(6), Some(3));
        assert_eq!(report.knocked_off(3), Some(0));
        let faulted = ClearReport {
            left: None,
            ..report
        };
        assert_eq!(faulted.knocked_off(6), None);
    }

    #[test]
    fn an_object_without_a_grasp_waits_until_another_is_picked() {
        let mut picks = vec![pick(2, PickResult::NoGrasp)];
        assert!(hopeless(&picks, 2));
        assert!(!hopeless(&picks, 3));
        picks.push(pick(3, PickResult::NoGrasp));
        assert!(hopeless(&picks, 2), "a failed pick changes nothing");
        picks.push(pick(4, PickResult::Picked));
        assert!(!hopeless(&picks, 2) && !hopeless(&picks, 3));
        picks.push(pick(2, PickResult::NoGrasp));
        assert!(hopeless(&picks, 2));
    }

    #[test]
    fn a_missed_object_waits_behind_the_others_and_in_order_is_not_tried_again() {
        let picks = vec![pick(2, PickResult::Missed)];
        // Most visible first, unless missed more often than another.
        assert_eq!(next_target(&[], &[2, 3], &[]), Some(2));
        assert_eq!(next_target(&picks, &[2, 3], &[]), Some(3));
        assert_eq!(
            next_target(&picks, &[2], &[]),
            Some(2),
            "alone, it is tried again"
        );
        // In order: 2 had its pick; 3 is next, and after it nothing.
        assert_eq!(next_target(&picks, &[2, 3], &[2, 3]), Some(3));
        let done = vec![pick(2, PickResult::Missed), pick(3, PickResult::Picked)];
        assert_eq!(next_target(&done, &[2], &[2, 3]), None);
    }
}
