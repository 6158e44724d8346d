//! Rewards over state-action pairs, and sets of candidate rewards stored as one matrix.

use faer::Mat;

use crate::features::{Features, Weights};
use crate::{ActionId, Mdp, MdpError, Occupancy, StateId};

/// A reward r(s, a), one finite number per state-action pair (index [`Mdp::pair`]).
///
/// Terminal states have no actions, so the entries of their pairs are never collected.
#[derive(Debug, Clone, PartialEq)]
pub struct Reward {
    values: Vec<f64>,
    /// max |r(s, a)|: the unit of the solvers' relative tie tolerance.
    scale: f64,
}

/// The largest reward magnitude any model accepts, |r(s, a)| <= 1e150 (a domain file, Python's
/// arrays, a linear reward's Phi w): values summed over any horizon the models allow stay far
/// from overflow, where 1e308 would give infinite values and no error.
pub const MAX_REWARD: f64 = 1e150;

/// The most reward entries (candidates x state-action pairs) a set may hold: 2^28 (2 GiB).
pub const MAX_REWARD_ENTRIES: usize = 1 << 28;

/// Checks `candidates` dense rewards over the pairs of `mdp` against [`MAX_REWARD_ENTRIES`],
/// before they are built.
pub fn check_reward_size(mdp: &Mdp, candidates: usize) -> Result<(), MdpError> {
    let count = mdp.num_pairs() as u128 * candidates as u128;
    if count > MAX_REWARD_ENTRIES as u128 {
        return Err(MdpError::TooLarge {
            what: "reward entries (candidates x pairs)",
            count,
            max: MAX_REWARD_ENTRIES as u128,
        });
    }
    Ok(())
}

fn scale_of(values: &[f64]) -> f64 {
    values.iter().fold(0.0_f64, |m, v| m.max(v.abs()))
}

impl Reward {
    /// A reward from one value per state-action pair. For a finite-horizon model, one value per
    /// pair of the original model is also accepted and repeated in every layer.
    pub fn new(mdp: &Mdp, values: Vec<f64>) -> Result<Self, MdpError> {
        let values = expand(mdp, values, mdp.num_actions(), "reward")?;
        check_finite(&values, "reward of pair")?;
        Ok(Self { scale: scale_of(&values), values })
    }

    /// A reward of states: `values[s]` is collected on occupying a non-terminal state s,
    /// whatever the action, and on arriving at a terminal state s (which has no actions): a
    /// goal's reward is collected by the move that reaches it ([`arrival_values`]). For a
    /// finite-horizon model, values of the original states are also accepted.
    pub fn from_state_values(mdp: &Mdp, values: &[f64]) -> Result<Self, MdpError> {
        check_finite(values, "reward of state")?;
        Self::new(mdp, arrival_values(mdp, values)?)
    }

    /// An empty buffer for [`RewardSet::weighted_sum_into`], which sizes it.
    pub fn buffer() -> Self {
        Self { values: Vec::new(), scale: 0.0 }
    }

    /// The reward of every pair.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The largest magnitude of any entry, max |r(s, a)|: two Q-values tie when they differ by
    /// at most [`crate::TIE_TOLERANCE`] times the larger of this and their own magnitude, so
    /// solutions do not change when a reward is scaled.
    pub fn scale(&self) -> f64 {
        self.scale
    }

    /// -r into `out`, as `0 - r(s, a)`: bit for bit what [`RewardSet::one_into`] gives for
    /// weight -1 when `self` is its weight-1 reward (a negation is exact, and a zero stays +0 as
    /// `0 + (-1) x` makes it), without forming the reward again.
    pub fn negated_into(&self, out: &mut Reward) {
        out.values.clear();
        out.values.extend(self.values.iter().map(|&r| 0.0 - r));
        out.scale = self.scale;
    }

    /// Number of pairs.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether there are no pairs (never, for a reward of a valid model).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    pub(crate) fn check_len(&self, mdp: &Mdp) -> Result<(), MdpError> {
        check_len(self.values.len(), mdp.num_pairs(), "reward")
    }
}

pub(crate) fn check_len(got: usize, expected: usize, what: &'static str) -> Result<(), MdpError> {
    if got == expected { Ok(()) } else { Err(MdpError::Length { what, got, expected }) }
}

/// Every value finite and at most [`MAX_REWARD`] in magnitude.
fn check_finite(values: &[f64], context: &str) -> Result<(), MdpError> {
    match values.iter().position(|v| !v.is_finite() || v.abs() > MAX_REWARD) {
        Some(i) if values[i].is_finite() => {
            Err(MdpError::RewardTooLarge { context: format!("{context} {i}"), value: values[i] })
        }
        Some(i) => Err(MdpError::NotFinite { context: format!("{context} {i}"), value: values[i] }),
        None => Ok(()),
    }
}

