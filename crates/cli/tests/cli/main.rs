//! The integration tests of `crates/cli`, in one test binary (each module was a test file),
//! so that the suite links fewer executables.

mod common;

mod adversarial;
mod answers;
mod cli;
mod drawings;
mod fuzz_corpus;
mod ranking;
mod round_two;
mod serve;
mod shards;
