//! The answer reader and parser on any bytes: each line is kept to a bounded length, read as
//! UTF-8 (invalid bytes replaced), and parsed to stop, an option in range, or an echo of at most
//! 40 characters.
#![no_main]

#[path = "../checks.rs"]
#[allow(dead_code)]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::answer(data));
