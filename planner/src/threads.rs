//! Work split over scoped threads: one part per thread, the results in the parts' order, a
//! panicking thread reported as a typed error.

use crate::error::{PlannerError, Result};

/// Runs `work(k, part)` for each of `parts` on its own thread (the last on the calling one);
/// the results in order, or the first error. `what` names the work in the error of a thread
/// that panicked.
pub(crate) fn each_on_a_thread<P: Send, T: Send>(
    parts: Vec<P>,
    what: &str,
    work: impl Fn(usize, P) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let work = &work;
    std::thread::scope(|scope| {
        let mut parts: Vec<(usize, P)> = parts.into_iter().enumerate().collect();
        let last = parts.pop();
        let handles: Vec<_> = parts
            .into_iter()
            .map(|(k, p)| scope.spawn(move || work(k, p)))
            .collect();
        let here = last.map(|(k, p)| work(k, p));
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn results_come_back_in_order_and_errors_are_reported() {
        let squares = each_on_a_thread(vec![1, 2, 3, 4], "squares", |k, x| Ok((k, x * x))).unwrap();
        assert_eq!(squares, vec![(0, 1), (1, 4), (2, 9), (3, 16)]);
        let failed = each_on_a_thread(vec![1, 2], "odd", |_, x: i32| {
            if x == 2 {
                Err(PlannerError::InvalidInput {
                    what: "x".into(),
                    reason: "two".into(),
                })
            } else {
                Ok(x)
            }
        });
        assert!(matches!(failed, Err(PlannerError::InvalidInput { .. })));
        let panicked = each_on_a_thread(vec![1, 2], "panics", |k, x: i32| {
            if k == 0 {
                panic!("on purpose");
            }
            Ok(x)
        });
        assert!(matches!(panicked, Err(PlannerError::Model { .. })));
    }
}
