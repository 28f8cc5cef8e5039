//! Running independent jobs (scenes) on every core, in index order, with progress.

use crate::LabError;

/// Runs `job(i)` for i in 0..count on every core and returns the results in index order;
/// `progress(done, count)` is called after each job. The first error stops the run.
pub fn map_indexed<T: Send>(
    count: usize,
    job: impl Fn(usize) -> Result<T, LabError> + Sync,
    mut progress: impl FnMut(usize, usize) + Send,
) -> Result<Vec<T>, LabError> {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(count.max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let done = std::sync::Mutex::new((0usize, &mut progress));
    let results: Vec<Result<Vec<(usize, T)>, String>> = std::thread::scope(|s| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if i >= count {
                            return Ok(mine);
                        }
                        mine.push((i, job(i).map_err(|e| format!("job {i}: {e}"))?));
                        let mut d = done.lock().unwrap_or_else(|e| e.into_inner());
                        d.0 += 1;
                        let n = d.0;
                        (d.1)(n, count);
                    }
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().unwrap_or_else(|_| Err("a worker panicked".into())))
            .collect()
    });
    let mut all = Vec::with_capacity(count);
    for r in results {
        all.extend(r?);
    }
    all.sort_by_key(|(i, _)| *i);
    Ok(all.into_iter().map(|(_, t)| t).collect())
}
