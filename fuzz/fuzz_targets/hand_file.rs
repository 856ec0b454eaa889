//! Hand files (JSON).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = graspforge::hand::Hand::from_json(text, "hand.json".as_ref());
    }
});
