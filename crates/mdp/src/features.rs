//! Linear rewards r_j = Phi w_j: a sparse feature matrix over state-action pairs and one weight
//! vector per candidate, so that n candidates cost O(nnz(Phi) + d n) memory, not O(n pairs).

use crate::{ActionId, Mdp, MdpError, StateId};

/// The most weights (candidates x features) a linear reward set may hold: 2^28 (2 GiB).
pub const MAX_WEIGHTS: usize = 1 << 28;

/// A sparse feature matrix Phi with one row per state-action pair and d columns, in compressed
/// rows. For a finite-horizon model the rows may be those of one layer (the original model's
/// pairs), shared by every layer, as [`crate::Reward::new`] repeats per-layer rewards.
#[derive(Debug, Clone, PartialEq)]
pub struct Features {
    d: usize,
    /// `row_start[p]..row_start[p + 1]` are the entries of row p.
    row_start: Vec<usize>,
    columns: Vec<u32>,
    values: Vec<f64>,
}

impl Features {
    /// Phi from `(pair, feature, value)` entries: one row per pair of `mdp` (or per pair of one
    /// layer of a finite-horizon model, when `per_layer`). Entries of one (pair, feature) add up;
    /// zeros are dropped.
    pub fn new(
        mdp: &Mdp,
        d: usize,
        per_layer: bool,
        entries: &[(usize, usize, f64)],
    ) -> Result<Self, MdpError> {
        let rows = match mdp.horizon() {
            Some(h) if per_layer => h.base_states * mdp.num_actions(),
            _ => mdp.num_pairs(),
        };
        if d == 0 {
            return Err(MdpError::Length { what: "features", got: 0, expected: 1 });
        }
        if d > u32::MAX as usize {
            return Err(MdpError::TooLarge { what: "features", count: d as u128, max: u32::MAX as u128 });
        }
        let mut sorted: Vec<(usize, usize, f64)> = Vec::with_capacity(entries.len());
        for (i, &(p, f, v)) in entries.iter().enumerate() {
            if p >= rows {
                return Err(MdpError::Length { what: "feature entry pair", got: p, expected: rows });
            }
            if f >= d {
                return Err(MdpError::Length { what: "feature entry column", got: f, expected: d });
            }
            if !v.is_finite() {
                return Err(MdpError::NotFinite { context: format!("feature entry {i}"), value: v });
            }
            sorted.push((p, f, v));
        }
        sorted.sort_by_key(|&(p, f, _)| (p, f));
        let mut out = Self { d, row_start: vec![0; rows + 1], columns: Vec::new(), values: Vec::new() };
        let mut last: Option<(usize, usize)> = None;
        for (p, f, v) in sorted {
            if last == Some((p, f)) {
                *out.values.last_mut().expect("an entry was pushed") += v;
            } else {
                out.columns.push(f as u32);
                out.values.push(v);
                out.row_start[p + 1] += 1;
                last = Some((p, f));
            }
        }
        // Drop entries that summed to zero, then turn counts into offsets.
        let mut keep = 0;
        let mut counts = vec![0usize; rows];
        let mut start = 0;
        for p in 0..rows {
            let end = start + out.row_start[p + 1];
            for e in start..end {
                if out.values[e] != 0.0 {
                    out.columns[keep] = out.columns[e];
                    out.values[keep] = out.values[e];
                    keep += 1;
                    counts[p] += 1;
                }
            }
            start = end;
        }
        out.columns.truncate(keep);
        out.values.truncate(keep);
        for p in 0..rows {
            out.row_start[p + 1] = out.row_start[p] + counts[p];
        }
        Ok(out)
    }

    /// Phi from per-state entries `(state, feature, value)`, collected as state rewards are
    /// ([`crate::Reward::from_state_values`]): on occupying a non-terminal state, whatever the
    /// action, and on arriving at a terminal one. Entries of one (state, feature) add up. Costs
    /// O(entries x actions), plus one pass over the transitions when some terminal state has an
    /// entry; each pair's value is the one [`crate::arrival_values`] gives the feature's column.
    pub fn from_states(
        mdp: &Mdp,
        d: usize,
        per_layer: bool,
        entries: &[(usize, usize, f64)],
    ) -> Result<Self, MdpError> {
        use std::collections::BTreeMap;
        let a = mdp.num_actions();
        let states = match mdp.horizon() {
            Some(h) if per_layer => h.base_states,
            _ => mdp.num_states(),
        };
        // Each (state, feature)'s total, in the order of the entries.
        let mut totals: BTreeMap<(usize, usize), f64> = BTreeMap::new();
        for (i, &(s, f, v)) in entries.iter().enumerate() {
            if s >= states {
                return Err(MdpError::Length { what: "feature entry state", got: s, expected: states });
            }
            if f >= d {
                return Err(MdpError::Length { what: "feature entry column", got: f, expected: d });
            }
            if !v.is_finite() {
                return Err(MdpError::NotFinite { context: format!("feature entry {i}"), value: v });
            }
            *totals.entry((s, f)).or_insert(0.0) += v;
        }
        // A state the user named terminal: under a finite horizon, its original state is terminal.
        let base = mdp.horizon().map_or(mdp.num_states(), |h| h.base_states);
        let named_terminal = |t: usize| mdp.is_terminal(StateId::from_usize(t % base));
        let original = |t: usize| if per_layer { t % base } else { t };
        let mut pairs = Vec::with_capacity(totals.len() * a);
        let mut arriving: BTreeMap<usize, Vec<(usize, f64)>> = BTreeMap::new();
        for (&(s, f), &v) in &totals {
            if mdp.is_terminal(StateId::from_usize(s)) {
                arriving.entry(s).or_default().push((f, v));
            } else {
                pairs.extend((0..a).map(|b| (s * a + b, f, v)));
            }
        }
        if !arriving.is_empty() {
            // The arrival term of each (pair, feature): sum over terminal successors t with an
            // entry of P(t | s, a) x value, in successor order, as `arrival_values` sums it.
            let mut features: Vec<usize> = Vec::new();
            for s in (0..states).filter(|&s| !mdp.is_terminal(StateId::from_usize(s))) {
                for b in 0..a {
                    let (succ, probs) = mdp.successors(StateId::from_usize(s), ActionId::new(b as u32));
                    let reached = |t: u32| {
                        let t = t as usize;
                        if named_terminal(t) { arriving.get(&original(t)) } else { None }
                    };
                    features.clear();
                    for &t in succ {
                        for &(f, _) in reached(t).into_iter().flatten() {
                            if !features.contains(&f) {
                                features.push(f);
                            }
                        }
                    }
                    for &f in &features {
                        let arrival: f64 = succ
                            .iter()
                            .zip(probs)
                            .filter_map(|(&t, &p)| {
                                reached(t).and_then(|es| es.iter().find(|e| e.0 == f)).map(|e| p * e.1)
                            })
                            .sum();
                        pairs.push((s * a + b, f, arrival));
                    }
                }
            }
        }
        Self::new(mdp, d, per_layer, &pairs)
    }

