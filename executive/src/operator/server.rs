//! The executive as a service (`clutch serve`): one thread answers the operator's requests
//! at once — status and abort always, new orders when idle — while a worker thread owns the
//! robot and the pick state machine and runs the orders, publishing each transition as a
//! progress event.

use std::cell::RefCell;
use std::path::PathBuf;
use std::rc::Rc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use hw::error::{HwError, ipc};
use hw::service::service_name;
use iceoryx2::prelude::*;

use super::messages::{
    OPERATOR_SERVICE, OperatorRequest, OperatorResponse, Order, PROGRESS_SERVICE, Progress,
    Request, SeenObject, id_of_label, text,
};
use super::view::{seen_objects, write_picture};
use crate::clear::clear;
use crate::pick::{Executive, PickResult, Stage, Transition};

/// What the request thread knows of the worker.
struct Status {
    busy: bool,
    stage: Stage,
    text: String,
    /// Progress events published so far.
    events: u64,
}

/// Runs the service until SIGINT/SIGTERM: `make` builds the executive in the worker thread
/// (it connects to the robot there); look pictures go to `pictures`; a clear makes at most
/// `max_picks` picks.
pub fn serve(
    make: impl FnOnce() -> Result<Executive, String> + Send + 'static,
    pictures: PathBuf,
    max_picks: usize,
) -> Result<(), HwError> {
    let status = Arc::new(Mutex::new(Status {
        busy: false,
        stage: Stage::Idle,
        text: "starting".into(),
        events: 0,
    }));
    let (orders, inbox) = mpsc::channel::<Order>();
    let (looks_tx, looks) = mpsc::channel::<Result<(Vec<SeenObject>, String), String>>();
    let (ready_tx, ready) = mpsc::channel::<Result<Arc<AtomicBool>, String>>();
    let shared = Arc::clone(&status);
    let worker = std::thread::Builder::new()
        .name("executive".into())
        .spawn(move || {
            let worker = Worker::start(make, shared, pictures, max_picks);
            match worker {
                Ok(mut w) => {
                    let _ = ready_tx.send(Ok(w.executive.robot().abort_flag()));
                    for order in inbox {
                        w.run(order, &looks_tx);
                    }
                }
                Err(e) => {
                    let _ = ready_tx.send(Err(e));
                }
            }
        })
        .map_err(|e| HwError::Config(format!("executive thread: {e}")))?;
    let abort = ready
        .recv()
        .map_err(|_| HwError::Config("the executive thread ended at start".into()))?
        .map_err(HwError::Config)?;

    let node = hw::service::node("operator node")?;
    let server = node
        .service_builder(&service_name(OPERATOR_SERVICE)?)
        .request_response::<OperatorRequest, OperatorResponse>()
        .open_or_create()
        .map_err(ipc("operator service"))?
        .server_builder()
        .create()
        .map_err(ipc("operator server"))?;
    lock(&status).text = "ready".into();
    tracing::info!("clutch serve: ready for orders on {OPERATOR_SERVICE}");
    let mut pending_look = None;
    while node.wait(Duration::from_millis(2)).is_ok() {
        if let Some(active) = pending_look.take() {
            match looks.try_recv() {
                Ok(result) => answer_look(active, &status, result),
                Err(mpsc::TryRecvError::Empty) => pending_look = Some(active),
                Err(mpsc::TryRecvError::Disconnected) => {
                    let _ = active.send_copy(response(&status, false, "the executive stopped"));
                }
            }
        }
        while let Some(active) = server.receive().map_err(ipc("operator request"))? {
            let request = *active.payload();
            let busy = lock(&status).busy || pending_look.is_some();
            let (accepted, why) = match request.decode() {
                Err(e) => (false, e),
                Ok(Request::Status) => (true, lock(&status).text.clone()),
                Ok(Request::Abort) => {
                    abort.store(true, Ordering::SeqCst);
                    (true, "abort sent: the arm brakes to a stop".into())
                }
                Ok(Request::Order(_)) if busy => (false, format!("busy: {}", lock(&status).text)),
                Ok(Request::Order(order)) => {
                    let look = matches!(order, Order::Look);
                    {
                        let mut s = lock(&status);
                        s.busy = true;
                        s.text = "order taken".into();
                    }
                    // Read before the worker can publish the order's first event.
                    let response = response(&status, true, "order taken");
                    if orders.send(order).is_err() {
                        (false, "the executive stopped".into())
                    } else if look {
                        pending_look = Some(active);
                        continue;
                    } else {
                        let _ = active.send_copy(response);
                        continue;
                    }
                }
            };
            let _ = active.send_copy(response(&status, accepted, &why));
        }
    }
    // Terminated: stop the running order, then let the worker drop the executive, so that
    // its ports leave iceoryx2 cleanly (a killed process leaves dead nodes for the next
    // start to clean up while it opens the same services).
    abort.store(true, Ordering::SeqCst);
    drop(orders);
    let _ = worker.join();
    Ok(())
}

fn lock(status: &Mutex<Status>) -> std::sync::MutexGuard<'_, Status> {
    status.lock().unwrap_or_else(|p| p.into_inner())
}

fn response(status: &Mutex<Status>, accepted: bool, why: &str) -> OperatorResponse {
    let s = lock(status);
    OperatorResponse {
        accepted: u32::from(accepted),
        stage: s.stage as u32,
        busy: u32::from(s.busy),
        count: 0,
        events: s.events,
        objects: [SeenObject::default(); super::messages::MAX_OBJECTS],
        text: text(why),
    }
}

