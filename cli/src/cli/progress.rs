//! A progress bar on standard error for long jobs (indicatif; drawn on a terminal only).

use indicatif::{ProgressBar, ProgressStyle};

/// `label [#####.....] done/total (elapsed)`, created at the first update (when the total is
/// known).
pub struct Progress {
    label: &'static str,
    bar: Option<ProgressBar>,
}

impl Progress {
    /// A bar titled `label`.
    pub fn new(label: &'static str) -> Self {
        Self { label, bar: None }
    }

    /// Shows `done` of `total`; the bar stays on screen once done.
    pub fn update(&mut self, done: usize, total: usize) {
        let label = self.label;
        let bar = self.bar.get_or_insert_with(|| {
            let style = ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} ({elapsed})")
                .map(|s| s.progress_chars("#>."))
                .unwrap_or_else(|_| ProgressStyle::default_bar());
            ProgressBar::new(total as u64)
                .with_style(style)
                .with_message(label)
        });
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        if done >= total {
            bar.finish();
        }
    }
}