/// State values as pair values: per pair (s, a) of a non-terminal state, `values[s]` plus the
/// value of every terminal state t the move may reach, times its probability P(t | s, a). A
/// terminal state has no actions, so this is how its value is collected: on arrival. `values`
/// has one entry per state, or under a finite horizon one per original state (then the result
/// has one entry per original pair, repeated in every layer by [`Reward::new`]); under a finite
/// horizon the terminal states are those the user named, not the end of the horizon. Costs one
/// pass over the transitions.
pub fn arrival_values(mdp: &Mdp, values: &[f64]) -> Result<Vec<f64>, MdpError> {
    let actions = mdp.num_actions();
    let base = mdp.horizon().map_or(mdp.num_states(), |h| h.base_states);
    let per_layer = values.len() == base && base != mdp.num_states();
    if values.len() != mdp.num_states() && !per_layer {
        return Err(MdpError::Length { what: "state reward", got: values.len(), expected: mdp.num_states() });
    }
    // The states of layer 0 are the original ones, in order; a state is one the user named
    // terminal when its original state is terminal in layer 0.
    let original = |t: usize| if base == 0 { t } else { t % base };
    let named_terminal = |t: usize| mdp.is_terminal(StateId::from_usize(original(t)));
    let index = |t: usize| if per_layer { original(t) } else { t };
    let mut out = vec![0.0; values.len() * actions];
    for s in (0..values.len()).filter(|&s| !mdp.is_terminal(StateId::from_usize(s))) {
        for a in 0..actions {
            let (succ, probs) = mdp.successors(StateId::from_usize(s), ActionId::new(a as u32));
            let arrival: f64 = succ
                .iter()
                .zip(probs)
                .filter(|&(&t, _)| named_terminal(t as usize))
                .map(|(&t, &p)| p * values[index(t as usize)])
                .sum();
            out[s * actions + a] = values[s] + arrival;
        }
    }
    Ok(out)
}

/// Repeats per-layer values over the layers of a finite-horizon model.
fn expand(mdp: &Mdp, values: Vec<f64>, per_state: usize, what: &'static str) -> Result<Vec<f64>, MdpError> {
    let full = mdp.num_states() * per_state;
    if values.len() == full {
        return Ok(values);
    }
    match mdp.horizon() {
        Some(h) if values.len() == h.base_states * per_state => {
            Ok(values.iter().copied().cycle().take(full).collect())
        }
        _ => Err(MdpError::Length { what, got: values.len(), expected: full }),
    }
}

/// n candidate rewards behind one interface, in one of two forms:
/// - dense: the columns of one pairs-by-n matrix, so that the values of a policy under all of
///   them are one matrix-vector product with its occupancy measure (8 n pairs bytes);
/// - linear: r_j = Phi w_j for a sparse feature matrix Phi and n weight vectors, so that the
///   values are W^T (x^T Phi) and a weighted sum is Phi (W c) (O(nnz(Phi) + d n) bytes).
///
/// Every method gives the same numbers for both forms up to the order of the sums.
#[derive(Debug, Clone)]
pub struct RewardSet {
    storage: Storage,
    /// Pairs of the model.
    pairs: usize,
}

#[derive(Debug, Clone)]
enum Storage {
    Dense {
        matrix: Mat<f64>,
        /// The same numbers pair by pair (`by_pair[p * n + j]`), built on the first call of
        /// [`RewardSet::values_sparse`].
        by_pair: std::sync::OnceLock<Vec<f64>>,
    },
    Linear {
        features: Features,
        weights: Weights,
    },
}

impl RewardSet {
    /// Stacks rewards of one model (the dense form). Fails on an empty list or rewards of
    /// different lengths.
    pub fn new(mdp: &Mdp, rewards: &[Reward]) -> Result<Self, MdpError> {
        if rewards.is_empty() {
            return Err(MdpError::Length { what: "reward set", got: 0, expected: 1 });
        }
        check_reward_size(mdp, rewards.len())?;
        for r in rewards {
            r.check_len(mdp)?;
        }
        let matrix = Mat::from_fn(mdp.num_pairs(), rewards.len(), |i, j| rewards[j].values[i]);
        Ok(Self {
            storage: Storage::Dense { matrix, by_pair: std::sync::OnceLock::new() },
            pairs: mdp.num_pairs(),
        })
    }

