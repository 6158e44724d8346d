//! The integration tests of `domains/file`, in one test binary (each module was a test file),
//! so that the suite links fewer executables.

mod adversarial;
mod episodes;
mod files;
mod sampled;
mod samples;
mod tabular_features;
mod words;
