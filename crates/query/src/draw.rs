//! Seeded draws of several distinct candidates in proportion to their weights, and the seed
//! mixer that derives independent seeds from a seed and an index.

use evoi_mdp::weighted_index;
use rand::Rng;

/// Draws up to `count` distinct indices, each with probability proportional to its weight among
/// those not yet drawn (fewer when fewer weights are positive).
pub fn weighted_sample_without_replacement<R: Rng + ?Sized>(
    weights: &[f64],
    count: usize,
    rng: &mut R,
) -> Vec<usize> {
    let mut w = weights.to_vec();
    let mut out = Vec::with_capacity(count.min(w.len()));
    while out.len() < count {
        let Some(pick) = weighted_index(&w, rng) else { break };
        out.push(pick);
        w[pick] = 0.0;
    }
    out
}

/// SplitMix64: a seed mixer, so that nearby inputs give unrelated seeds.
pub fn splitmix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

/// The seed of draw `index` under `seed`: unrelated for every (seed, index), so that seed s's
/// draw i + 1 is not seed s + 1's draw i.
pub fn derived_seed(seed: u64, index: u64) -> u64 {
    splitmix(splitmix(seed) ^ index)
}

#[cfg(test)]
mod tests {
    use super::*;
    use evoi_mdp::weighted_index;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn zero_weights_are_never_drawn_and_frequencies_follow_the_weights() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let weights = [0.0, 3.0, 0.0, 1.0];
        let mut counts = [0usize; 4];
        for _ in 0..40_000 {
            counts[weighted_index(&weights, &mut rng).unwrap()] += 1;
        }
        assert_eq!((counts[0], counts[2]), (0, 0));
        let share = counts[1] as f64 / 40_000.0;
        assert!((share - 0.75).abs() < 0.01, "{share}");
        assert_eq!(weighted_index(&[0.0, 0.0], &mut rng), None);
    }

    #[test]
    fn sampling_without_replacement_stops_at_the_positive_weights() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let drawn = weighted_sample_without_replacement(&[1.0, 0.0, 2.0], 3, &mut rng);
        let mut sorted = drawn.clone();
        sorted.sort();
        assert_eq!(sorted, [0, 2]);
    }
}
