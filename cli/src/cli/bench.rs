//! `clutch bench hw`: the adapter's 1 kHz loop measured (`clutch bench clear` is in
//! `bench_clear`). It starts `clutch-hw` and hands it jerk-limited back-and-forth motions as
//! whole trajectories, one after the other, for the given time, optionally with the other
//! cores kept busy, and reports the loop's period jitter, missed 1 ms deadlines, setpoints
//! late or lost, and how often the loop's threads were preempted (the measured cause of a
//! late cycle).

use std::process::{Child, Command, Stdio};

use executive::adapter_process::AdapterProcess;
use executive::robot::point_of;
use std::time::{Duration, Instant};

use clap::{Args, Subcommand, ValueEnum};
use hw::client::Client;
use hw::config::READY;
use hw::messages::{MotionState, Refusal, RobotState, TrajectoryHeader, TrajectoryPoint, errors};
use kinematics::SafetyScale;
use planner::motion::{JointTrajectory, MotionLimits};
use serde::Serialize;

use super::common::CliError;

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Jitter and deadlines of the adapter's 1 kHz loop executing trajectories.
    Hw(HwBenchArgs),
    /// Clutter clearing over the simulated robot: success rate over picks, planning time.
    Clear(super::bench_clear::ClearBenchArgs),
    /// One target's whole planning, stage by stage (medians).
    Plan(super::bench_plan::PlanBenchArgs),
    /// Clearing scene after scene through `clutch serve` for minutes, a fault in each round:
    /// hangs, leaks and memory.
    Soak(super::bench_soak::SoakBenchArgs),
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
    /// How long to run motions (s).
    #[arg(long, default_value_t = 60.0)]
    seconds: f64,
    /// The adapter's driver.
    #[arg(long, value_enum, default_value = "mock")]
    driver: BenchDriver,
    /// Keep this many other cores busy with a spinning process meanwhile.
    #[arg(long, default_value_t = 0)]
    busy: usize,
    /// Run the adapter's loop under SCHED_FIFO at this priority.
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
            BenchCommand::Soak(a) => a.json,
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
    /// Trajectories sent and accepted.
    trajectories: u64,
    setpoints_sent: u64,
    setpoints_applied: u64,
    /// Setpoints of accepted trajectories that were never applied.
    setpoints_lost: u64,
    /// States the client missed (sequence gaps).
    states_lost: u64,
    /// Cycles in which the moving arm had no setpoint (extrapolated by the robot).
    setpoints_late: u64,
    /// Cycles the adapter itself started 1 ms or more late.
    loop_overruns: u64,
    period_jitter_us: Spread,
    /// How long the loop worked per cycle (µs): short work with late cycles says the lateness
    /// was in waking up, not in the loop.
    cycle_work_us: Spread,
    /// Times the adapter's threads were switched out against their will during the run
    /// (`nonvoluntary_ctxt_switches`): how often another task took their core.
    adapter_preemptions: u64,
    /// Time the hypervisor ran something else on this machine's virtual CPUs during the run
    /// (`steal` of `/proc/stat`, all CPUs together; 0 on bare metal) (ms).
    steal_ms: f64,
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

/// The back-and-forth jerk-limited moves of every joint the benchmark repeats, each from
/// rest to rest, with the scale they were planned under.
fn motions() -> Result<([Vec<TrajectoryPoint>; 2], SafetyScale), CliError> {
    let limits = MotionLimits::new(Default::default(), 0.1)?;
    let mut away = READY;
    for (j, q) in away.iter_mut().enumerate() {
        *q += if j % 2 == 0 { 0.4 } else { -0.3 };
    }
    let sampled = |from, to| -> Result<Vec<TrajectoryPoint>, CliError> {
        let t = JointTrajectory::plan(from, to, &limits)?;
        let cycles = (t.duration() * 1000.0).ceil() as usize;
        Ok((0..=cycles)
            .map(|k| point_of(&t.sample((k as f64 / 1000.0).min(t.duration()))))
            .collect())
    };
    Ok((
        [sampled(&READY, &away)?, sampled(&away, &READY)?],
        limits.scale,
    ))
}

/// The time stolen from this machine's CPUs by its hypervisor so far (ms), from the `cpu`
/// line of `/proc/stat` (in USER_HZ ticks of 10 ms); 0 where it is not reported.
fn steal_ms() -> f64 {
    std::fs::read_to_string("/proc/stat")
        .ok()
        .and_then(|stat| {
            let cpu = stat.lines().next()?.to_string();
            cpu.split_whitespace().nth(8)?.parse::<f64>().ok()
        })
        .map_or(0.0, |ticks| ticks * 10.0)
}

/// Times the threads of process `pid` were preempted so far.
fn preemptions(pid: u32) -> u64 {
    let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return 0;
    };
    tasks
        .flatten()
        .filter_map(|t| std::fs::read_to_string(t.path().join("status")).ok())
        .filter_map(|status| {
            status
                .lines()
                .find_map(|l| l.strip_prefix("nonvoluntary_ctxt_switches:"))
                .and_then(|v| v.trim().parse::<u64>().ok())
        })
        .sum()
}

