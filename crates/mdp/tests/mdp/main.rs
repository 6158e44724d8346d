//! The integration tests of `crates/mdp`, in one test binary (each module was a test file),
//! so that the suite links fewer executables.

mod backward_induction;
mod hand_computed;
mod lanes;
mod linear_rewards;
mod pack;
mod properties;
mod validation;
