//! The adapter's 1 kHz loop, Franka's control-loop pattern across two processes: at each
//! deadline it publishes the robot state and notifies the executive; it waits (up to a
//! window) for the command answering that state, applies it in the driver, and answers
//! adapter and gripper requests. The watchdog stops a motion whose commands
//! stop arriving. Runs in `clutch-hw`.

mod ports;
mod queue;
mod timer;

use std::time::Duration;

use iceoryx2::active_request::ActiveRequest;
use iceoryx2::port::listener::ListenerWaitError;
use iceoryx2::prelude::*;

use crate::clock::{make_realtime, now_ns, sleep_until, tighten_timer_slack};
use crate::driver::Driver;
use crate::error::{HwError, ipc};
use crate::messages::{
    AdapterAction, AdapterRequest, AdapterResponse, GripperRequest, GripperResponse, RobotMode,
    RobotState, errors,
};
use crate::service::quiet_iceoryx2;
use ports::AdapterPorts;
use queue::CommandQueue;
use timer::WindowTimer;

/// Settings of the adapter loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdapterConfig {
    /// Cycles without a command while moving before the watchdog stops the arm (below
    /// Franka's 20 lost packets, so clutch stops first and says why).
    pub watchdog_cycles: u32,
    /// How long after publishing a state the loop waits for the command answering it (µs).
    pub command_window_us: u32,
    /// Stop after this many cycles (tests and benchmarks); run until terminated if `None`.
    pub max_cycles: Option<u64>,
    /// Run the loop's thread under SCHED_FIFO at this priority (the driver's own threads,
    /// started before, keep theirs).
    pub realtime_priority: Option<i32>,
}

impl Default for AdapterConfig {
    fn default() -> Self {
        Self {
            watchdog_cycles: 10,
            command_window_us: 500,
            max_cycles: None,
            realtime_priority: None,
        }
    }
}

/// What the loop did, reported when it ends.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AdapterReport {
    /// Cycles run.
    pub cycles: u64,
    /// Cycles that started a whole period or more after their deadline.
    pub overruns: u64,
    /// Stale resources of dead nodes removed at start.
    pub stale_nodes_removed: u64,
}

/// The 1 kHz period (ns).
const PERIOD_NS: u64 = 1_000_000;

type GripperCall = ActiveRequest<ipc::Service, GripperRequest, (), GripperResponse, ()>;

/// The loop's bookkeeping beyond the driver's own state.
#[derive(Default)]
struct Counters {
    sequence: u64,
    received: u64,
    round_trip_ns: u64,
    extrapolated: u64,
    overruns: u64,
    /// Faults raised by the adapter itself (watchdog), until recovered.
    faults: u64,
    silent: u32,
}

impl Counters {
    /// The driver's state with the adapter's fields filled in.
    fn stamp(&mut self, mut state: RobotState) -> RobotState {
        self.sequence += 1;
        state.sequence = self.sequence;
        state.timestamp_ns = now_ns();
        state.errors |= self.faults;
        if self.faults != 0 {
            state.mode = RobotMode::Reflex as u32;
        }
        state.received = self.received;
        state.round_trip_ns = self.round_trip_ns;
        state.extrapolated = self.extrapolated;
        state.overruns = self.overruns;
        state
    }
}

/// Runs the adapter around `driver` until terminated (SIGINT/SIGTERM) or `max_cycles`;
/// `ready` is called once the contract's services are open, before the first cycle.
pub fn run<D: Driver>(
    mut driver: D,
    config: &AdapterConfig,
    ready: impl FnOnce(),
) -> Result<AdapterReport, HwError> {
    quiet_iceoryx2();
    let node = NodeBuilder::new()
        .create::<ipc::Service>()
        .map_err(ipc("create node"))?;
    let cleaned = node.try_cleanup_dead_nodes();
    if crate::service::adapter_running(&node)? {
        return Err(HwError::AdapterRunning);
    }
    tighten_timer_slack();
    if let Some(priority) = config.realtime_priority {
        make_realtime(priority)?;
    }
    let ports = AdapterPorts::open(&node)?;
    let timer = WindowTimer::start(config.realtime_priority.map(|p| (p + 1).min(99)))?;
    ready();
    let mut report = AdapterReport {
        stale_nodes_removed: cleaned.cleanups,
        ..AdapterReport::default()
    };
    let mut queue = CommandQueue::default();
    let mut counters = Counters::default();
    let mut gripper_call: Option<GripperCall> = None;
    let mut measured = Some(driver.state());
    let window_ns = u64::from(config.command_window_us) * 1000;
    let mut deadline = now_ns();
    loop {
        if node.wait(Duration::ZERO).is_err() {
            break; // Termination requested.
        }
        sleep_until(deadline);
        let started = now_ns();
        if started >= deadline + PERIOD_NS {
            // Too late for this cycle: count it and start again from now, as a robot's
            // clock would not wait for a late controller.
            counters.overruns += 1;
            deadline = started;
        }
        // The state measured at the end of the last cycle; a frozen driver sends none.
        let published_at = match measured {
            Some(state) => {
                let state = counters.stamp(state);
                ports
                    .states
                    .send_copy(state)
                    .map_err(ipc("publish state"))?;
                ports.state_events.notify().map_err(ipc("notify state"))?;
                state.timestamp_ns
            }
            None => now_ns(),
        };
        let moving = RobotMode::from_wire(driver.state().mode) == Some(RobotMode::Moving);
        let command = wait_for_command(
            &ports,
            &timer,
            &mut queue,
            &mut counters,
            moving,
            published_at,
            deadline + window_ns,
        )?;
        counters.round_trip_ns = command
            .filter(|(_, arrival)| *arrival > published_at)
            .map_or(0, |(_, arrival)| arrival - published_at);
        if command.is_some() {
            counters.silent = 0;
        } else if moving {
            counters.silent += 1;
            counters.extrapolated += 1;
            queue.skip();
            if counters.silent >= config.watchdog_cycles {
                driver.stop();
                counters.faults |= errors::WATCHDOG;
            }
        }
        measured = driver.cycle(command.as_ref().map(|(c, _)| c));
        serve_adapter(&ports, &mut driver, &mut queue, &mut counters)?;
        serve_gripper(&ports, &mut driver, &mut gripper_call)?;

        report.cycles += 1;
        if config.max_cycles.is_some_and(|m| report.cycles >= m) {
            break;
        }
        deadline += PERIOD_NS;
    }
    report.overruns = counters.overruns;
    Ok(report)
}

