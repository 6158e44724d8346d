//! A study's summary over its independent units: per method and round the mean regret with its
//! interval, and per pair of methods the paired difference with its interval and signed-rank
//! test. A truth's sessions that every seed repeats count once.

use evoi_methods::Method;
use evoi_query::derived_seed;

use crate::stats::{Interval, IntervalKind, SignedRank, interval, signed_rank};
use crate::{SimulateOptions, SimulatedRound};

/// What a method's intervals are over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    /// The true candidates: no seed changed any of the method's sessions (a noiseless operator
    /// and a method without draws), so the seeds' copies count once.
    Truth,
    /// The sessions, one per (truth, seed): some seed changed a session.
    Session,
}

impl Unit {
    /// The name the CSV uses: `truth` or `session`.
    pub fn name(self) -> &'static str {
        match self {
            Unit::Truth => "truth",
            Unit::Session => "session",
        }
    }

    /// `count` units in words: "5 truth candidates", "50 sessions".
    pub fn count(self, count: usize) -> String {
        match (self, count) {
            (Unit::Truth, 1) => "1 truth candidate".into(),
            (Unit::Truth, c) => format!("{c} truth candidates"),
            (Unit::Session, 1) => "1 session".into(),
            (Unit::Session, c) => format!("{c} sessions"),
        }
    }
}

/// One method's mean regret after `round` answers.
#[derive(Debug, Clone, PartialEq)]
pub struct CurvePoint {
    /// The method.
    pub method: Method,
    /// Answers given.
    pub round: usize,
    /// What the interval is over.
    pub unit: Unit,
    /// The mean regret and its interval.
    pub regret: Interval,
}

/// A pair of methods after `round` answers: the regret of `first` minus that of `second`, unit
/// by unit (the same truth, and the same seed where seeds count).
#[derive(Debug, Clone, PartialEq)]
pub struct PairedPoint {
    /// The first method.
    pub first: Method,
    /// The second method.
    pub second: Method,
    /// Answers given.
    pub round: usize,
    /// Truths when neither method's seeds changed a session, else sessions.
    pub unit: Unit,
    /// The mean difference and its interval.
    pub difference: Interval,
    /// The signed-rank test of the differences.
    pub test: SignedRank,
}

/// The level of the paired test's verdict.
pub const SIGNIFICANCE: f64 = 0.05;

impl PairedPoint {
    /// The method with the lower regret when the test rejects "no difference" at
    /// [`SIGNIFICANCE`], or `None`: the data cannot tell.
    pub fn better(&self) -> Option<Method> {
        (self.test.p < SIGNIFICANCE && self.test.lean != 0.0).then_some(if self.test.lean < 0.0 {
            self.first
        } else {
            self.second
        })
    }
}

/// A study's summary.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// How the intervals were computed.
    pub kind: IntervalKind,
    /// Per method (in the study's order), round by round.
    pub curves: Vec<Vec<CurvePoint>>,
    /// Per pair of methods (i < j in the study's order), round by round.
    pub paired: Vec<Vec<PairedPoint>>,
}

/// One method's sessions: `regret[truth index][seed][round]`.
struct Sessions {
    regret: Vec<Vec<Vec<f64>>>,
    unit: Unit,
}

impl Sessions {
    /// The values after `round` answers, one per unit (seed 0's for truths).
    fn at(&self, round: usize, unit: Unit) -> Vec<f64> {
        match unit {
            Unit::Truth => self.regret.iter().map(|seeds| seeds[0][round]).collect(),
            Unit::Session => {
                self.regret.iter().flat_map(|seeds| seeds.iter().map(move |s| s[round])).collect()
            }
        }
    }
}

/// Groups `rows` (in [`crate::simulate`]'s order: method, truth, seed, round) by method.
fn sessions(rows: &[SimulatedRound], options: &SimulateOptions) -> Vec<Sessions> {
    let per_session = options.session.rounds + 1;
    let per_method = options.truths.len() * options.seeds * per_session;
    if per_method == 0 {
        return Vec::new();
    }
    rows.chunks(per_method)
        .map(|method| {
            let regret: Vec<Vec<Vec<f64>>> = method
                .chunks(options.seeds * per_session)
                .map(|truth| {
                    truth.chunks(per_session).map(|s| s.iter().map(|r| r.regret).collect()).collect()
                })
                .collect();
            // The seeds change nothing when every truth's sessions agree to the last bit, in
            // belief as in regret.
            let same = method.chunks(options.seeds * per_session).all(|truth| {
                let first = &truth[..per_session];
                truth.chunks(per_session).all(|s| {
                    s.iter().zip(first).all(|(a, b)| {
                        a.regret.to_bits() == b.regret.to_bits()
                            && a.belief_on_truth.to_bits() == b.belief_on_truth.to_bits()
                    })
                })
            });
            Sessions { regret, unit: if same { Unit::Truth } else { Unit::Session } }
        })
        .collect()
}

/// The summary of a study's rows (as [`crate::simulate`] returns them for `options`): intervals
/// of `kind` over each method's independent units, and
/// the paired comparison of every two methods. Bootstrap draws come from ChaCha8 streams of
/// `options.seed`, one per (method or pair, round), so the summary is the same at any thread
/// count.
pub fn summarise(rows: &[SimulatedRound], options: &SimulateOptions, kind: IntervalKind) -> Summary {
    let methods = sessions(rows, options);
    let rounds = options.session.rounds;
    // Differences within 1e-12 of the largest regret count as ties at 0.
    let zero = 1e-12 * rows.iter().fold(0.0f64, |m, r| m.max(r.regret.abs()));
    let stream =
        |slot: usize, round: usize| derived_seed(derived_seed(options.seed, slot as u64), round as u64);
    let curves = methods
        .iter()
        .zip(&options.methods)
        .enumerate()
        .map(|(i, (s, &method))| {
            (0..=rounds)
                .map(|round| CurvePoint {
                    method,
                    round,
                    unit: s.unit,
                    regret: interval(&s.at(round, s.unit), kind, stream(i, round)),
                })
                .collect()
        })
        .collect();
    let mut paired = Vec::new();
    let m = methods.len();
    for i in 0..m {
        for j in i + 1..m {
            let unit = if methods[i].unit == Unit::Truth && methods[j].unit == Unit::Truth {
                Unit::Truth
            } else {
                Unit::Session
            };
            let slot = m + i * m + j;
            paired.push(
                (0..=rounds)
                    .map(|round| {
                        let d: Vec<f64> = methods[i]
                            .at(round, unit)
                            .iter()
                            .zip(methods[j].at(round, unit))
                            .map(|(a, b)| a - b)
                            .collect();
                        PairedPoint {
                            first: options.methods[i],
                            second: options.methods[j],
                            round,
                            unit,
                            difference: interval(&d, kind, stream(slot, round)),
                            test: signed_rank(&d, zero),
                        }
                    })
                    .collect(),
            );
        }
    }
    Summary { kind, curves, paired }
}
