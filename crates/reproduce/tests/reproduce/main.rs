//! The integration tests of `crates/reproduce`, in one test binary (each module was a test file),
//! so that the suite links fewer executables.

mod claims;
mod end_to_end;
mod scale;
