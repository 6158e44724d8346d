//! The methods by name: what each is called in the CSVs and on the command line.

use std::fmt;
use std::num::NonZeroUsize;
use std::str::FromStr;

use evoi_policy_query::{MAX_OPTIMAL_CANDIDATES, PolicyQueryError};

use crate::MethodError;

/// A query method. Its name ([`Method::name`], [`FromStr`]) is the same in the figures' CSVs,
/// on the command line and in JSON.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Method {
    /// `optimal`: the exact optimal policy query (Theorem 2), at most 18 candidates; exact for
    /// the noiseless operator (for a Boltzmann one it is improved by the settings' objective).
    Optimal,
    /// `greedy`: the greedy policy query (Eq. 6) with the configured backend.
    Greedy,
    /// `greedy-milp`: greedy with the paper's cold MILP for every step (Eq. 7).
    GreedyMilp,
    /// `greedy-qi`: greedy, then query iteration.
    GreedyQi,
    /// `best-known`: greedy, then query iteration, with an upper bound on the optimal EPU.
    BestKnown,
    /// `sampling-N`: the authors' Sampling baseline, the best of N random partitions of the
    /// candidates into k blocks.
    Sampling(NonZeroUsize),
    /// `sampling-pool-N`: our variant, the best k of the policies of N random subsets.
    SamplingPool(NonZeroUsize),
    /// `query-projection`: the trajectory query projected from the greedy query (Eq. 8); for a
    /// Boltzmann operator it is improved by the settings' objective.
    QueryProjection,
    /// `belief-change`: the trajectory query of Expected Belief Change (Eq. 10).
    BeliefChange,
    /// `disagreement`: the trajectory query of Query by Disagreement (Eq. 11).
    Disagreement,
    /// `random`: a random trajectory query.
    Random,
    /// `info-gain`: the policy query greedy in the information the answer carries about the
    /// candidate ([`evoi_policy_query::Criterion::InformationGain`]).
    InfoGain,
    /// `volume-removal`: greedy in the belief mass an answer removes.
    VolumeRemoval,
    /// `max-regret`: candidate optima whose pairs' weighted regrets sum highest.
    MaxRegret,
    /// `thompson`: the optima of candidates drawn from the belief.
    Thompson,
    /// `idrl`: greedy in the information about the return difference of the two policies most
    /// likely optimal.
    Idrl,
    /// `info-gain-paths`: the trajectory query of the most information about the candidate
    /// (the Belief Change protocol with information gain as its heuristic).
    InfoGainPaths,
    /// `volume-removal-paths`: the trajectory query of the most belief mass removed.
    VolumeRemovalPaths,
    /// `idrl-paths`: the trajectory query of the most information about the return difference.
    IdrlPaths,
}

/// Whether a method asks about policies or trajectories (written `policy` or `trajectory`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum QueryKind {
    /// k policies, each drawn along its most likely path.
    Policy,
    /// k short trajectories from one start state (needs a distance between states).
    Trajectory,
}

impl Method {
    /// Sampling with N = 10 partitions (one of the paper's two baselines).
    pub const SAMPLING_10: Method = Method::Sampling(NonZeroUsize::new(10).unwrap());
    /// Sampling with N = 50 partitions.
    pub const SAMPLING_50: Method = Method::Sampling(NonZeroUsize::new(50).unwrap());
    /// The pool variant with N = 10 subsets.
    pub const SAMPLING_POOL_10: Method = Method::SamplingPool(NonZeroUsize::new(10).unwrap());
    /// The pool variant with N = 50 subsets.
    pub const SAMPLING_POOL_50: Method = Method::SamplingPool(NonZeroUsize::new(50).unwrap());

    /// The methods listed in help texts, Python's `METHODS` and the tests: every method with a
    /// fixed name, and `sampling-N` and `sampling-pool-N` for N = 10 and 50.
    pub const LISTED: [Method; 21] = [
        Method::Optimal,
        Method::Greedy,
        Method::GreedyMilp,
        Method::GreedyQi,
        Method::BestKnown,
        Method::SAMPLING_10,
        Method::SAMPLING_50,
        Method::SAMPLING_POOL_10,
        Method::SAMPLING_POOL_50,
        Method::QueryProjection,
        Method::BeliefChange,
        Method::Disagreement,
        Method::Random,
        Method::InfoGain,
        Method::VolumeRemoval,
        Method::MaxRegret,
        Method::Thompson,
        Method::Idrl,
        Method::InfoGainPaths,
        Method::VolumeRemovalPaths,
        Method::IdrlPaths,
    ];

    /// The methods whose name is fixed ([`FromStr`] reads them by it; `sampling-N` and
    /// `sampling-pool-N` are read by their prefix).
    pub const FIXED: [Method; 17] = [
        Method::Optimal,
        Method::Greedy,
        Method::GreedyMilp,
        Method::GreedyQi,
        Method::BestKnown,
        Method::QueryProjection,
        Method::BeliefChange,
        Method::Disagreement,
        Method::Random,
        Method::InfoGain,
        Method::VolumeRemoval,
        Method::MaxRegret,
        Method::Thompson,
        Method::Idrl,
        Method::InfoGainPaths,
        Method::VolumeRemovalPaths,
        Method::IdrlPaths,
    ];

    /// The names accepted by [`FromStr`], for help texts.
    pub const NAMES: &'static str = "optimal, greedy, greedy-milp, greedy-qi, best-known, sampling-N (N >= 1, \
         for example sampling-50), sampling-pool-N, query-projection, belief-change, disagreement, random, info-gain, volume-removal, \
         max-regret, thompson, idrl, info-gain-paths, volume-removal-paths, idrl-paths";

