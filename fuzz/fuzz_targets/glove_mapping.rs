//! Data-glove mapping files.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = graspforge::space::import::glove::GloveMapping::parse(text, "mapping.json".as_ref());
    }
});
