//! The statistics of a study: 95% intervals of a mean over independent units (Student's t, or a
//! seeded percentile bootstrap), and the Wilcoxon signed-rank test of paired differences.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use statrs::distribution::{ContinuousCDF, Normal, StudentsT};

use crate::interval::mean_sd;

/// How an interval is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum IntervalKind {
    /// mean +- t(0.975, u - 1) sd / sqrt(u) over u units: exact for normal units, and honest for
    /// few of them (t(0.975, 4) = 2.78, against the normal 1.96).
    #[default]
    StudentT,
    /// The 2.5% and 97.5% quantiles of the means of [`BOOTSTRAP_RESAMPLES`] resamples of the
    /// units with replacement, drawn from a ChaCha8 stream of the study's seed.
    Bootstrap,
}

impl IntervalKind {
    /// The name the CSV and `--interval` use: `t` or `bootstrap`.
    pub fn name(self) -> &'static str {
        match self {
            IntervalKind::StudentT => "t",
            IntervalKind::Bootstrap => "bootstrap",
        }
    }
}

impl std::str::FromStr for IntervalKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "t" => Ok(IntervalKind::StudentT),
            "bootstrap" => Ok(IntervalKind::Bootstrap),
            other => Err(format!("{other:?}: expected t or bootstrap")),
        }
    }
}

/// Resamples of a bootstrap interval.
pub const BOOTSTRAP_RESAMPLES: usize = 2000;

/// A mean over independent units and its 95% interval (`None` for fewer than 2 units, which
/// give no interval).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// The mean.
    pub mean: f64,
    /// Lower and upper ends.
    pub bounds: Option<(f64, f64)>,
    /// The independent units it is over.
    pub units: usize,
}

/// The mean of `xs` (one value per independent unit) and its 95% interval; `seed` is the
/// bootstrap's stream (unused by the t interval).
pub fn interval(xs: &[f64], kind: IntervalKind, seed: u64) -> Interval {
    let units = xs.len();
    let (mean, sd) = mean_sd(xs);
    if units < 2 {
        return Interval { mean, bounds: None, units };
    }
    let bounds = match kind {
        IntervalKind::StudentT => {
            let n = units as f64;
            let t = StudentsT::new(0.0, 1.0, n - 1.0).map_or(f64::NAN, |d| d.inverse_cdf(0.975));
            let half = t * sd / n.sqrt();
            (mean - half, mean + half)
        }
        IntervalKind::Bootstrap => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut means: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
                .map(|_| (0..units).map(|_| xs[rng.random_range(0..units)]).sum::<f64>() / units as f64)
                .collect();
            means.sort_by(f64::total_cmp);
            let at = |q: f64| means[(q * (BOOTSTRAP_RESAMPLES - 1) as f64).round() as usize];
            (at(0.025), at(0.975))
        }
    };
    Interval { mean, bounds: Some(bounds), units }
}

/// The Wilcoxon signed-rank test of paired differences: how their signed ranks lean, and the
/// two-sided p-value of "the differences are symmetric about 0".
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignedRank {
    /// Differences not counted as 0.
    pub nonzero: usize,
    /// The sum of the ranks of positive differences minus that of negative ones (midranks for
    /// ties): > 0 when the first of the pair tends to be larger.
    pub lean: f64,
    /// The two-sided p-value (1 when every difference is 0): exact for at most
    /// [`EXACT_RANKS`] nonzero differences, otherwise the normal approximation with the tie
    /// correction.
    pub p: f64,
}

/// Up to this many nonzero differences the signed-rank p-value is exact (the null distribution
/// of the rank sum by dynamic programming over doubled midranks, in O(u^3) time).
pub const EXACT_RANKS: usize = 200;

/// The signed-rank test of `differences`; those within `zero` of 0 count as 0 and are dropped
/// (Wilcoxon's rule).
pub fn signed_rank(differences: &[f64], zero: f64) -> SignedRank {
    let mut d: Vec<f64> = differences.iter().copied().filter(|x| x.abs() > zero).collect();
    let u = d.len();
    if u == 0 {
        return SignedRank { nonzero: 0, lean: 0.0, p: 1.0 };
    }
    d.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    // Doubled midranks: a tie over ranks i+1..=j has rank (i + 1 + j) / 2, doubled i + 1 + j.
    let mut doubled = vec![0usize; u];
    let mut ties = 0.0; // sum of t^3 - t over tie groups
    let mut i = 0;
    while i < u {
        let mut j = i + 1;
        while j < u && d[j].abs() == d[i].abs() {
            j += 1;
        }
        doubled[i..j].iter_mut().for_each(|r| *r = i + 1 + j);
        let t = (j - i) as f64;
        ties += t * t * t - t;
        i = j;
    }
    let plus: usize = d.iter().zip(&doubled).filter(|(x, _)| **x > 0.0).map(|(_, r)| r).sum();
    let total: usize = doubled.iter().sum();
    let lean = (2.0 * plus as f64 - total as f64) / 2.0;
    let p = if u <= EXACT_RANKS {
        // P(W = w) for the doubled positive rank sum W under random signs.
        let mut dist = vec![0.0f64; total + 1];
        dist[0] = 1.0;
        let mut reach = 0;
        for &r in &doubled {
            for w in (0..=reach).rev() {
                let half = dist[w] / 2.0;
                dist[w] = half;
                dist[w + r] += half;
            }
            reach += r;
        }
        let low: f64 = dist[..=plus].iter().sum();
        let high: f64 = dist[plus..].iter().sum();
        (2.0 * low.min(high)).min(1.0)
    } else {
        let n = u as f64;
        let mean = n * (n + 1.0) / 4.0;
        let var = n * (n + 1.0) * (2.0 * n + 1.0) / 24.0 - ties / 48.0;
        let w = plus as f64 / 2.0;
        // Continuity correction of one half towards the mean.
        let z = ((w - mean).abs() - 0.5).max(0.0) / var.sqrt();
        (2.0 * (1.0 - Normal::standard().cdf(z))).min(1.0)
    };
    SignedRank { nonzero: u, lean, p }
}
