//! BVH joint-name mapping files.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let path = common::file("map.json", data);
    let _ = graspforge::space::import::bvh::BvhNameMap::load(&path);
});
