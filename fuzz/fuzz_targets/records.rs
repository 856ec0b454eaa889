//! Grasp records (JSON Lines) as eval, render and export read them.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let path = common::file("grasps.jsonl", data);
    if let Ok(records) = graspforge::io::read_records(&path) {
        for (_, r) in records {
            let _ = r.posture();
        }
    }
});
