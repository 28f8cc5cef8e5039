//! A cell file's text: parsed and checked, it is a cell or a typed error naming a key; it never
//! panics.
#![no_main]

use kinematics::cell::Cell;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = Cell::from_toml(text, "fuzz.toml".as_ref());
    }
});
