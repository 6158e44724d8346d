//! The domain-file loader on any text: a model or a typed error, never a panic, an abort or a
//! hang (the size budget bounds what an accepted file may cost).
#![no_main]

#[path = "../checks.rs"]
#[allow(dead_code)]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::domain_file(data));
