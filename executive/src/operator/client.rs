//! The operator's side: one request to the executive and its answer, and following the
//! progress events of an order until it ends — with timeouts, so that a dead executive is
//! reported instead of waited for.

use std::time::{Duration, Instant};

use hw::service::service_name;
use iceoryx2::prelude::*;

use super::messages::{
    OPERATOR_SERVICE, OperatorAction, OperatorRequest, OperatorResponse, PROGRESS_SERVICE,
    Progress, read_text,
};

/// How long an answer may take (a look moves the arm and takes a frame).
const ANSWER_TIMEOUT: Duration = Duration::from_secs(30);
/// How often a running order's executive is asked whether it still answers.
const ALIVE_EVERY: Duration = Duration::from_secs(2);

/// A connection to the executive.
pub struct Operator {
    node: Node<ipc::Service>,
    client: iceoryx2::port::client::Client<ipc::Service, OperatorRequest, (), OperatorResponse, ()>,
    progress: iceoryx2::port::subscriber::Subscriber<ipc::Service, Progress, ()>,
}

impl Operator {
    /// Opens the executive's services; an error that says to start `clutch serve` when they
    /// do not exist.
    pub fn connect() -> Result<Self, String> {
        let not_running = |what: &str, e: &dyn std::fmt::Debug| {
            format!("{what}: {e:?} — is the executive running? (start it with `clutch serve`)")
        };
        let node = hw::service::node("operator node").map_err(|e| e.to_string())?;
        let client = node
            .service_builder(&service_name(OPERATOR_SERVICE).map_err(|e| e.to_string())?)
            .request_response::<OperatorRequest, OperatorResponse>()
            .open()
            .map_err(|e| not_running(OPERATOR_SERVICE, &e))?
            .client_builder()
            .create()
            .map_err(|e| format!("operator client: {e:?}"))?;
        let progress = node
            .service_builder(&service_name(PROGRESS_SERVICE).map_err(|e| e.to_string())?)
            .publish_subscribe::<Progress>()
            .open()
            .map_err(|e| not_running(PROGRESS_SERVICE, &e))?
            .subscriber_builder()
            .create()
            .map_err(|e| format!("progress subscriber: {e:?}"))?;
        Ok(Self {
            node,
            client,
            progress,
        })
    }

    /// Sends `request` and waits for the answer.
    pub fn ask(&self, request: &OperatorRequest) -> Result<OperatorResponse, String> {
        let pending = self
            .client
            .send_copy(*request)
            .map_err(|e| format!("operator request: {e:?}"))?;
        let deadline = Instant::now() + ANSWER_TIMEOUT;
        loop {
            if let Some(r) = pending
                .receive()
                .map_err(|e| format!("operator answer: {e:?}"))?
            {
                return Ok(*r);
            }
            if Instant::now() >= deadline {
                return Err(format!(
                    "the executive did not answer within {} s",
                    ANSWER_TIMEOUT.as_secs()
                ));
            }
            if self.node.wait(Duration::from_millis(2)).is_err() {
                return Err("interrupted".into());
            }
        }
    }

    /// Sends an order and, once taken, shows each of its progress events with `show` until
    /// the one that ends it; its text. With a `limit`, an order still running after it is
    /// an error.
    pub fn run(
        &self,
        request: &OperatorRequest,
        limit: Option<Duration>,
        mut show: impl FnMut(&Progress),
    ) -> Result<String, String> {
        let started = Instant::now();
        let answer = self.ask(request)?;
        if answer.accepted == 0 {
            return Err(read_text(&answer.text));
        }
        let status = OperatorRequest::new(OperatorAction::Status, &[])?;
        let mut asked = Instant::now();
        loop {
            if let Some(end) = self.show_events(answer.events, &mut show)? {
                return Ok(end);
            }
            if asked.elapsed() >= ALIVE_EVERY {
                let s = self.ask(&status)?;
                if s.busy == 0 {
                    // Ended between two looks at the events: its last events were published
                    // before the status turned idle, so they are there to show; else the
                    // status says how it ended.
                    let end = self.show_events(answer.events, &mut show)?;
                    return Ok(end.unwrap_or_else(|| read_text(&s.text)));
                }
                asked = Instant::now();
            }
            if let Some(limit) = limit
                && started.elapsed() >= limit
            {
                return Err(format!(
                    "the order did not end within {:.0} s",
                    limit.as_secs_f64()
                ));
            }
            if self.node.wait(Duration::from_millis(5)).is_err() {
                return Err("interrupted".into());
            }
        }
    }

    /// Shows with `show` the progress events received so far that came after event
    /// `after` (earlier orders' are skipped); the text of the one that ends the order, if
    /// it came.
    fn show_events(
        &self,
        after: u64,
        show: &mut impl FnMut(&Progress),
    ) -> Result<Option<String>, String> {
        while let Some(p) = self
            .progress
            .receive()
            .map_err(|e| format!("progress: {e:?}"))?
        {
            if p.sequence <= after {
                continue; // An earlier order's.
            }
            show(&p);
            if p.finished == 1 {
                return Ok(Some(read_text(&p.text)));
            }
        }
        Ok(None)
    }
}
