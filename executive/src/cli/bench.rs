//! `clutch bench hw`: the two-process control loop measured (`clutch bench clear` is in
//! `bench_clear`). It starts `clutch-hw`, streams
//! jerk-limited motions to it for the given time answering every robot state with the next
//! setpoint (Franka's pattern), optionally with the other cores kept busy, and reports the
//! round trip (state published → setpoint received by the adapter), the loop's period
//! jitter, missed 1 ms deadlines and lost messages.

use std::process::{Child, Command, Stdio};

use crate::adapter_process::AdapterProcess;
use crate::robot::command_of;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use clap::{Args, Subcommand, ValueEnum};
use hw::client::Client;
use hw::config::READY;
use hw::messages::{JointCommand, RobotState, errors};
use planner::motion::{JointTrajectory, MotionLimits};
use serde::Serialize;

use super::CliError;

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Round trip and jitter of the 1 kHz loop between two processes over iceoryx2.
    Hw(HwBenchArgs),
    /// Clutter clearing over the simulated robot: success rate over picks, planning time.
    Clear(super::bench_clear::ClearBenchArgs),
    /// One target's whole planning, stage by stage (medians).
    Plan(super::bench_plan::PlanBenchArgs),
}

/// Which driver the benchmarked adapter runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BenchDriver {
    /// The mock Franka driver.
    Mock,
    /// The simulated robot (physics every 4 cycles).
    Sim,
}

