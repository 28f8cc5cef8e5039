//! The adapter's config file: parsed and checked, it is a config or an error naming the
//! field; it never panics.
#![no_main]

use hw::config::HwConfig;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = HwConfig::from_json(text, "fuzz.json".as_ref());
    }
});
