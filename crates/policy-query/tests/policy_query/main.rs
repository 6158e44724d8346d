//! The integration tests of `crates/policy-query`, in one test binary (each module was a test file),
//! so that the suite links fewer executables.

mod common;

mod ascent;
mod auto;
mod criteria;
mod hand_built;
mod many_candidates;
mod properties;
mod sampling;
