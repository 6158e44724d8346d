//! Seeded random MDPs and small fixed grids for the tests and benchmarks of the other crates.

use evoi_mdp::{ActionId, Criterion, Mdp, MdpBuilder, Reward, StateId};
use rand::{Rng, RngExt};

/// A random distribution over `k` distinct states drawn from `candidates`.
fn random_row<R: Rng>(rng: &mut R, candidates: std::ops::Range<usize>, k: usize) -> Vec<(StateId, f64)> {
    let k = k.min(candidates.len()).max(1);
    let mut picked: Vec<usize> = Vec::with_capacity(k);
    while picked.len() < k {
        let s = rng.random_range(candidates.clone());
        if !picked.contains(&s) {
            picked.push(s);
        }
    }
    let weights: Vec<f64> = (0..k).map(|_| rng.random_range(0.05..1.0)).collect();
    let total: f64 = weights.iter().sum();
    picked.into_iter().zip(weights).map(|(s, w)| (StateId::new(s as u32), w / total)).collect()
}

/// An acyclic episodic MDP: state `s` moves only to higher states; the last `terminals`
/// states are terminal. Each row has up to `successors` successors.
pub fn random_acyclic<R: Rng>(
    rng: &mut R,
    states: usize,
    actions: usize,
    successors: usize,
    terminals: usize,
) -> Mdp {
    let terminals = terminals.clamp(1, states);
    let mut b = MdpBuilder::new(states, actions);
    for s in 0..states - terminals {
        for a in 0..actions {
            let row = random_row(rng, s + 1..states, successors);
            b.transition(StateId::new(s as u32), ActionId::new(a as u32), &row);
        }
    }
    for t in states - terminals..states {
        b.terminal(StateId::new(t as u32));
    }
    b.start(StateId::new(0));
    b.build().expect("random acyclic model is valid")
}

/// A discounted MDP with arbitrary (cyclic) transitions and no terminal states.
pub fn random_discounted<R: Rng>(
    rng: &mut R,
    states: usize,
    actions: usize,
    successors: usize,
    gamma: f64,
) -> Mdp {
    random_cyclic(rng, states, actions, successors, Criterion::Discounted(gamma))
}

/// A cyclic episodic MDP in which every row ends the episode with probability at least 0.1, so
/// every policy is proper. The last state is the only terminal one.
pub fn random_cyclic_episodic<R: Rng>(rng: &mut R, states: usize, actions: usize, successors: usize) -> Mdp {
    assert!(states >= 2, "need a terminal state and one other");
    let terminal = states - 1;
    let mut b = MdpBuilder::new(states, actions);
    for s in 0..terminal {
        for a in 0..actions {
            let stop = rng.random_range(0.1..0.5);
            let mut row: Vec<(StateId, f64)> = random_row(rng, 0..terminal, successors)
                .into_iter()
                .map(|(n, p)| (n, p * (1.0 - stop)))
                .collect();
            row.push((StateId::new(terminal as u32), stop));
            b.transition(StateId::new(s as u32), ActionId::new(a as u32), &row);
        }
    }
    b.terminal(StateId::new(terminal as u32)).start(StateId::new(0));
    b.build().expect("random cyclic episodic model is valid")
}

/// A reward with every pair uniform in `[-1, 1)`.
pub fn random_reward<R: Rng>(rng: &mut R, mdp: &Mdp) -> Reward {
    let values = (0..mdp.num_pairs()).map(|_| rng.random_range(-1.0..1.0)).collect();
    Reward::new(mdp, values).expect("finite reward")
}

/// Grid coordinates of a state of [`north_grid`].
pub fn grid_cell(width: usize, state: StateId) -> (usize, usize) {
    (state.index() % width, state.index() / width)
}