#[derive(Debug, Args)]
pub struct HwBenchArgs {
    /// How long to stream (s).
    #[arg(long, default_value_t = 60.0)]
    seconds: f64,
    /// The adapter's driver.
    #[arg(long, value_enum, default_value = "mock")]
    driver: BenchDriver,
    /// Keep this many other cores busy with a spinning process meanwhile.
    #[arg(long, default_value_t = 0)]
    busy: usize,
    /// Run both loops under SCHED_FIFO at this priority (the client one above).
    #[arg(long, value_name = "PRIORITY")]
    realtime: Option<i32>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

impl BenchCommand {
    /// True when the output is JSON.
    pub fn json(&self) -> bool {
        match self {
            BenchCommand::Hw(a) => a.json,
            BenchCommand::Clear(a) => a.json,
            BenchCommand::Plan(a) => a.json,
        }
    }
}

/// Percentiles of a sample (µs).
#[derive(Debug, Serialize)]
struct Spread {
    p50: f64,
    p99: f64,
    p999: f64,
    max: f64,
}

impl Spread {
    fn of(mut values: Vec<f64>) -> Spread {
        values.sort_by(f64::total_cmp);
        let at = |p: f64| {
            values
                .get(((values.len() as f64 - 1.0) * p).round() as usize)
                .copied()
                .unwrap_or(f64::NAN)
        };
        Spread {
            p50: at(0.5),
            p99: at(0.99),
            p999: at(0.999),
            max: values.last().copied().unwrap_or(f64::NAN),
        }
    }
}

#[derive(Debug, Serialize)]
struct HwBenchReport {
    seconds: f64,
    driver: String,
    busy_cores: usize,
    realtime: Option<i32>,
    cycles: u64,
    commands_sent: u64,
    commands_received: u64,
    states_lost: u64,
    /// Cycles whose setpoint missed its 1 ms cycle (extrapolated by the robot).
    missed_setpoint_deadlines: u64,
    /// Cycles the adapter itself started 1 ms or more late.
    loop_overruns: u64,
    round_trip_us: Spread,
    period_jitter_us: Spread,
    errors: Vec<&'static str>,
}

/// Spinning processes that keep `n` cores busy until dropped.
struct Busy(Vec<Child>);

impl Drop for Busy {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

fn busy(n: usize) -> Result<Busy, CliError> {
    let mut children = Vec::with_capacity(n);
    for _ in 0..n {
        children.push(
            Command::new("sh")
                .args(["-c", "while :; do :; done"])
                .stdout(Stdio::null())
                .spawn()
                .map_err(|e| format!("starting a busy process: {e}"))?,
        );
    }
    Ok(Busy(children))
}

/// Back-and-forth jerk-limited moves of every joint, at least `seconds` of 1 kHz setpoints,
/// ending at rest.
fn motions(seconds: f64) -> Result<Vec<JointCommand>, CliError> {
    let limits = MotionLimits::new(Default::default(), 0.1)?;
    let mut away = READY;
    for (j, q) in away.iter_mut().enumerate() {
        *q += if j % 2 == 0 { 0.4 } else { -0.3 };
    }
    let out = JointTrajectory::plan(&READY, &away, &limits)?;
    let back = JointTrajectory::plan(&away, &READY, &limits)?;
    let n = (seconds * 1000.0) as usize;
    let mut commands = Vec::with_capacity(n + 1);
    while commands.len() < n {
        for t in [&out, &back] {
            let cycles = (t.duration() * 1000.0).ceil() as usize;
            for k in 0..cycles {
                commands.push(command_of(&t.sample(k as f64 / 1000.0)));
            }
        }
    }
    // The last pair of moves ends at rest at the ready pose.
    commands.push(JointCommand {
        q: READY,
        dq: [0.0; 7],
        ddq: [0.0; 7],
        ..commands[0]
    });
    Ok(commands)
}

fn run_hw(args: &HwBenchArgs) -> Result<(), CliError> {
    if !(args.seconds.is_finite() && args.seconds >= 1.0) {
        return Err(format!("--seconds {}: at least 1", args.seconds).into());
    }
    let commands = motions(args.seconds)?;
    let mut adapter_args = vec![
        "--driver".to_string(),
        match args.driver {
            BenchDriver::Mock => "mock",
            BenchDriver::Sim => "sim",
        }
        .to_string(),
    ];
    if let Some(p) = args.realtime {
        hw::clock::make_realtime((p + 2).min(99))?;
        adapter_args.extend(["--realtime".to_string(), p.to_string()]);
    }
    let _adapter = AdapterProcess::start(&adapter_args, true)?;
    let client = Client::connect()?;
    client.wait_state(Duration::from_secs(30))?;
    let _busy = busy(args.busy)?;
    std::thread::sleep(Duration::from_millis(200));

    let stop = Arc::new(AtomicBool::new(false));
    let progress = {
        let stop = Arc::clone(&stop);
        let seconds = args.seconds;
        let quiet = args.json;
        std::thread::spawn(move || {
            let mut elapsed = 0;
            while !stop.load(Ordering::Relaxed) && !quiet {
                std::thread::sleep(Duration::from_secs(1));
                elapsed += 1;
                eprint!("\rstreaming {elapsed} / {seconds:.0} s");
            }
        })
    };
    let streamed = client.stream(&commands, |_| true);
    stop.store(true, Ordering::Relaxed);
    let _ = progress.join();
    if !args.json {
        eprintln!();
    }
    let report = streamed?;
    let states = &report.states;
    let (first, last) = (states[0], *states.last().expect("states"));
    let lost: u64 = states
        .windows(2)
        .map(|w| w[1].sequence.saturating_sub(w[0].sequence + 1))
        .sum();
    let round_trips: Vec<f64> = states
        .iter()
        .filter(|s| s.round_trip_ns > 0)
        .map(|s| s.round_trip_ns as f64 / 1000.0)
        .collect();
    let jitter: Vec<f64> = states
        .windows(2)
        .map(|w| (w[1].timestamp_ns as f64 - w[0].timestamp_ns as f64 - 1e6).abs() / 1000.0)
        .collect();
    let out = HwBenchReport {
        seconds: args.seconds,
        driver: format!("{:?}", args.driver).to_lowercase(),
        busy_cores: args.busy,
        realtime: args.realtime,
        cycles: last.sequence - first.sequence,
        commands_sent: report.sent,
        commands_received: last.received - first.received,
        states_lost: lost,
        missed_setpoint_deadlines: last.extrapolated - first.extrapolated,
        loop_overruns: last.overruns - first.overruns,
        round_trip_us: Spread::of(round_trips),
        period_jitter_us: Spread::of(jitter),
        errors: errors::names(states.iter().fold(0, |e, s: &RobotState| e | s.errors)),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        print_report(&out);
    }
    Ok(())
}

fn print_report(r: &HwBenchReport) {
    println!(
        "clutch-hw --driver {}: {:.0} s at 1 kHz, {} busy core(s), real-time {}",
        r.driver,
        r.seconds,
        r.busy_cores,
        r.realtime
            .map_or("off".to_string(), |p| format!("SCHED_FIFO {p}"))
    );
    println!(
        "  cycles {}  setpoints sent {}  received {}  states lost {}",
        r.cycles, r.commands_sent, r.commands_received, r.states_lost
    );
    println!(
        "  missed 1 ms deadlines: {} setpoints late (extrapolated), {} loop overruns",
        r.missed_setpoint_deadlines, r.loop_overruns
    );
    for (name, s) in [
        ("round trip state → setpoint", &r.round_trip_us),
        ("loop period jitter", &r.period_jitter_us),
    ] {
        println!(
            "  {name:<28} p50 {:>7.1} µs  p99 {:>7.1} µs  p99.9 {:>7.1} µs  max {:>7.1} µs",
            s.p50, s.p99, s.p999, s.max
        );
    }
    if !r.errors.is_empty() {
        println!("  robot errors: {}", r.errors.join(", "));
    }
}

/// Runs `clutch bench …`.
pub fn run(urdf: Option<&std::path::Path>, command: &BenchCommand) -> Result<(), CliError> {
    match command {
        BenchCommand::Hw(args) => run_hw(args),
        BenchCommand::Clear(args) => super::bench_clear::run_clear(urdf, args),
        BenchCommand::Plan(args) => super::bench_plan::run(urdf, args),
    }
}
