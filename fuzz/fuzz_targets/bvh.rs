//! BVH motion capture through the importer, as `train --format bvh` reads it.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let path = common::file("fuzz.bvh", data);
    let hand = graspforge::hand::Hand::embedded_default();
    let _ = graspforge::space::import::bvh::read(&path, None, &hand);
});