fn run_hw(args: &HwBenchArgs) -> Result<(), CliError> {
    if !(args.seconds.is_finite() && args.seconds >= 1.0) {
        return Err(format!("--seconds {}: at least 1", args.seconds).into());
    }
    let (moves, scale) = motions()?;
    let mut adapter_args = vec![
        "--driver".to_string(),
        match args.driver {
            BenchDriver::Mock => "mock",
            BenchDriver::Sim => "sim",
        }
        .to_string(),
    ];
    if let Some(p) = args.realtime {
        adapter_args.extend(["--realtime".to_string(), p.to_string()]);
    }
    let adapter = AdapterProcess::start(&adapter_args, true)?;
    let client = Client::connect()?;
    client.wait_state(Duration::from_secs(30))?;
    let _busy = busy(args.busy)?;
    std::thread::sleep(Duration::from_millis(200));

    let preempted_before = preemptions(adapter.pid());
    let stolen_before = steal_ms();
    let mut states: Vec<RobotState> = Vec::with_capacity((args.seconds * 1100.0) as usize);
    let (mut trajectories, mut sent) = (0u64, 0u64);
    let started = Instant::now();
    let mut shown = 0;
    while started.elapsed().as_secs_f64() < args.seconds {
        let points = &moves[trajectories as usize % 2];
        let id = trajectories + 1;
        let header = TrajectoryHeader {
            id,
            start: points[0].q,
            velocity_scale: scale.velocity,
            acceleration_scale: scale.acceleration,
            jerk_scale: scale.jerk,
            position_margin: scale.position_margin,
        };
        let ack = client.execute(&header, points, Duration::from_secs(1), |s| states.push(s))?;
        if ack.refusal != Refusal::Accepted as u32 {
            return Err(format!("the adapter refused motion {id}: {}", ack.reason()).into());
        }
        trajectories += 1;
        sent += points.len() as u64;
        let mut end = None;
        while end.is_none() {
            client.wait_states(Duration::from_secs(1), |s| {
                if s.motion_id == id
                    && MotionState::from_wire(s.motion_state) != Some(MotionState::Running)
                {
                    end = Some(s);
                }
                states.push(s);
            })?;
            let elapsed = started.elapsed().as_secs();
            if !args.json && elapsed > shown {
                shown = elapsed;
                eprint!("\rrunning motions {elapsed} / {:.0} s", args.seconds);
            }
        }
        if end
            .is_some_and(|s| MotionState::from_wire(s.motion_state) != Some(MotionState::Finished))
        {
            break; // A fault: reported below.
        }
    }
    let adapter_preemptions = preemptions(adapter.pid()).saturating_sub(preempted_before);
    let steal_ms = steal_ms() - stolen_before;
    if !args.json {
        eprintln!();
    }
    let (Some(first), Some(last)) = (states.first().copied(), states.last().copied()) else {
        return Err("no robot state came back".into());
    };
    let lost: u64 = states
        .windows(2)
        .map(|w| w[1].sequence.saturating_sub(w[0].sequence + 1))
        .sum();
    let jitter: Vec<f64> = states
        .windows(2)
        .filter(|w| w[1].sequence == w[0].sequence + 1)
        .map(|w| (w[1].timestamp_ns as f64 - w[0].timestamp_ns as f64 - 1e6).abs() / 1000.0)
        .collect();
    let work: Vec<f64> = states.iter().map(|s| s.work_ns as f64 / 1000.0).collect();
    let applied = last.applied - first.applied;
    let out = HwBenchReport {
        seconds: args.seconds,
        driver: format!("{:?}", args.driver).to_lowercase(),
        busy_cores: args.busy,
        realtime: args.realtime,
        cycles: last.sequence - first.sequence,
        trajectories,
        setpoints_sent: sent,
        setpoints_applied: applied,
        setpoints_lost: sent.saturating_sub(applied),
        states_lost: lost,
        setpoints_late: last.extrapolated - first.extrapolated,
        loop_overruns: last.overruns - first.overruns,
        period_jitter_us: Spread::of(jitter),
        cycle_work_us: Spread::of(work),
        adapter_preemptions,
        steal_ms,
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
        "  cycles {}  trajectories {}  setpoints sent {}  applied {}  lost {}  states lost {}",
        r.cycles,
        r.trajectories,
        r.setpoints_sent,
        r.setpoints_applied,
        r.setpoints_lost,
        r.states_lost
    );
    println!(
        "  missed 1 ms deadlines: {} setpoints late (extrapolated), {} loop overruns",
        r.setpoints_late, r.loop_overruns
    );
    for (name, s) in [
        ("loop period jitter", &r.period_jitter_us),
        ("the loop's work per cycle", &r.cycle_work_us),
    ] {
        println!(
            "  {name:<26} p50 {:>7.1} µs  p99 {:>7.1} µs  p99.9 {:>7.1} µs  max {:>7.1} µs",
            s.p50, s.p99, s.p999, s.max
        );
    }
    println!(
        "  the adapter's threads were preempted {} times; the hypervisor took {:.0} ms of CPU",
        r.adapter_preemptions, r.steal_ms
    );
    if !r.errors.is_empty() {
        println!("  robot errors: {}", r.errors.join(", "));
    }
}

/// Runs `clutch bench …`.
pub fn run(setup: &super::common::Setup<'_>, command: &BenchCommand) -> Result<(), CliError> {
    match command {
        BenchCommand::Hw(args) => run_hw(args),
        BenchCommand::Clear(args) => super::bench_clear::run_clear(setup, args),
        BenchCommand::Plan(args) => super::bench_plan::run(setup, args),
        BenchCommand::Soak(args) => super::bench_soak::run_soak(setup, args),
    }
}
