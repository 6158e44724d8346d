//! Simulated-user studies (`evoi simulate`): each true candidate in turn answers R rounds of each
//! method's questions over S seeds, through the elicitation session every front end uses; the
//! regret of the robot's plan and the belief on the truth are recorded per round, in parallel
//! and deterministically (the same rows for any number of threads), written as CSV and SVG,
//! and summarised over the independent units (the truths when no seed changes a session, else
//! the sessions) with paired comparisons of every two methods.
//!
//! ```
//! use evoi_methods::Method;
//! use evoi_rock::{RewardSetting, RockConfig};
//! use evoi_session::SessionSettings;
//! use evoi_study::{SimulateOptions, simulate};
//! let (domain, _) = RockConfig::paper(3, RewardSetting::One).domain(5).unwrap();
//! let session = SessionSettings { k: 2, rounds: 2, ..SessionSettings::with_method(Method::Greedy) };
//! let options = SimulateOptions { session, methods: vec![Method::Greedy], seeds: 1, seed: 0, truths: vec![0, 1, 2] };
//! let rows = simulate(&domain, &options, 2, &|| ()).unwrap();
//! // One row per truth and round, round 0 before any question; regret never grows here.
//! assert_eq!(rows.len(), 3 * 3);
//! for truth in 0..3 {
//!     let r: Vec<f64> = rows.iter().filter(|r| r.truth == truth).map(|r| r.regret).collect();
//!     assert!(r[2] <= r[0] + 1e-12, "{r:?}");
//! }
//! ```

mod interval;
mod output;
mod plot;
mod run;
mod shard;
mod stats;
mod summary;

pub use interval::MeanCi;
pub use output::{
    PAIRED_HEADER, SIMULATE_HEADER, SUMMARY_HEADER, StudyFiles, check_study_dir, paired_csv, summary_csv,
    to_csv,
};
pub use plot::{PALETTE, to_svg};
pub use run::{
    DEFAULT_METHODS, DEFAULT_SEEDS, MAX_ROWS, MAX_SESSIONS, MAX_THREADS, SimulateOptions, SimulatedRound,
    simulate, simulate_shard,
};
pub use shard::{
    MAX_SHARDS, SHARD_HEADER, Shard, merge_shard_texts, merge_shards, shard_csv, study_key, write_shard,
};
pub use stats::{
    BOOTSTRAP_RESAMPLES, EXACT_RANKS, Interval, IntervalKind, SignedRank, interval, signed_rank,
};
pub use summary::{CurvePoint, PairedPoint, SIGNIFICANCE, Summary, Unit, summarise};

use evoi_methods::Method;

/// What can go wrong in a study.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// Options that describe no study.
    #[error("{0}")]
    Options(String),
    /// A study past the size limits ([`MAX_SESSIONS`], [`MAX_ROWS`], [`MAX_THREADS`]).
    #[error("{0}")]
    TooLarge(String),
    /// The model's candidates could not be solved before the sessions.
    #[error("{0}")]
    Model(Box<evoi_session::SessionError>),
    /// A session failed.
    #[error("{method}, candidate {truth}, seed {seed}: {error}")]
    Session {
        /// The method.
        method: Method,
        /// The true candidate.
        truth: usize,
        /// The session's seed.
        seed: u64,
        /// What failed.
        error: Box<evoi_session::SessionError>,
    },
    /// A file that is not a study's, where a study would write.
    #[error("{path}: exists and was not written by evoi simulate; not replacing it")]
    NotOurs {
        /// The file.
        path: String,
    },
    /// Writing a file failed.
    #[error("{path}: {message}")]
    Write {
        /// The file.
        path: String,
        /// Why.
        message: String,
    },
    /// Drawing the plot failed.
    #[error("plotting: {0}")]
    Plot(String),
}

impl From<evoi_session::SessionError> for StudyError {
    fn from(e: evoi_session::SessionError) -> Self {
        StudyError::Model(Box::new(e))
    }
}
