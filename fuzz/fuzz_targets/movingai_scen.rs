//! Moving AI `.scen` text: any input is a scenario list or an error naming the file and line.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Err(e) = maps::movingai::parse_scenarios(text, Path::new("fuzz.scen")) {
            assert!(e.to_string().starts_with("fuzz.scen:"), "{e}");
        }
    }
});
