//! map_server YAML text: any input is checked metadata or an error naming the file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        match maps::rosmap::parse_ros_yaml(text, Path::new("fuzz.yaml")) {
            Ok(meta) => assert!(meta.resolution > 0.0 && meta.resolution.is_finite()),
            Err(e) => assert!(e.to_string().starts_with("fuzz.yaml:"), "{e}"),
        }
    }
});
