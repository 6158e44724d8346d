//! Project task runner.
fn main() {}