    /// The linear form r_j = Phi w_j, one weight vector of length d per candidate. Fails on an
    /// empty list, weights of the wrong length or not finite, features of another model, or
    /// more than [`crate::MAX_WEIGHTS`] weights.
    pub fn linear(mdp: &Mdp, features: Features, weights: &[Vec<f64>]) -> Result<Self, MdpError> {
        if weights.is_empty() {
            return Err(MdpError::Length { what: "reward set", got: 0, expected: 1 });
        }
        let rows = features.num_rows();
        let layer = mdp.horizon().map(|h| h.base_states * mdp.num_actions());
        if rows != mdp.num_pairs() && Some(rows) != layer {
            return Err(MdpError::Length { what: "feature rows", got: rows, expected: mdp.num_pairs() });
        }
        let checked = Weights::new(features.num_features(), weights)?;
        // |r_j(p)| <= sum_f |w_jf| max_p |phi_pf|, a bound in one pass over Phi.
        let magnitudes = features.column_magnitudes();
        for (j, w) in weights.iter().enumerate() {
            let bound: f64 = w.iter().zip(&magnitudes).map(|(w, m)| w.abs() * m).sum();
            if !bound.is_finite() || bound > MAX_REWARD {
                return Err(MdpError::RewardTooLarge {
                    context: format!("candidate {j}'s linear reward (sum of |weight| x largest |feature|)"),
                    value: bound,
                });
            }
        }
        Ok(Self { storage: Storage::Linear { features, weights: checked }, pairs: mdp.num_pairs() })
    }

    /// The feature matrix and each candidate's weights, for the linear form.
    pub fn linear_parts(&self) -> Option<(&Features, Vec<&[f64]>)> {
        match &self.storage {
            Storage::Dense { .. } => None,
            Storage::Linear { features, weights } => {
                Some((features, (0..weights.len()).map(|j| weights.of(j)).collect()))
            }
        }
    }

    /// Number of rewards n.
    pub fn len(&self) -> usize {
        match &self.storage {
            Storage::Dense { matrix, .. } => matrix.ncols(),
            Storage::Linear { weights, .. } => weights.len(),
        }
    }

    /// Whether the set is empty (never: construction needs one reward).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Number of state-action pairs.
    pub fn num_pairs(&self) -> usize {
        self.pairs
    }

    /// Reward `j` as a vector.
    pub fn reward(&self, j: usize) -> Reward {
        let values: Vec<f64> = match &self.storage {
            Storage::Dense { matrix, .. } => matrix.col(j).iter().copied().collect(),
            Storage::Linear { features, weights } => {
                let mut out = Vec::new();
                features.apply_into(weights.of(j), self.pairs, &mut out);
                out
            }
        };
        Reward { scale: scale_of(&values), values }
    }

    /// The weighted sum `sum_j weights[j] * r_j` (for example the mean reward under a belief).
    pub fn weighted_sum(&self, weights: &[f64]) -> Result<Reward, MdpError> {
        let mut out = Reward { values: Vec::new(), scale: 0.0 };
        self.weighted_sum_into(weights, &mut out)?;
        Ok(out)
    }

    /// [`RewardSet::weighted_sum`] into an existing reward, reusing its buffer; a zero weight
    /// skips its reward, so subset means cost only their members.
    pub fn weighted_sum_into(&self, weights: &[f64], out: &mut Reward) -> Result<(), MdpError> {
        check_len(weights.len(), self.len(), "weights")?;
        check_finite(weights, "weight")?;
        match &self.storage {
            Storage::Dense { matrix, .. } => {
                out.values.clear();
                out.values.resize(self.pairs, 0.0);
                for (j, &w) in weights.iter().enumerate() {
                    if w != 0.0 {
                        for (o, &r) in out.values.iter_mut().zip(matrix.col(j).iter()) {
                            *o += w * r;
                        }
                    }
                }
            }
            Storage::Linear { features, weights: w } => {
                features.apply_into(&w.combine(weights), self.pairs, &mut out.values);
            }
        }
        out.scale = scale_of(&out.values);
        Ok(())
    }

    /// `weight * r_j` into an existing reward: the numbers [`RewardSet::weighted_sum_into`]
    /// gives for the weights that are `weight` at `j` and 0 elsewhere, in time independent of
    /// the number of rewards (solving each of n candidates is then linear in n, not quadratic).
    pub fn one_into(&self, j: usize, weight: f64, out: &mut Reward) -> Result<(), MdpError> {
        if j >= self.len() {
            return Err(MdpError::RewardIndex { index: j, len: self.len() });
        }
        check_finite(&[weight], "weight")?;
        match &self.storage {
            Storage::Dense { matrix, .. } => {
                out.values.clear();
                // 0 + w r, as the weighted sum adds it: the same zeros' signs.
                out.values.extend(matrix.col(j).iter().map(|&r| 0.0 + weight * r));
            }
            Storage::Linear { features, weights: w } => {
                let combined: Vec<f64> = w.of(j).iter().map(|&x| 0.0 + weight * x).collect();
                features.apply_into(&combined, self.pairs, &mut out.values);
            }
        }
        out.scale = scale_of(&out.values);
        Ok(())
    }

