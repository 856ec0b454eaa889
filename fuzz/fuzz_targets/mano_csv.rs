//! MANO pose CSV, with a class column named.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let path = common::file("mano.csv", data);
    let _ = graspforge::space::import::mano::read(&path, None);
    let _ = graspforge::space::import::mano::read(&path, Some("class"));
});
