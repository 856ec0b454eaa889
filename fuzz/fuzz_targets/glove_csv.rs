//! Data-glove CSV through the shipped CyberGlove mapping.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

const MAPPING: &str = include_str!("../../assets/mappings/cyberglove-reach-to-grasp.json");

fuzz_target!(|data: &[u8]| {
    let path = common::file("glove.csv", data);
    let hand = graspforge::hand::Hand::embedded_default();
    let mapping = graspforge::space::import::glove::GloveMapping::parse(MAPPING, "mapping.json".as_ref())
        .expect("the shipped mapping");
    let _ = graspforge::space::import::glove::read(&path, &mapping, &hand, Some("class"));
});
