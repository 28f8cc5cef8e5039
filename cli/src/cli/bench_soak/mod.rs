//! `clutch bench soak`: clearing generated scenes one after another through `clutch serve`
//! over iceoryx2 for the given minutes, each round with a fault injected at a random time —
//! a lost link, a reflex, the adapter killed (SIGKILL) and restarted, an operator abort, a
//! camera frame that never comes, or none — and then a look to show the executive recovered.
//! It reports every round's outcome, the picks, how each fault ended and the time to recover,
//! the resident memory of `clutch serve` and of the adapters, and iceoryx2's files before
//! and after, so that a hang, a leak or growing memory shows.

mod processes;
mod rounds;
mod watch;

use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::common::{CliError, Setup};
use processes::Soak;
pub use rounds::SoakBenchArgs;
use rounds::{Memory, Round, SoakFault};
use watch::{Resources, resources};

#[derive(Debug, Serialize)]
struct SoakReport {
    /// How long it ran (the last round finished past `--minutes`).
    minutes: f64,
    rounds: Vec<Round>,
    picks: usize,
    picked: usize,
    faults_injected: usize,
    /// Injected faults whose effect the executive's progress showed.
    faults_hit: usize,
    /// Faults that hit, whose order then ended with an outcome and after which the
    /// executive worked again.
    faults_survived: usize,
    hangs: usize,
    recovered_s_median: f64,
    recovered_s_max: f64,
    memory: Memory,
    /// Before anything started and after everything stopped.
    resources_before: Resources,
    resources_after: Resources,
    /// Fewest and most at the start of a round (serve and one adapter running).
    resources_during: [Resources; 2],
}

/// Runs `clutch bench soak`.
pub fn run_soak(setup: &Setup<'_>, args: &SoakBenchArgs) -> Result<(), CliError> {
    if !(args.minutes > 0.0 && args.order_limit > 0.0) || args.objects == 0 {
        return Err("--minutes, --order-limit and --objects must be positive".into());
    }
    let dir = std::env::temp_dir().join(format!("clutch-soak-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let cell_file = dir.join("soak.cell.toml");
    setup
        .cell
        .save(&cell_file, "the cell of clutch bench soak")?;
    let resources_before = resources();
    let mut soak = Soak {
        args,
        dir: dir.clone(),
        cell_file,
        table: setup.cell.table().unwrap_or_default(),
        adapter: None,
        serve: None,
        rng: ChaCha8Rng::seed_from_u64(args.seed),
    };
    let started = Instant::now();
    let result = soak.rounds();
    soak.adapter = None;
    soak.serve = None;
    let resources_after = resources();
    let (rounds, memory, during) = result?;
    let mut recovered: Vec<f64> = rounds.iter().filter_map(|r| r.recovered_s).collect();
    recovered.sort_by(f64::total_cmp);
    let injected: Vec<&Round> = rounds
        .iter()
        .filter(|r| r.fault != SoakFault::None)
        .collect();
    let report = SoakReport {
        minutes: started.elapsed().as_secs_f64() / 60.0,
        picks: rounds.iter().map(|r| r.picks).sum(),
        picked: rounds.iter().map(|r| r.picked).sum(),
        faults_injected: injected.len(),
        faults_hit: injected.iter().filter(|r| r.fault_effect.is_some()).count(),
        faults_survived: injected
            .iter()
            .filter(|r| r.fault_effect.is_some() && r.recovered_s.is_some() && !r.hung)
            .count(),
        hangs: rounds.iter().filter(|r| r.hung).count(),
        recovered_s_median: recovered.get(recovered.len() / 2).copied().unwrap_or(0.0),
        recovered_s_max: recovered.last().copied().unwrap_or(0.0),
        memory,
        resources_before,
        resources_after,
        resources_during: during,
        rounds,
    };
    let _ = std::fs::remove_dir_all(&dir);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(&report);
    }
    Ok(())
}

fn print_report(r: &SoakReport) {
    let m = &r.memory;
    println!(
        "{} rounds in {:.0} min: {} picks, {} took their object; {} faults injected, {} hit, {} survived (the order ended, the executive worked again), {} hangs; back at work {:.1} s after a fault (median), {:.1} s at most",
        r.rounds.len(),
        r.minutes,
        r.picks,
        r.picked,
        r.faults_injected,
        r.faults_hit,
        r.faults_survived,
        r.hangs,
        r.recovered_s_median,
        r.recovered_s_max
    );
    println!(
        "memory (KiB): clutch serve {} after the first round → {} after the last ({} at most; heap {} → {}, shared memory {} → {}); adapter of the first round {} → {}, of the last {} → {}",
        m.serve[0].total_kib,
        m.serve[1].total_kib,
        m.serve_max_kib,
        m.serve[0].anon_kib,
        m.serve[1].anon_kib,
        m.serve[0].shmem_kib,
        m.serve[1].shmem_kib,
        m.adapter_first_round_kib[0],
        m.adapter_first_round_kib[1],
        m.adapter_last_round_kib[0],
        m.adapter_last_round_kib[1]
    );
    let show = |x: &Resources| {
        format!(
            "{} nodes, {} services, {} event sockets, {} shared memory",
            x.nodes, x.services, x.events, x.shared_memory
        )
    };
    println!(
        "iceoryx2 files: before {}; after {}; at each round's start between {} and {}",
        show(&r.resources_before),
        show(&r.resources_after),
        show(&r.resources_during[0]),
        show(&r.resources_during[1])
    );
}
