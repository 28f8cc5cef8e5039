//! An operator's request as it arrives over iceoryx2: 136 bytes of any content laid out as
//! `OperatorRequest` (action, count, 32 ids), decoded as the executive's service decodes it.
//! It is a status, an abort or an order whose objects are the named ids' labels — or an error
//! that says why not; it never panics. Texts of any bytes survive the message's text field
//! cut at a character boundary.
#![no_main]

use executive::operator::messages::{
    MAX_OBJECTS, OperatorAction, OperatorRequest, Order, Request, TEXT_BYTES, id_of_label,
    read_text, text,
};
use libfuzzer_sys::fuzz_target;

/// The request of the first 136 bytes (zero-padded), as the wire carries it.
fn request(data: &[u8]) -> OperatorRequest {
    let mut bytes = [0u8; 136];
    let n = data.len().min(bytes.len());
    bytes[..n].copy_from_slice(&data[..n]);
    let word = |k: usize| u32::from_le_bytes(bytes[4 * k..4 * k + 4].try_into().expect("4 bytes"));
    OperatorRequest {
        action: word(0),
        count: word(1),
        objects: std::array::from_fn(|k| word(2 + k)),
    }
}

fuzz_target!(|data: &[u8]| {
    let r = request(data);
    match r.decode() {
        Ok(Request::Status) => assert_eq!(r.action, OperatorAction::Status as u32),
        Ok(Request::Abort) => assert_eq!(r.action, OperatorAction::Abort as u32),
        Ok(Request::Order(Order::Look)) => assert_eq!(r.action, OperatorAction::Look as u32),
        Ok(Request::Order(Order::Pick(label))) => {
            assert_eq!(r.count, 1);
            assert_eq!(id_of_label(label), r.objects[0]);
        }
        Ok(Request::Order(Order::Clear(labels))) => {
            assert!(labels.len() <= MAX_OBJECTS && labels.len() == r.count as usize);
            for (label, id) in labels.iter().zip(r.objects) {
                assert_eq!(id_of_label(*label), id);
            }
        }
        Err(why) => assert!(!why.is_empty()),
    }
    // The rest of the bytes as a text: what comes back is a prefix of it, cut at a
    // character boundary within the field.
    if let Ok(s) = std::str::from_utf8(data.get(136..).unwrap_or_default()) {
        let back = read_text(&text(s));
        assert!(back.len() <= TEXT_BYTES);
        assert!(s.starts_with(&back) || s.contains('\0'));
    }
});
