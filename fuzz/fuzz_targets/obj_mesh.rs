//! A user's OBJ mesh: a triangle mesh or an error; it never panics.
#![no_main]

use kinematics::collision::mesh::parse_obj;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = parse_obj(data, "fuzz.obj".as_ref(), [1.0, 1.0, 1.0]);
});
