//! The operator's contract with the executive: `#[repr(C)]` messages over iceoryx2, a
//! request–response service for orders and a publish–subscribe service of progress events.
//! Objects are named by their instance id: the segmentation's instance number, from 1 (the
//! simulated scenes number their objects the same way).

use iceoryx2::prelude::ZeroCopySend;
use kinematics::camera::LabelImage;

/// Orders and their answers, request–response.
pub const OPERATOR_SERVICE: &str = "clutch/v1/operator";
/// Progress events, executive → monitors, one per state transition.
pub const PROGRESS_SERVICE: &str = "clutch/v1/operator/progress";

/// Most objects in a list of a message.
pub const MAX_OBJECTS: usize = 32;
/// Bytes of text in a message (UTF-8, zero-padded).
pub const TEXT_BYTES: usize = 240;

/// What the operator asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum OperatorAction {
    /// Observe the table; the answer lists the visible objects.
    Look = 1,
    /// Pick one object (`objects[0]`).
    Pick = 2,
    /// Clear the table in the order of `objects[..count]` (none: most visible first).
    Clear = 3,
    /// Where the executive is.
    Status = 4,
    /// Stop the motion at once (the arm brakes) and end the order.
    Abort = 5,
}

impl OperatorAction {
    /// The action of a wire value.
    pub fn from_wire(v: u32) -> Option<Self> {
        [
            Self::Look,
            Self::Pick,
            Self::Clear,
            Self::Status,
            Self::Abort,
        ]
        .into_iter()
        .find(|a| *a as u32 == v)
    }
}

/// An order. Layout: `action: u32`, `count: u32`, `objects: [u32; 32]` — 136 bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
pub struct OperatorRequest {
    /// An [`OperatorAction`].
    pub action: u32,
    /// How many of `objects` count.
    pub count: u32,
    /// Instance ids.
    pub objects: [u32; MAX_OBJECTS],
}

impl OperatorRequest {
    /// `action` on `objects` (at most [`MAX_OBJECTS`]; more are an error).
    pub fn new(action: OperatorAction, objects: &[u32]) -> Result<Self, String> {
        if objects.len() > MAX_OBJECTS {
            return Err(format!(
                "{} objects named, at most {MAX_OBJECTS}",
                objects.len()
            ));
        }
        let mut r = Self {
            action: action as u32,
            count: objects.len() as u32,
            objects: [0; MAX_OBJECTS],
        };
        r.objects[..objects.len()].copy_from_slice(objects);
        Ok(r)
    }

    /// The named objects.
    pub fn objects(&self) -> &[u32] {
        &self.objects[..(self.count as usize).min(MAX_OBJECTS)]
    }

    /// What the request asks for, as it arrived, or why it is none: an unknown action, or
    /// for an order an id that names no instance, a pick of other than one object, more
    /// objects counted than the message holds. Status and abort ignore the objects: they
    /// are always answered.
    pub fn decode(&self) -> Result<Request, String> {
        let action = OperatorAction::from_wire(self.action)
            .ok_or_else(|| format!("unknown action {}", self.action))?;
        let labels = || -> Result<Vec<u16>, String> {
            if self.count as usize > MAX_OBJECTS {
                return Err(format!(
                    "{} objects counted, a request holds {MAX_OBJECTS}",
                    self.count
                ));
            }
            self.objects()
                .iter()
                .map(|id| label_of_id(*id).ok_or_else(|| format!("no object has the id {id}")))
                .collect()
        };
        match action {
            OperatorAction::Status => Ok(Request::Status),
            OperatorAction::Abort => Ok(Request::Abort),
            OperatorAction::Look => Ok(Request::Order(Order::Look)),
            OperatorAction::Pick => match labels()?[..] {
                [label] => Ok(Request::Order(Order::Pick(label))),
                ref other => Err(format!("pick names one object, not {}", other.len())),
            },
            OperatorAction::Clear => Ok(Request::Order(Order::Clear(labels()?))),
        }
    }
}

/// A request decoded: answered at once (status, abort) or an order for the executive.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Request {
    /// Where the executive is.
    Status,
    /// Stop the motion and end the order.
    Abort,
    /// An order, taken when the executive is idle.
    Order(Order),
}

/// An order, its objects as instance labels.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Order {
    /// Observe the table.
    Look,
    /// Pick the object of this label.
    Pick(u16),
    /// Clear the table in this order of labels (none: most visible first).
    Clear(Vec<u16>),
}

/// An object seen on the table. Layout: `id: u32`, `pixels: u32`, `centroid, size: [f64; 3]`
/// — 56 bytes.
#[derive(Debug, Clone, Copy, PartialEq, Default, ZeroCopySend)]
#[repr(C)]
pub struct SeenObject {
    /// Instance id.
    pub id: u32,
    /// Pixels of it in the frame.
    pub pixels: u32,
    /// Centroid of its observed points, world frame (m).
    pub centroid: [f64; 3],
    /// Extent of its observed points along world x, y, z (m).
    pub size: [f64; 3],
}

