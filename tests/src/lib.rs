//! Cross-crate integration tests live under `tests/tests/`; the README's Rust example is this
//! crate's doc test, so that it is compiled and run as written.
#![doc = include_str!("../../README.md")]
