//! A fingerprint of a reward-uncertain MDP (transitions, criterion, start, candidate rewards,
//! prior), so that a saved session can tell the model it was made on from another.

use evoi_mdp::Mdp;

use crate::RewardUncertainMdp;

/// FNV-1a, 64 bits, over little-endian words: stable across platforms, builds and runs.
/// It guards against resuming on the wrong file, not against someone forging one.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    fn word(&mut self, x: u64) {
        for byte in x.to_le_bytes() {
            self.0 ^= u64::from(byte);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    fn float(&mut self, x: f64) {
        // -0.0 and 0.0 are the same reward.
        self.word(if x == 0.0 { 0 } else { x.to_bits() });
    }
}

fn mdp_into(h: &mut Fnv, mdp: &Mdp) {
    h.word(mdp.num_states() as u64);
    h.word(mdp.num_actions() as u64);
    match mdp.criterion() {
        evoi_mdp::Criterion::Episodic => h.word(0),
        evoi_mdp::Criterion::Discounted(gamma) => {
            h.word(1);
            h.float(gamma);
        }
        evoi_mdp::Criterion::FiniteHorizon(horizon) => {
            h.word(2);
            h.word(horizon as u64);
        }
    }
    for (s, p) in mdp.start_distribution() {
        h.word(s.index() as u64);
        h.float(p);
    }
    for s in mdp.states() {
        h.word(u64::from(mdp.is_terminal(s)));
        for a in mdp.actions() {
            let (next, probs) = mdp.successors(s, a);
            h.word(next.len() as u64);
            for (&t, &p) in next.iter().zip(probs) {
                h.word(u64::from(t));
                h.float(p);
            }
        }
    }
}

/// A word no count of a dense reward set's candidates can be (at most 2^28 entries): it marks
/// the rewards that follow as linear.
const LINEAR: u64 = u64::MAX;

/// The model's fingerprint as 16 hex digits, over the rewards as they are stored: a dense set's
/// values, or a linear set's features (Phi, row by row) and weights (W), so that it costs the
/// size of the model, not n times its pairs.
pub(crate) fn digest(model: &RewardUncertainMdp) -> String {
    let mut h = Fnv::new();
    mdp_into(&mut h, model.mdp());
    let rewards = model.rewards();
    h.word(rewards.len() as u64);
    match rewards.linear_parts() {
        Some((features, weights)) => {
            h.word(LINEAR);
            h.word(features.num_features() as u64);
            h.word(features.num_rows() as u64);
            for p in 0..features.num_rows() {
                h.word(features.row(p).count() as u64);
                for (f, v) in features.row(p) {
                    h.word(f as u64);
                    h.float(v);
                }
            }
            for w in weights {
                for &x in w {
                    h.float(x);
                }
            }
        }
        None => values_into(&mut h, model),
    }
    prior_into(&mut h, model);
    format!("{:016x}", h.0)
}

/// The fingerprint of evoi versions before [`digest`] hashed linear rewards as stored: every
/// candidate's reward on every pair (the same as [`digest`] for dense rewards), for transcripts
/// that recorded it.
pub(crate) fn legacy_digest(model: &RewardUncertainMdp) -> String {
    let mut h = Fnv::new();
    mdp_into(&mut h, model.mdp());
    h.word(model.rewards().len() as u64);
    values_into(&mut h, model);
    prior_into(&mut h, model);
    format!("{:016x}", h.0)
}

fn values_into(h: &mut Fnv, model: &RewardUncertainMdp) {
    let rewards = model.rewards();
    for j in 0..rewards.len() {
        for &r in rewards.reward(j).values() {
            h.float(r);
        }
    }
}

fn prior_into(h: &mut Fnv, model: &RewardUncertainMdp) {
    for &w in model.prior().probabilities() {
        h.float(w);
    }
}
