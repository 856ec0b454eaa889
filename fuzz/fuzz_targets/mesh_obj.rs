//! The OBJ reader on any bytes: an error or a mesh, never a panic, hang or blow-up.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = std::path::Path::new("fuzz.obj");
    let _ = graspforge::mesh::load_bytes(path, data, &Default::default());
});