/// The executive's answer. Layout: `accepted, stage, busy, count: u32`, `events: u64`,
/// `objects: [SeenObject; 32]`, `text: [u8; 240]` — 2,056 bytes.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[repr(C)]
pub struct OperatorResponse {
    /// 1 when the order was taken (or, for a look, done).
    pub accepted: u32,
    /// The executive's stage ([`crate::pick::Stage`] as its index).
    pub stage: u32,
    /// 1 while an order runs.
    pub busy: u32,
    /// How many of `objects` count (a look's answer).
    pub count: u32,
    /// Progress events published before this order was taken: the order's own events
    /// have higher sequence numbers.
    pub events: u64,
    /// The objects seen.
    pub objects: [SeenObject; MAX_OBJECTS],
    /// What happened, or why the order was refused.
    pub text: [u8; TEXT_BYTES],
}

/// A state transition of the executive. Layout: `sequence: u64`, `at_s: f64`,
/// `from, to, target, finished: u32`, `text: [u8; 240]` — 272 bytes.
#[derive(Debug, Clone, Copy, ZeroCopySend)]
#[repr(C)]
pub struct Progress {
    /// Counts the events from 1.
    pub sequence: u64,
    /// Seconds since the executive started.
    pub at_s: f64,
    /// Stage left (index of [`crate::pick::Stage`]).
    pub from: u32,
    /// Stage entered.
    pub to: u32,
    /// Instance id of the order's current target, 0 when none.
    pub target: u32,
    /// 1 on the event that ends an order.
    pub finished: u32,
    /// The reason, or the order's outcome when `finished`.
    pub text: [u8; TEXT_BYTES],
}

/// `s` as message text, cut at a character boundary to fit.
pub fn text(s: &str) -> [u8; TEXT_BYTES] {
    let mut out = [0; TEXT_BYTES];
    let mut end = s.len().min(TEXT_BYTES);
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    out[..end].copy_from_slice(&s.as_bytes()[..end]);
    out
}

/// Message text as a string.
pub fn read_text(t: &[u8; TEXT_BYTES]) -> String {
    let end = t.iter().position(|b| *b == 0).unwrap_or(TEXT_BYTES);
    String::from_utf8_lossy(&t[..end]).into_owned()
}

/// The instance id of an instance label.
pub fn id_of_label(label: u16) -> u32 {
    u32::from(label - LabelImage::object_label(0)) + 1
}

/// The instance label of an instance id (ids start at 1).
pub fn label_of_id(id: u32) -> Option<u16> {
    let k = u16::try_from(id.checked_sub(1)?).ok()?;
    LabelImage::object_label(0).checked_add(k)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layouts_are_as_documented() {
        assert_eq!(std::mem::size_of::<OperatorRequest>(), 136);
        assert_eq!(std::mem::size_of::<SeenObject>(), 56);
        assert_eq!(std::mem::size_of::<OperatorResponse>(), 2056);
        assert_eq!(std::mem::size_of::<Progress>(), 272);
    }

    #[test]
    fn text_is_cut_on_a_character_boundary_and_ids_map_to_labels() {
        let long = "é".repeat(200);
        let t = read_text(&text(&long));
        assert_eq!(t.chars().count(), TEXT_BYTES / 2);
        assert_eq!(label_of_id(id_of_label(7)), Some(7));
        assert_eq!(label_of_id(0), None);
        assert!(OperatorRequest::new(OperatorAction::Clear, &[1; 33]).is_err());
    }

    #[test]
    fn requests_decode_to_orders_or_say_why_not() {
        let raw = |action: u32, count: u32, objects: &[u32]| {
            let mut r = OperatorRequest::new(OperatorAction::Status, objects).unwrap();
            (r.action, r.count) = (action, count);
            r.decode()
        };
        let first = LabelImage::object_label(0);
        assert_eq!(raw(2, 1, &[3]), Ok(Request::Order(Order::Pick(first + 2))));
        assert_eq!(
            raw(3, 2, &[2, 1]),
            Ok(Request::Order(Order::Clear(vec![first + 1, first])))
        );
        assert_eq!(raw(3, 0, &[]), Ok(Request::Order(Order::Clear(vec![]))));
        assert_eq!(raw(9, 0, &[]), Err("unknown action 9".into()));
        assert_eq!(
            raw(2, 2, &[1, 2]),
            Err("pick names one object, not 2".into())
        );
        assert_eq!(raw(2, 1, &[0]), Err("no object has the id 0".into()));
        assert_eq!(
            raw(3, 40, &[1]),
            Err("40 objects counted, a request holds 32".into())
        );
        // Status and abort are answered whatever the objects say.
        assert_eq!(raw(5, u32::MAX, &[0, 0]), Ok(Request::Abort));
        assert_eq!(raw(4, 7, &[0]), Ok(Request::Status));
    }
}