    /// The authors' Sampling baseline with 1 to [`evoi_policy_query::MAX_SAMPLING_SAMPLES`] partitions.
    pub fn sampling(samples: usize) -> Result<Self, MethodError> {
        checked_samples(samples).map(Method::Sampling)
    }

    /// The pool variant of Sampling with 1 to [`evoi_policy_query::MAX_SAMPLING_SAMPLES`] subsets.
    pub fn sampling_pool(samples: usize) -> Result<Self, MethodError> {
        checked_samples(samples).map(Method::SamplingPool)
    }

    /// The method's name.
    pub fn name(&self) -> String {
        match self {
            Method::Sampling(n) => format!("sampling-{n}"),
            Method::SamplingPool(n) => format!("sampling-pool-{n}"),
            other => other.fixed_name().to_string(),
        }
    }

    fn fixed_name(&self) -> &'static str {
        match self {
            Method::Optimal => "optimal",
            Method::Greedy => "greedy",
            Method::GreedyMilp => "greedy-milp",
            Method::GreedyQi => "greedy-qi",
            Method::BestKnown => "best-known",
            Method::Sampling(_) => "sampling-N",
            Method::SamplingPool(_) => "sampling-pool-N",
            Method::QueryProjection => "query-projection",
            Method::BeliefChange => "belief-change",
            Method::Disagreement => "disagreement",
            Method::Random => "random",
            Method::InfoGain => "info-gain",
            Method::VolumeRemoval => "volume-removal",
            Method::MaxRegret => "max-regret",
            Method::Thompson => "thompson",
            Method::Idrl => "idrl",
            Method::InfoGainPaths => "info-gain-paths",
            Method::VolumeRemovalPaths => "volume-removal-paths",
            Method::IdrlPaths => "idrl-paths",
        }
    }

    /// The criterion a criterion method chooses by (none for the EVOI-based methods and the
    /// baselines).
    pub fn criterion(&self) -> Option<evoi_policy_query::Criterion> {
        use evoi_policy_query::Criterion;
        Some(match self {
            Method::InfoGain | Method::InfoGainPaths => Criterion::InformationGain,
            Method::VolumeRemoval | Method::VolumeRemovalPaths => Criterion::VolumeRemoval,
            Method::MaxRegret => Criterion::MaxRegret,
            Method::Thompson => Criterion::Thompson,
            Method::Idrl | Method::IdrlPaths => Criterion::ReturnDifference,
            _ => return None,
        })
    }

    /// Whether it asks about policies or trajectories.
    pub fn kind(&self) -> QueryKind {
        match self {
            Method::QueryProjection
            | Method::BeliefChange
            | Method::Disagreement
            | Method::Random
            | Method::InfoGainPaths
            | Method::VolumeRemovalPaths
            | Method::IdrlPaths => QueryKind::Trajectory,
            _ => QueryKind::Policy,
        }
    }

    /// Whether this build runs the method: `greedy-milp` needs the cargo feature `milp`.
    pub fn is_built(&self) -> bool {
        *self != Method::GreedyMilp || cfg!(feature = "milp")
    }

    /// Refuses a method this build leaves out, naming the feature that builds it.
    pub fn check_built(&self) -> Result<(), MethodError> {
        if self.is_built() {
            return Ok(());
        }
        Err(MethodError::PolicyQuery(PolicyQueryError::FeatureOff { what: "greedy-milp", feature: "milp" }))
    }

    /// Refuses a method that cannot serve `n` candidates (`optimal` past
    /// [`MAX_OPTIMAL_CANDIDATES`]), naming the methods that can.
    pub fn check_candidates(&self, n: usize) -> Result<(), MethodError> {
        if *self == Method::Optimal && n > MAX_OPTIMAL_CANDIDATES {
            return Err(MethodError::PolicyQuery(PolicyQueryError::TooManyCandidates {
                method: "optimal",
                n,
                max: MAX_OPTIMAL_CANDIDATES,
                instead: "best-known (greedy, then query iteration, with an upper bound on the optimum and the gap) or greedy",
            }));
        }
        Ok(())
    }

    /// Whether its queries are certified: an upper bound on the EPU of every k-option policy
    /// query comes with them.
    pub fn has_bound(&self) -> bool {
        matches!(self, Method::Optimal | Method::Greedy | Method::GreedyMilp | Method::BestKnown)
    }
}

/// 1 to [`evoi_policy_query::MAX_SAMPLING_SAMPLES`] samples, checked when the method is named (by the baselines'
/// own check, which they run again).
fn checked_samples(samples: usize) -> Result<NonZeroUsize, MethodError> {
    let n = NonZeroUsize::new(samples).ok_or(MethodError::NoSamples)?;
    evoi_policy_query::check_samples(samples)?;
    Ok(n)
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl FromStr for Method {
    type Err = MethodError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        // One spelling per method: `sampling-10`, not `sampling-010` or `sampling-+10`.
        let count = |count: &str| match count.parse::<usize>() {
            Ok(n) if n.to_string() == count => Ok(n),
            _ => Err(MethodError::Unknown { name: s.to_string() }),
        };
        if let Some(n) = s.strip_prefix("sampling-pool-") {
            return Method::sampling_pool(count(n)?);
        }
        if let Some(n) = s.strip_prefix("sampling-") {
            return Method::sampling(count(n)?);
        }
        Method::FIXED
            .into_iter()
            .find(|m| m.fixed_name() == s)
            .ok_or_else(|| MethodError::Unknown { name: s.to_string() })
    }
}

impl serde::Serialize for Method {
    /// By its name, as the CSVs and the command line write it.
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(&self.name())
    }
}

impl<'de> serde::Deserialize<'de> for Method {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        String::deserialize(deserializer)?.parse().map_err(serde::de::Error::custom)
    }
}