/// The rock-collection grid without rocks: `width` columns by `height` rows, start at the middle
/// of row 0, actions north, north-east, north-west (a move off a side becomes north); with
/// probability `noise` the move is one of the three uniformly at random; the top row is terminal.
pub fn north_grid(width: usize, height: usize, noise: f64) -> Mdp {
    let index = |x: usize, y: usize| StateId::new((y * width + x) as u32);
    let target = |x: usize, y: usize, dx: i64| {
        let nx = x as i64 + dx;
        let nx = if nx < 0 || nx >= width as i64 { x } else { nx as usize };
        index(nx, y + 1)
    };
    let mut b = MdpBuilder::new(width * height, 3);
    for y in 0..height {
        for x in 0..width {
            if y + 1 == height {
                b.terminal(index(x, y));
                continue;
            }
            for (a, dx) in [0i64, 1, -1].into_iter().enumerate() {
                let mut row = vec![(target(x, y, dx), 1.0 - noise)];
                row.extend([0i64, 1, -1].map(|d| (target(x, y, d), noise / 3.0)));
                b.transition(index(x, y), ActionId::new(a as u32), &row);
            }
        }
    }
    b.start(index(width / 2, 0));
    b.build().expect("grid is valid")
}

/// A model with arbitrary (cyclic) transitions under a finite horizon of `steps` decisions.
pub fn random_finite_horizon<R: Rng>(
    rng: &mut R,
    states: usize,
    actions: usize,
    successors: usize,
    steps: usize,
) -> Mdp {
    random_cyclic(rng, states, actions, successors, Criterion::FiniteHorizon(steps))
}

/// Arbitrary transitions from state 0 under `criterion`, with no terminal states.
fn random_cyclic<R: Rng>(
    rng: &mut R,
    states: usize,
    actions: usize,
    successors: usize,
    criterion: Criterion,
) -> Mdp {
    let mut b = MdpBuilder::new(states, actions);
    for s in 0..states {
        for a in 0..actions {
            let row = random_row(rng, 0..states, successors);
            b.transition(StateId::new(s as u32), ActionId::new(a as u32), &row);
        }
    }
    b.start(StateId::new(0)).criterion(criterion);
    b.build().expect("a random cyclic model is valid")
}

/// Proptest settings for `cases` cases with a fixed seed, so that CI runs are reproducible;
/// set `PROPTEST_RNG_SEED` to explore other seeds.
pub fn proptest_config(cases: u32) -> proptest::test_runner::Config {
    use proptest::test_runner::{Config, RngSeed};
    let mut config = Config::with_cases(cases);
    if config.rng_seed == RngSeed::Random {
        config.rng_seed = RngSeed::Fixed(0x5eed_f00d);
    }
    config
}

/// Like [`random_acyclic`], but the successors of state `s` lie within `s + 1 ..= s + window`:
/// the locality of layered models such as grids, where a pass over the model streams memory.
pub fn random_acyclic_local<R: Rng>(
    rng: &mut R,
    states: usize,
    actions: usize,
    successors: usize,
    window: usize,
) -> Mdp {
    let mut b = MdpBuilder::new(states, actions);
    for s in 0..states - 1 {
        for a in 0..actions {
            let row = random_row(rng, s + 1..(s + 1 + window).min(states), successors);
            b.transition(StateId::new(s as u32), ActionId::new(a as u32), &row);
        }
    }
    b.terminal(StateId::new(states as u32 - 1)).start(StateId::new(0));
    b.build().expect("random acyclic model is valid")
}

/// Writes `data` (C order, float64, little-endian) as a `.npy` file of `shape`, as
/// `numpy.save` does.
pub fn write_npy(path: &std::path::Path, shape: &[usize], data: &[f64]) -> std::io::Result<()> {
    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
    let shape = if dims.len() == 1 { format!("({},)", dims[0]) } else { format!("({})", dims.join(", ")) };
    let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
    write_npy_raw(path, &format!("{{'descr': '<f8', 'fortran_order': False, 'shape': {shape}, }}"), &bytes)
}

/// Writes a `.npy` file (version 1.0) of the header dictionary `header`, padded to 64 bytes as
/// numpy pads it, followed by `data` as it is: for files of any dtype, order or length.
pub fn write_npy_raw(path: &std::path::Path, header: &str, data: &[u8]) -> std::io::Result<()> {
    let mut header = header.to_string();
    while !(10 + header.len() + 1).is_multiple_of(64) {
        header.push(' ');
    }
    header.push('\n');
    let mut bytes = b"\x93NUMPY\x01\x00".to_vec();
    bytes.extend((header.len() as u16).to_le_bytes());
    bytes.extend(header.as_bytes());
    bytes.extend(data);
    std::fs::write(path, bytes)
}
