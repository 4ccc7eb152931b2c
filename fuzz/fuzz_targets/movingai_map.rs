//! Moving AI `.map` text: any input is a map or an error naming the file and line.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Err(e) = maps::movingai::parse_map(text, Path::new("fuzz.map")) {
            assert!(e.to_string().starts_with("fuzz.map:"), "{e}");
        }
    }
});
