//! Rigged glTF hands (`--hand rig.glb`): skin, joints, names.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let path = common::file("hand.glb", data);
    let _ = graspforge::hand::gltf_hand::GltfHand::load(&path, None);
});