/// An idle arm waits this long after publishing a state for a command that starts a
/// motion, so that the first command lands in the cycle it answers (ns).
const IDLE_WAIT_NS: u64 = 150_000;

/// Receives commands until one can be applied in this cycle or the window closes (an idle
/// arm waits [`IDLE_WAIT_NS`] at most), blocking on the command event between: a command
/// wakes it at once, the window timer at the window's end.
fn wait_for_command(
    ports: &AdapterPorts,
    timer: &WindowTimer,
    queue: &mut CommandQueue,
    counters: &mut Counters,
    moving: bool,
    published_ns: u64,
    until_ns: u64,
) -> Result<Option<(crate::messages::JointCommand, u64)>, HwError> {
    let until = if moving {
        until_ns
    } else {
        // Idle: one look after the wait, no timer.
        sleep_until(until_ns.min(published_ns + IDLE_WAIT_NS));
        0
    };
    if moving {
        timer.arm(until);
    }
    loop {
        while let Some(sample) = ports.commands.receive().map_err(ipc("receive command"))? {
            counters.received += 1;
            queue.push(*sample, now_ns());
        }
        if let Some(c) = queue.take(moving, counters.sequence) {
            return Ok(Some(c));
        }
        let now = now_ns();
        if now >= until {
            return Ok(None);
        }
        // The timeout is only a backstop (rounded up to scheduler ticks): the timer wakes the
        // wait on time.
        match ports
            .command_events
            .timed_wait(|_| {}, Duration::from_nanos(until - now))
        {
            Ok(_) => {}
            // SIGINT/SIGTERM: the loop ends at the top of the next cycle.
            Err(ListenerWaitError::InterruptSignal) => return Ok(None),
            Err(e) => return Err(ipc("wait for a command")(e)),
        }
    }
}

/// Answers the adapter requests that arrived.
fn serve_adapter<D: Driver>(
    ports: &AdapterPorts,
    driver: &mut D,
    queue: &mut CommandQueue,
    counters: &mut Counters,
) -> Result<(), HwError> {
    while let Some(request) = ports.adapter.receive().map_err(ipc("adapter request"))? {
        let AdapterRequest { action } = *request;
        let mut frame_sequence = 0;
        let ok = match AdapterAction::from_wire(action) {
            Some(AdapterAction::Stop) => {
                driver.stop();
                queue.clear();
                true
            }
            Some(AdapterAction::Recover) => {
                let ok = driver.recover();
                if ok {
                    counters.faults = 0;
                    counters.silent = 0;
                    queue.clear();
                }
                ok
            }
            Some(AdapterAction::Status) => true,
            Some(AdapterAction::CaptureFrame) => match driver.capture_frame() {
                Ok(sequence) => {
                    frame_sequence = sequence;
                    true
                }
                // Refused (no camera): `invalid_command` in the response says so.
                Err(_) => false,
            },
            None => false,
        };
        let s = driver.state();
        let faulted = counters.faults != 0;
        let response = AdapterResponse {
            mode: if faulted {
                RobotMode::Reflex as u32
            } else {
                s.mode
            },
            errors: s.errors | counters.faults | if ok { 0 } else { errors::INVALID_COMMAND },
            frame_sequence,
        };
        request
            .send_copy(response)
            .map_err(ipc("adapter response"))?;
    }
    Ok(())
}

/// Starts gripper requests, one at a time, and answers each when the driver has done it.
fn serve_gripper<D: Driver>(
    ports: &AdapterPorts,
    driver: &mut D,
    call: &mut Option<GripperCall>,
) -> Result<(), HwError> {
    if call.is_some()
        && let Some(response) = driver.gripper_done()
        && let Some(done) = call.take()
    {
        done.send_copy(response).map_err(ipc("gripper response"))?;
    }
    while let Some(request) = ports.gripper.receive().map_err(ipc("gripper request"))? {
        // Busy with an earlier request, or invalid (`GripperRequest::validate` says why).
        let refused = call.is_some() || driver.gripper_start(&request).is_err();
        if refused {
            request
                .send_copy(GripperResponse {
                    accepted: 0,
                    grasped: 0,
                    width: driver.gripper_width(),
                })
                .map_err(ipc("gripper response"))?;
        } else {
            *call = Some(request);
        }
    }
    Ok(())
}
