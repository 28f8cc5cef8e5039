//! The adapter's 1 kHz loop: commands in, driver cycle, state out; the watchdog; requests for
//! the adapter and the gripper. Runs in `clutch-hw`.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use iceoryx2::prelude::*;

use crate::driver::Driver;
use crate::error::{HwError, ipc};
use crate::messages::{
    AdapterAction, AdapterRequest, AdapterResponse, GripperRequest, GripperResponse, JointCommand,
    RobotMode, RobotState, errors, services,
};

/// Settings of the adapter loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdapterConfig {
    /// Cycles without a command while moving before the watchdog stops the arm.
    pub watchdog_cycles: u32,
    /// Stop after this many cycles (tests and benchmarks); run until terminated if `None`.
    pub max_cycles: Option<u64>,
}

impl Default for AdapterConfig {
    fn default() -> Self {
        Self {
            watchdog_cycles: 50,
            max_cycles: None,
        }
    }
}

/// What the loop did, reported when it ends.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AdapterReport {
    /// Cycles run.
    pub cycles: u64,
    /// Cycles that started more than 1 ms after their deadline.
    pub missed_deadlines: u64,
    /// Stale resources of dead nodes removed at start.
    pub stale_nodes_removed: u64,
}

/// The 1 kHz period.
const PERIOD: Duration = Duration::from_millis(1);

fn service_name(name: &str) -> Result<ServiceName, HwError> {
    ServiceName::new(name).map_err(ipc(name))
}

/// Runs the adapter around `driver` until terminated (SIGINT/SIGTERM) or `max_cycles`.
pub fn run<D: Driver>(mut driver: D, config: &AdapterConfig) -> Result<AdapterReport, HwError> {
    let node = NodeBuilder::new()
        .create::<ipc::Service>()
        .map_err(ipc("create node"))?;
    let cleaned = node.try_cleanup_dead_nodes();
    let commands = node
        .service_builder(&service_name(services::JOINT_COMMAND)?)
        .publish_subscribe::<JointCommand>()
        .subscriber_max_buffer_size(64)
        .open_or_create()
        .map_err(ipc("joint command service"))?
        .subscriber_builder()
        .buffer_size(64)
        .create()
        .map_err(ipc("joint command subscriber"))?;
    let states = node
        .service_builder(&service_name(services::ROBOT_STATE)?)
        .publish_subscribe::<RobotState>()
        .open_or_create()
        .map_err(ipc("robot state service"))?
        .publisher_builder()
        .create()
        .map_err(ipc("robot state publisher"))?;
    let adapter = node
        .service_builder(&service_name(services::ADAPTER)?)
        .request_response::<AdapterRequest, AdapterResponse>()
        .open_or_create()
        .map_err(ipc("adapter service"))?
        .server_builder()
        .create()
        .map_err(ipc("adapter server"))?;
    let gripper = node
        .service_builder(&service_name(services::GRIPPER)?)
        .request_response::<GripperRequest, GripperResponse>()
        .open_or_create()
        .map_err(ipc("gripper service"))?
        .server_builder()
        .create()
        .map_err(ipc("gripper server"))?;

    let mut report = AdapterReport {
        stale_nodes_removed: cleaned.cleanups,
        ..AdapterReport::default()
    };
    let mut queue: VecDeque<JointCommand> = VecDeque::with_capacity(128);
    let mut silent: u32 = 0;
    let mut extra_errors: u64 = 0;
    let mut expected: u64 = 0;
    let mut waited: u32 = 0;
    let mut received: u64 = 0;
    let start = Instant::now();
    loop {
        if node.wait(Duration::ZERO).is_err() {
            break; // Termination requested.
        }
        while let Some(sample) = commands.receive().map_err(ipc("receive command"))? {
            received += 1;
            if queue.len() == queue.capacity() {
                queue.pop_front();
            }
            queue.push_back(*sample);
        }
        let moving = RobotMode::from_wire(driver.state().mode) == Some(RobotMode::Moving);
        // A motion starts once one command is in reserve, which absorbs the jitter between
        // the two processes' clocks; commands for cycles already extrapolated are stale.
        if moving {
            while queue.front().is_some_and(|c| c.sequence < expected) {
                queue.pop_front();
            }
        } else if queue.front().is_some_and(|c| c.sequence != 0) {
            queue.pop_front();
        }
        let command = if moving || queue.len() >= 2 || waited >= 2 {
            waited = 0;
            queue.pop_front()
        } else {
            waited += u32::from(!queue.is_empty());
            None
        };
        if moving || command.is_some() {
            expected = command.map_or(expected + 1, |c| c.sequence + 1);
        }
        silent = if command.is_some() {
            0
        } else {
            silent.saturating_add(1)
        };
        if moving && silent >= config.watchdog_cycles {
            driver.stop();
            extra_errors |= errors::WATCHDOG;
        }
        let mut state = driver.cycle(command.as_ref());
        state.errors |= extra_errors;
        state.received = received;
        states.send_copy(state).map_err(ipc("publish state"))?;

        while let Some(request) = adapter.receive().map_err(ipc("adapter request"))? {
            let mode = match AdapterAction::from_wire(request.action) {
                Some(AdapterAction::Stop) => {
                    driver.stop();
                    queue.clear();
                    true
                }
                Some(AdapterAction::Recover) => {
                    let ok = driver.recover();
                    if ok {
                        extra_errors = 0;
                        queue.clear();
                    }
                    ok
                }
                Some(AdapterAction::Status) | Some(AdapterAction::CaptureFrame) => true,
                None => false,
            };
            let s = driver.state();
            let response = AdapterResponse {
                mode: s.mode,
                errors: s.errors | extra_errors | if mode { 0 } else { errors::INVALID_COMMAND },
                frame_sequence: 0,
            };
            request
                .send_copy(response)
                .map_err(ipc("adapter response"))?;
        }
        while let Some(request) = gripper.receive().map_err(ipc("gripper request"))? {
            let response = driver.gripper(&request);
            request
                .send_copy(response)
                .map_err(ipc("gripper response"))?;
        }

        report.cycles += 1;
        if config.max_cycles.is_some_and(|m| report.cycles >= m) {
            break;
        }
        // Sleep to the next absolute deadline: no drift, and a late cycle is counted.
        let deadline = start + PERIOD * report.cycles as u32;
        let now = Instant::now();
        if now > deadline + PERIOD {
            report.missed_deadlines += 1;
        } else if deadline > now {
            std::thread::sleep(deadline - now);
        }
    }
    Ok(report)
}
