//! The domain-file loader on any text read as JSON: a model or a typed error, never a panic,
//! an abort or a hang.
#![no_main]

#[path = "../checks.rs"]
#[allow(dead_code)]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::domain_file_json(data));