fn answer_look(
    active: iceoryx2::active_request::ActiveRequest<
        ipc::Service,
        OperatorRequest,
        (),
        OperatorResponse,
        (),
    >,
    status: &Mutex<Status>,
    result: Result<(Vec<SeenObject>, String), String>,
) {
    let r = match result {
        Ok((objects, picture)) => {
            let mut r = response(status, true, &picture);
            r.count = objects.len() as u32;
            r.objects[..objects.len()].copy_from_slice(&objects);
            r
        }
        Err(e) => response(status, false, &e),
    };
    let _ = active.send_copy(r);
}

/// The worker thread's side: the executive and the progress publisher.
struct Worker {
    executive: Executive,
    status: Arc<Mutex<Status>>,
    pictures: PathBuf,
    max_picks: usize,
    progress: Rc<RefCell<ProgressOut>>,
}

/// The progress publisher and its numbering (the worker thread's alone).
struct ProgressOut {
    _node: Node<ipc::Service>,
    publisher: iceoryx2::port::publisher::Publisher<ipc::Service, Progress, ()>,
    sequence: u64,
    status: Arc<Mutex<Status>>,
}

impl ProgressOut {
    fn publish(&mut self, t: &Transition, finished: bool) {
        self.sequence += 1;
        lock(&self.status).events = self.sequence;
        let _ = self.publisher.send_copy(Progress {
            sequence: self.sequence,
            at_s: t.at,
            from: t.from as u32,
            to: t.to as u32,
            target: t.target.map_or(0, id_of_label),
            finished: u32::from(finished),
            text: text(&t.reason),
        });
    }
}

impl Worker {
    fn start(
        make: impl FnOnce() -> Result<Executive, String>,
        status: Arc<Mutex<Status>>,
        pictures: PathBuf,
        max_picks: usize,
    ) -> Result<Self, String> {
        let node = hw::service::node("progress node").map_err(|e| e.to_string())?;
        let publisher = node
            .service_builder(&service_name(PROGRESS_SERVICE).map_err(|e| e.to_string())?)
            .publish_subscribe::<Progress>()
            .subscriber_max_buffer_size(256)
            .open_or_create()
            .map_err(|e| format!("progress service: {e:?}"))?
            .publisher_builder()
            .create()
            .map_err(|e| format!("progress publisher: {e:?}"))?;
        let progress = Rc::new(RefCell::new(ProgressOut {
            _node: node,
            publisher,
            sequence: 0,
            status: Arc::clone(&status),
        }));
        let mut executive = make()?;
        let (out, shared) = (Rc::clone(&progress), Arc::clone(&status));
        executive.watch(move |t: &Transition| {
            {
                let mut s = lock(&shared);
                s.stage = t.to;
                s.text = format!("{:?}: {}", t.to, t.reason);
            }
            out.borrow_mut().publish(t, false);
        });
        Ok(Self {
            executive,
            status,
            pictures,
            max_picks,
            progress,
        })
    }

    fn run(
        &mut self,
        order: Order,
        looks: &mpsc::Sender<Result<(Vec<SeenObject>, String), String>>,
    ) {
        let resumed = self.executive.robot().resume();
        let outcome = match order {
            Order::Look => {
                let seen = resumed
                    .map_err(|e| e.to_string())
                    .and_then(|()| self.executive.look().map_err(|e| e.to_string()))
                    .and_then(|view| {
                        let objects = seen_objects(&view)?;
                        std::fs::create_dir_all(&self.pictures)
                            .map_err(|e| format!("{}: {e}", self.pictures.display()))?;
                        let path = self.pictures.join("look.png");
                        write_picture(&view, &path)?;
                        Ok((objects, format!("picture: {}", path.display())))
                    });
                let text = match &seen {
                    Ok((o, _)) => format!("looked: {} objects visible", o.len()),
                    Err(e) => format!("look failed: {e}"),
                };
                let _ = looks.send(seen);
                text
            }
            Order::Pick(label) => match resumed {
                Err(e) => format!("pick of {} not started: {e}", id_of_label(label)),
                Ok(()) => {
                    let r = self.executive.pick(label);
                    format!("pick of {}: {}", id_of_label(label), r.result)
                }
            },
            Order::Clear(order) => match resumed {
                Err(e) => format!("clear not started: {e}"),
                Ok(()) => {
                    let report = clear(&mut self.executive, &order, self.max_picks, |_| {});
                    match report {
                        Ok(r) => match r.picks.last().map(|p| &p.result) {
                            Some(res @ (PickResult::Fault(_) | PickResult::Aborted)) => {
                                format!("clear stopped: {}", res)
                            }
                            _ => format!(
                                "cleared: {} picked in {} picks, {} still on the table",
                                r.picked(),
                                r.picks.len(),
                                r.left.unwrap_or(0)
                            ),
                        },
                        Err(e) => format!("clear stopped: {e}"),
                    }
                }
            },
        };
        let stage = self.executive.stage();
        {
            let mut s = lock(&self.status);
            s.busy = false;
            s.stage = stage;
            s.text.clone_from(&outcome);
        }
        let end = Transition {
            from: stage,
            to: stage,
            reason: outcome,
            at: self.executive.last_transition_at(),
            target: None,
        };
        self.progress.borrow_mut().publish(&end, true);
    }
}
