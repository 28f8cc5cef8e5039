//! A one-line progress bar on standard error for long jobs.

use std::io::Write;
use std::time::{Duration, Instant};

/// Redraws `label [#####.....] done/total` at most ten times a second.
pub struct Progress {
    label: String,
    last: Option<Instant>,
    started: Instant,
}

impl Progress {
    /// A bar titled `label`.
    pub fn new(label: &str) -> Self {
        Self {
            label: label.to_string(),
            last: None,
            started: Instant::now(),
        }
    }

    /// Shows `done` of `total`.
    pub fn update(&mut self, done: usize, total: usize) {
        let now = Instant::now();
        if done < total
            && self
                .last
                .is_some_and(|t| now - t < Duration::from_millis(100))
        {
            return;
        }
        self.last = Some(now);
        let width = 30;
        let filled = (done * width)
            .checked_div(total)
            .unwrap_or(width)
            .min(width);
        let mut err = std::io::stderr().lock();
        let _ = write!(
            err,
            "\r{} [{}{}] {done}/{total} ({:.0} s)",
            self.label,
            "#".repeat(filled),
            ".".repeat(width - filled),
            self.started.elapsed().as_secs_f64()
        );
        if done >= total {
            let _ = writeln!(err);
        }
        let _ = err.flush();
    }
}
