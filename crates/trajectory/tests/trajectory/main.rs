//! The integration tests of `crates/trajectory`, in one test binary (each module was a test file),
//! so that the suite links fewer executables.

mod driving_illustration;
mod properties;
mod starts;
