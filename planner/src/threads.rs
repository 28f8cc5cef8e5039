//! Work split over scoped threads: a slice cut into contiguous shares, one thread per share,
//! the results in the shares' order, a panicking thread reported as a typed error; and the
//! order that deals items out to the shares in turn.

use crate::error::{PlannerError, Result};

/// The cores this process may use.
pub(crate) fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// `work(offset, share)` for `items` cut into at most `parts` contiguous shares of at least
/// `min` items (one share when there are fewer), each on its own thread, the last on the
/// calling one; `offset` is the share's first index in `items`. The results in order, or the
/// first error; `what` names the work in the error of a thread that panicked.
pub(crate) fn in_shares<I: Sync, T: Send>(
    items: &[I],
    parts: usize,
    min: usize,
    what: &str,
    work: impl Fn(usize, &[I]) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let share = items.len().div_ceil(parts.max(1)).max(min).max(1);
    let work = &work;
    std::thread::scope(|scope| {
        let mut shares: Vec<(usize, &[I])> = items
            .chunks(share)
            .enumerate()
            .map(|(k, s)| (k * share, s))
            .collect();
        let last = shares.pop();
        let handles: Vec<_> = shares
            .into_iter()
            .map(|(offset, s)| scope.spawn(move || work(offset, s)))
            .collect();
        let here = last.map(|(offset, s)| work(offset, s));
        let mut out = Vec::with_capacity(handles.len() + 1);
        for h in handles {
            out.push(h.join().unwrap_or_else(|_| {
                Err(PlannerError::Model {
                    path: what.into(),
                    reason: format!("a thread of {what} panicked"),
                })
            })?);
        }
        if let Some(r) = here {
            out.push(r?);
        }
        Ok(out)
    })
}

/// The indices `0..n` dealt out to `parts` hands in turn and laid hand after hand (index i
/// in hand i mod `parts`): cut into `parts` contiguous shares, each share holds every
/// `parts`-th item, so items that come in runs of one kind spread evenly over the shares.
pub(crate) fn dealt(n: usize, parts: usize) -> Vec<usize> {
    let parts = parts.clamp(1, n.max(1));
    (0..parts).flat_map(|r| (r..n).step_by(parts)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dealing_lays_each_hand_after_the_last() {
        assert_eq!(dealt(7, 2), vec![0, 2, 4, 6, 1, 3, 5]);
        assert_eq!(dealt(3, 5), vec![0, 1, 2]);
        assert_eq!(dealt(4, 1), vec![0, 1, 2, 3]);
        assert!(dealt(0, 2).is_empty());
    }

    #[test]
    fn shares_come_back_in_order_and_errors_are_reported() {
        let items: Vec<i32> = (1..=10).collect();
        let sums = in_shares(&items, 3, 1, "sums", |offset, s| {
            Ok((offset, s.iter().sum::<i32>()))
        })
        .unwrap();
        assert_eq!(sums, vec![(0, 10), (4, 26), (8, 19)]);
        let whole = in_shares(&items, 3, 8, "sums", |offset, s| Ok((offset, s.len()))).unwrap();
        assert_eq!(whole, vec![(0, 8), (8, 2)]);
        assert!(
            in_shares(&items[..0], 2, 1, "none", |_, s| Ok(s.len()))
                .unwrap()
                .is_empty()
        );
        let failed = in_shares(&items, 2, 1, "odd", |offset, _| {
            if offset > 0 {
                Err(PlannerError::InvalidInput {
                    what: "x".into(),
                    reason: "second".into(),
                })
            } else {
                Ok(offset)
            }
        });
        assert!(matches!(failed, Err(PlannerError::InvalidInput { .. })));
        let panicked = in_shares(&items, 2, 1, "panics", |offset, _| {
            if offset == 0 {
                panic!("on purpose");
            }
            Ok(offset)
        });
        assert!(matches!(panicked, Err(PlannerError::Model { .. })));
    }
}
