//! The integration tests of `domains/grid`, in one test binary (each module was a test file),
//! so that the suite links fewer executables.

mod build;
mod northward;
mod render;
