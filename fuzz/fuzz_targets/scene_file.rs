//! A scene file's text: parsed and validated, it is a scene or a typed error naming a field;
//! it never panics. OBJ paths resolve against a folder that does not exist.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sim::Scene;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = Scene::from_json(text, "/nonexistent".as_ref(), "fuzz.json");
    }
});
