//! The JSON writer's round trip: a query record with arbitrary names and numbers serialises,
//! and parses back to the same strings and the same finite numbers (non-finite ones, which the
//! library never produces, are written as null).
#![no_main]

#[path = "../checks.rs"]
#[allow(dead_code)]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::json_round_trip(data));
