//! The command window's timer: a thread of the adapter that wakes the loop, through the
//! command event, when the window for the current cycle's command closes. The loop then
//! blocks on that one event — woken at once by a command, or by the timer on time —
//! instead of iceoryx2's own timed wait, whose timeout is rounded up to scheduler ticks.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::thread::JoinHandle;

use iceoryx2::prelude::*;

use crate::clock::{make_realtime, now_ns, sleep_until, tighten_timer_slack};
use crate::error::{HwError, ipc};
use crate::messages::services;
use crate::service;
use crate::worker::spawn_ready;

/// Value of the deadline that ends the thread.
const STOP: u64 = u64::MAX;

/// The timer thread and the deadline it fires at.
pub struct WindowTimer {
    deadline: Arc<AtomicU64>,
    thread: Option<JoinHandle<()>>,
}

impl WindowTimer {
    /// Starts the thread with its own node and notifier, at `priority` if given.
    pub fn start(priority: Option<i32>) -> Result<Self, HwError> {
        let deadline = Arc::new(AtomicU64::new(0));
        let shared = Arc::clone(&deadline);
        let setup = move || {
            tighten_timer_slack();
            if let Some(p) = priority {
                make_realtime(p)?;
            }
            let node = NodeBuilder::new()
                .create::<ipc::Service>()
                .map_err(ipc("timer node"))?;
            let notifier = service::events(&node, services::JOINT_COMMAND_EVENT)?
                .notifier_builder()
                .create()
                .map_err(ipc("timer notifier"))?;
            Ok((node, notifier))
        };
        let thread = spawn_ready("window-timer", setup, move |(_node, notifier)| {
            let mut fired = 0;
            loop {
                let target = shared.load(Ordering::Acquire);
                if target == STOP {
                    return;
                }
                if target == fired || target == 0 {
                    std::thread::park();
                    continue;
                }
                sleep_until(target);
                // Fire only if the loop still waits for this deadline.
                if shared.load(Ordering::Acquire) == target && now_ns() >= target {
                    let _ = notifier.notify();
                }
                fired = target;
            }
        })?;
        Ok(Self {
            deadline,
            thread: Some(thread),
        })
    }

    /// Fires the command event at `deadline_ns`.
    pub fn arm(&self, deadline_ns: u64) {
        self.deadline.store(deadline_ns, Ordering::Release);
        if let Some(t) = &self.thread {
            t.thread().unpark();
        }
    }
}

impl Drop for WindowTimer {
    fn drop(&mut self) {
        self.deadline.store(STOP, Ordering::Release);
        if let Some(t) = self.thread.take() {
            t.thread().unpark();
            let _ = t.join();
        }
    }
}
