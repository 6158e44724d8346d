//! HiGHS's options: time limit, MIP gap, threads, seed and output, checked when set.

use std::num::NonZeroU32;
use std::time::Duration;

use crate::LpError;

/// HiGHS options. Output is off and HiGHS runs on one thread unless asked otherwise.
///
/// HiGHS keeps one thread scheduler per OS thread, sized by the first solve on it: keep
/// `threads` the same for every solve on a thread, and parallelise across models instead.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverOptions {
    pub(crate) time_limit: Option<Duration>,
    pub(crate) mip_rel_gap: Option<f64>,
    pub(crate) threads: NonZeroU32,
    pub(crate) seed: Option<u32>,
    pub(crate) output: bool,
}

impl Default for SolverOptions {
    fn default() -> Self {
        Self { time_limit: None, mip_rel_gap: None, threads: NonZeroU32::MIN, seed: None, output: false }
    }
}

impl SolverOptions {
    /// Stops the solve after `limit` wall-clock time; the outcome then has status
    /// [`crate::SolveStatus::TimeLimit`] and the incumbent, if any. Makes results run-dependent.
    pub fn with_time_limit(mut self, limit: Duration) -> Result<Self, LpError> {
        if limit.is_zero() {
            return Err(LpError::InvalidOption {
                option: "time_limit",
                value: format!("{} s", limit.as_secs_f64()),
                expected: "expected a positive duration",
            });
        }
        self.time_limit = Some(limit);
        Ok(self)
    }

    /// Relative MIP gap at which branch and bound stops (HiGHS's default is 1e-4); when set,
    /// it alone decides (HiGHS's absolute gap, 1e-6 in the objective's unit, is set to 0).
    pub fn with_mip_rel_gap(mut self, gap: f64) -> Result<Self, LpError> {
        if !(gap.is_finite() && gap >= 0.0) {
            return Err(LpError::InvalidOption {
                option: "mip_rel_gap",
                value: format!("{gap:?}"),
                expected: "expected a finite number >= 0",
            });
        }
        self.mip_rel_gap = Some(gap);
        Ok(self)
    }

    /// Number of HiGHS threads (default 1).
    pub fn with_threads(mut self, threads: NonZeroU32) -> Self {
        self.threads = threads;
        self
    }

    /// HiGHS's random seed.
    pub fn with_seed(mut self, seed: u32) -> Self {
        self.seed = Some(seed);
        self
    }

    /// Whether HiGHS prints its log (default: no).
    pub fn with_output(mut self, output: bool) -> Self {
        self.output = output;
        self
    }

    /// The time limit, if any.
    pub fn time_limit(&self) -> Option<Duration> {
        self.time_limit
    }
}
