//! The glTF/GLB reader on any bytes: an error or a mesh, never a panic, hang or
//! blow-up. The file lies alone in its folder, so external buffers resolve to nothing.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let path = common::file("fuzz.glb", data);
    let _ = graspforge::mesh::load_bytes(&path, data, &Default::default());
});
