//! The integration tests of `crates/query`, in one test binary (each module was a test file),
//! so that the suite links fewer executables.

mod criteria;
mod digest;
mod hand_computed;
mod joint;
mod optima;
mod properties;
mod ranking;
mod summary;
