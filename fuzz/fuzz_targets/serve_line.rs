//! `twinstar serve`'s query lines: any bytes give lines of at most `MAX_LINE` bytes, and each
//! line a query or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use maps::queries::{Line, MAX_LINE, parse_query, read_line};

fuzz_target!(|data: &[u8]| {
    let mut input = std::io::BufReader::with_capacity(64, data);
    while let Some(line) = read_line(&mut input).expect("reading memory does not fail") {
        if let Line::Text(text) = line {
            assert!(text.len() <= MAX_LINE);
            if let Err(e) = parse_query(&text) {
                // An error repeats at most a short prefix of the line.
                assert!(e.to_string().len() < 200, "{e}");
            }
        }
    }
});
