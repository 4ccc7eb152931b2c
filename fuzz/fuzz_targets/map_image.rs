//! PGM and PNG bytes: any input is a grid of a size the planner accepts, or an error naming
//! the file; never a panic or an allocation the size limits forbid.
#![no_main]

use libfuzzer_sys::fuzz_target;
use maps::rosmap::{Thresholds, Unknown, image_bytes_grid};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz.pgm");
    match image_bytes_grid(data, path, Thresholds::default(), Unknown::Blocked) {
        Ok(grid) => {
            assert!(u64::from(grid.width()) * u64::from(grid.height()) <= search::grid::MAX_CELLS)
        }
        Err(e) => assert!(e.to_string().starts_with("fuzz.pgm"), "{e}"),
    }
});