    /// V_r for every reward r of the set: `values[j] = sum_{s,a} x(s,a) r_j(s,a)`.
    pub fn values(&self, occupancy: &Occupancy) -> Result<Vec<f64>, MdpError> {
        check_len(occupancy.values().len(), self.num_pairs(), "occupancy")?;
        match &self.storage {
            Storage::Dense { matrix, .. } => {
                let x = faer::ColRef::from_slice(occupancy.values());
                let v = matrix.transpose() * x;
                Ok(v.iter().copied().collect())
            }
            Storage::Linear { features, weights } => {
                Ok(weights.values(&features.expectations_at(
                    occupancy.values().iter().copied().enumerate().filter(|&(_, x)| x != 0.0),
                )))
            }
        }
    }

    /// The feature expectations mu = x^T Phi of an occupancy, for the linear form (`None` for
    /// the dense form): [`RewardSet::values_of_expectations`] of them is
    /// [`RewardSet::values`] of the occupancy, bit for bit, in d numbers instead of n.
    pub fn expectations(&self, occupancy: &Occupancy) -> Result<Option<Vec<f64>>, MdpError> {
        check_len(occupancy.values().len(), self.num_pairs(), "occupancy")?;
        Ok(match &self.storage {
            Storage::Dense { .. } => None,
            Storage::Linear { features, .. } => {
                Some(features.expectations_at(
                    occupancy.values().iter().copied().enumerate().filter(|&(_, x)| x != 0.0),
                ))
            }
        })
    }

    /// V_r = w_r . mu for every candidate, from feature expectations `mu` (the linear form; the
    /// dense form has none, and gets an error).
    pub fn values_of_expectations(&self, mu: &[f64]) -> Result<Vec<f64>, MdpError> {
        match &self.storage {
            Storage::Dense { .. } => Err(MdpError::Length {
                what: "feature expectations of a dense reward set",
                got: mu.len(),
                expected: 0,
            }),
            Storage::Linear { features, weights } => {
                check_len(mu.len(), features.num_features(), "feature expectations")?;
                Ok(weights.values(mu))
            }
        }
    }

    /// [`RewardSet::values`] summed over the visited pairs only, pair by pair: for a
    /// deterministic policy at most one pair per state is visited, so this reads a fraction of
    /// the rewards. The sums run in another order, so the result may differ from
    /// [`RewardSet::values`] in the last bits. The first call on a dense set stores a pair-major
    /// copy of the rewards (8 n pairs bytes more); the linear form is already sparse.
    pub fn values_sparse(&self, occupancy: &Occupancy) -> Result<Vec<f64>, MdpError> {
        check_len(occupancy.values().len(), self.num_pairs(), "occupancy")?;
        Ok(self.values_at(occupancy.values().iter().copied().enumerate().filter(|&(_, x)| x != 0.0)))
    }

    /// The feature expectations over `(pair, x)` in the order given, as [`RewardSet::values_at`]
    /// forms them (`None` for the dense form).
    pub(crate) fn expectations_at(&self, visited: impl Iterator<Item = (usize, f64)>) -> Option<Vec<f64>> {
        match &self.storage {
            Storage::Dense { .. } => None,
            Storage::Linear { features, .. } => Some(features.expectations_at(visited)),
        }
    }

    /// sum over `(pair, x)` of x r_j(pair) for every j, in the order given (pairs in range).
    pub(crate) fn values_at(&self, visited: impl Iterator<Item = (usize, f64)>) -> Vec<f64> {
        let n = self.len();
        let (matrix, by_pair) = match &self.storage {
            Storage::Dense { matrix, by_pair } => (matrix, by_pair),
            Storage::Linear { features, weights } => {
                return weights.values(&features.expectations_at(visited));
            }
        };
        let by_pair = by_pair.get_or_init(|| {
            let mut out = vec![0.0; self.num_pairs() * n];
            for j in 0..n {
                for (p, &r) in matrix.col(j).iter().enumerate() {
                    out[p * n + j] = r;
                }
            }
            out
        });
        let mut values = vec![0.0; n];
        for (p, x) in visited {
            for (v, &r) in values.iter_mut().zip(&by_pair[p * n..(p + 1) * n]) {
                *v += x * r;
            }
        }
        values
    }
}
