//! Exponential-map CSV, with a class and a sequence column named.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let path = common::file("postures.csv", data);
    let _ = graspforge::space::import::exp_map::read(&path, None, None);
    let _ = graspforge::space::import::exp_map::read(&path, Some("class"), Some("1"));
});
