//! The server's request head parser and its answer route on any bytes: a head, a 4xx, or a JSON
//! answer below 500; never a panic.
#![no_main]

#[path = "../checks.rs"]
#[allow(dead_code)]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::serve_request(data));
