//! The Franka Hand on a thread of its own: its commands block for seconds, the adapter's loop
//! must not.

use std::sync::mpsc::{Receiver, Sender, channel};

use franka::{FrankaError, Gripper};

use crate::error::HwError;
use crate::messages::{GripperAction, GripperRequest, GripperResponse};

/// The Franka Hand's thread: one blocking command at a time, its answer sent back.
pub struct HandWorker {
    /// Requests to the thread, validated.
    pub requests: Sender<GripperRequest>,
    /// Its answers, with the opening after each.
    pub answers: Receiver<(GripperResponse, f64)>,
    /// The opening after the last answer (m).
    pub width: f64,
}

impl HandWorker {
    /// Connects to the hand at `host`, homes it and starts its thread.
    pub fn start(host: &str) -> Result<Self, HwError> {
        let name = host.rsplit_once(':').map_or(host, |(h, _)| h).to_string();
        let hand = Gripper::new(&name)
            .map_err(|e| HwError::Config(format!("Franka Hand at {name}: {e}")))?;
        hand.homing()
            .map_err(|e| HwError::Config(format!("Franka Hand at {name}: homing: {e}")))?;
        let width = hand
            .read_once()
            .map_err(|e| HwError::Config(format!("Franka Hand at {name}: {e}")))?
            .width;
        let (requests, inbox) = channel::<GripperRequest>();
        let (outbox, answers) = channel();
        std::thread::Builder::new()
            .name("franka-hand".into())
            .spawn(move || {
                for request in inbox {
                    let answer = carry_out(&hand, &request);
                    if outbox.send(answer).is_err() {
                        break;
                    }
                }
            })
            .map_err(|e| HwError::Config(format!("franka-hand thread: {e}")))?;
        Ok(Self {
            requests,
            answers,
            width,
        })
    }
}

/// Carries out one validated request on the hand: the answer and the opening after it.
fn carry_out(hand: &Gripper, r: &GripperRequest) -> (GripperResponse, f64) {
    let done = match GripperAction::from_wire(r.action) {
        Some(GripperAction::Move) => hand.move_gripper(r.width, r.speed).map(|_| false),
        Some(GripperAction::Grasp) => {
            hand.grasp(r.width, r.speed, r.force, r.epsilon_inner, r.epsilon_outer)
        }
        Some(GripperAction::Stop) => hand.stop().map(|_| false),
        None => Err(FrankaError::InvalidArgument("unknown action".into())),
    };
    let width = hand.read_once().map(|s| s.width).unwrap_or(f64::NAN);
    let response = match done {
        Ok(grasped) => GripperResponse {
            accepted: 1,
            grasped: u32::from(grasped),
            width,
        },
        Err(e) => {
            eprintln!("clutch-hw: Franka Hand: {e}");
            GripperResponse {
                accepted: 0,
                grasped: 0,
                width,
            }
        }
    };
    (response, width)
}