    /// Number of features d.
    pub fn num_features(&self) -> usize {
        self.d
    }

    /// Number of rows (pairs of the model, or of one layer).
    pub fn num_rows(&self) -> usize {
        self.row_start.len() - 1
    }

    /// Number of stored entries nnz(Phi).
    pub fn num_entries(&self) -> usize {
        self.values.len()
    }

    /// max over rows of |phi_pf|, for each feature f.
    pub(crate) fn column_magnitudes(&self) -> Vec<f64> {
        let mut m = vec![0.0_f64; self.d];
        for (&f, &v) in self.columns.iter().zip(&self.values) {
            m[f as usize] = m[f as usize].max(v.abs());
        }
        m
    }

    /// The entries of row `p` as (feature, value).
    pub fn row(&self, p: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let range = self.row_start[p]..self.row_start[p + 1];
        self.columns[range.clone()].iter().map(|&c| c as usize).zip(self.values[range].iter().copied())
    }

    /// phi(p) . w for one row.
    #[inline]
    fn dot(&self, p: usize, w: &[f64]) -> f64 {
        let range = self.row_start[p]..self.row_start[p + 1];
        let mut sum = 0.0;
        for (&c, &v) in self.columns[range.clone()].iter().zip(&self.values[range]) {
            sum += v * w[c as usize];
        }
        sum
    }

    /// Phi w over `pairs` pairs (a multiple of the rows when they are one layer's), into `out`.
    pub(crate) fn apply_into(&self, w: &[f64], pairs: usize, out: &mut Vec<f64>) {
        let rows = self.num_rows();
        out.clear();
        out.extend((0..rows.min(pairs)).map(|p| self.dot(p, w)));
        while out.len() < pairs {
            let take = (pairs - out.len()).min(rows);
            out.extend_from_within(..take);
        }
    }

    /// mu = x^T Phi: the feature expectations of an occupancy measure given as its nonzero
    /// `(pair, x)` entries, in the order given.
    pub(crate) fn expectations_at(&self, visited: impl Iterator<Item = (usize, f64)>) -> Vec<f64> {
        let rows = self.num_rows();
        let mut mu = vec![0.0; self.d];
        for (p, xp) in visited {
            for (f, v) in self.row(p % rows) {
                mu[f] += xp * v;
            }
        }
        mu
    }
}

/// The weights of n candidates over d features, candidate by candidate (`w[j * d + f]`).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Weights {
    pub(crate) d: usize,
    pub(crate) values: Vec<f64>,
}

impl Weights {
    pub(crate) fn new(d: usize, weights: &[Vec<f64>]) -> Result<Self, MdpError> {
        let count = weights.len() as u128 * d as u128;
        if count > MAX_WEIGHTS as u128 {
            return Err(MdpError::TooLarge {
                what: "weights (candidates x features)",
                count,
                max: MAX_WEIGHTS as u128,
            });
        }
        let mut values = Vec::with_capacity(weights.len() * d);
        for (j, w) in weights.iter().enumerate() {
            if w.len() != d {
                return Err(MdpError::Length { what: "weight vector", got: w.len(), expected: d });
            }
            if let Some(f) = w.iter().position(|v| !v.is_finite()) {
                return Err(MdpError::NotFinite {
                    context: format!("weight {f} of candidate {j}"),
                    value: w[f],
                });
            }
            values.extend_from_slice(w);
        }
        Ok(Self { d, values })
    }

    pub(crate) fn len(&self) -> usize {
        self.values.len() / self.d
    }

    pub(crate) fn of(&self, j: usize) -> &[f64] {
        &self.values[j * self.d..(j + 1) * self.d]
    }

    /// sum_j weights[j] w_j, skipping zero weights.
    pub(crate) fn combine(&self, weights: &[f64]) -> Vec<f64> {
        let mut v = vec![0.0; self.d];
        for (j, &c) in weights.iter().enumerate() {
            if c != 0.0 {
                for (o, &w) in v.iter_mut().zip(self.of(j)) {
                    *o += c * w;
                }
            }
        }
        v
    }

    /// W^T mu: every candidate's value from feature expectations.
    pub(crate) fn values(&self, mu: &[f64]) -> Vec<f64> {
        (0..self.len()).map(|j| self.of(j).iter().zip(mu).map(|(w, m)| w * m).sum()).collect()
    }
}
