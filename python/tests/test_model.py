"""Models from arrays: hand-computed values, and every array form against the others."""

import numpy as np
import pytest

import evoi
from conftest import EXAMPLES


def safe_or_risky():
    """examples/domains/tabular.toml from arrays: from state 0, safe (to 1) or risky (to 2, or
    straight to the end with probability 0.1); both end in state 3."""
    p = np.zeros((4, 2, 4))
    p[0, 0, 1] = 1.0
    p[0, 1, 2], p[0, 1, 3] = 0.9, 0.1
    p[1:3, :, 3] = 1.0
    rewards = np.zeros((2, 4, 2))
    rewards[0, :, :] = np.array([0.0, 0.2, 1.0, 0.0])[:, None]
    rewards[1, :, :] = np.array([0.0, 1.0, -1.0, 0.0])[:, None]
    rewards[1, 0, 1] += -0.5
    return evoi.Model(p, rewards, terminal=[3], prior=[0.75, 0.25], names=["speed", "safety"])


def test_hand_computed_values():
    model = safe_or_risky()
    # Risky: 0.9 of reaching state 2; safe: state 1 for sure.
    np.testing.assert_allclose(model.values([1, 0, 0, 0]), [0.9, -0.5 - 0.9], rtol=1e-15)
    np.testing.assert_allclose(model.values([0, 0, 0, 0]), [0.2, 1.0], rtol=1e-15)
    policy, value = model.solve()
    # Under the prior (0.75, 0.25): risky 0.75 * 0.9 - 0.25 * 1.4 = 0.325, safe 0.4.
    assert policy[0] == 0
    assert value == pytest.approx(0.4, rel=1e-15)


def test_arrays_equal_the_domain_file():
    ours, file = safe_or_risky(), evoi.load_domain(EXAMPLES / "tabular.toml")
    for method in ("greedy", "optimal", "best-known"):
        a, b = ours.query(method, 2), file.query(method, 2)
        np.testing.assert_array_equal(a.responses, b.responses)
        np.testing.assert_array_equal(a.policies, b.policies)
        assert (a.eus, a.epu, a.evoi) == (b.eus, b.epu, b.evoi)
    assert ours.candidate_names == file.candidate_names


def random_model(seed, s=7, a=3, n=4):
    """A seeded acyclic model: every state moves to later states, the last is terminal."""
    rng = np.random.default_rng(seed)
    p = np.zeros((s, a, s))
    for i in range(s - 1):
        for j in range(a):
            w = rng.random(s - i - 1) * (rng.random(s - i - 1) < 0.6)
            w[rng.integers(s - i - 1)] += 0.1
            p[i, j, i + 1 :] = w / w.sum()
    rewards = rng.normal(size=(n, s, a))
    rewards[:, s - 1, :] = 0.0  # the terminal state has no actions
    return p, rewards, np.arange(s - 1, s)


@pytest.mark.parametrize("seed", range(8))
def test_dense_and_sparse_transitions_agree(seed):
    p, rewards, terminal = random_model(seed)
    dense = evoi.Model(p, rewards, terminal=terminal)
    triples = [np.nonzero(p[:, j, :]) for j in range(p.shape[1])]
    sparse = evoi.Model([(r, c, p[r, j, c]) for j, (r, c) in enumerate(triples)], rewards, terminal=terminal)
    for method in ("greedy", "optimal", "query-projection"):
        a, b = (m.query(method, 3, seed=seed, length=1) for m in (dense, sparse))
        np.testing.assert_array_equal(a.responses, b.responses)
        assert (a.epu, a.evoi) == (b.epu, b.evoi)


def test_scipy_sparse_transitions():
    sp = pytest.importorskip("scipy.sparse")
    p, rewards, terminal = random_model(3)
    mats = [sp.csr_matrix(p[:, j, :]) for j in range(p.shape[1])]
    a = evoi.Model(mats, rewards, terminal=terminal).query("greedy", 2)
    b = evoi.Model(p, rewards, terminal=terminal).query("greedy", 2)
    assert (a.epu, a.evoi) == (b.epu, b.evoi)


@pytest.mark.parametrize("seed", range(6))
def test_features_agree_with_their_rewards(seed):
    p, _, terminal = random_model(seed)
    rng = np.random.default_rng(100 + seed)
    phi = rng.normal(size=(p.shape[0], p.shape[1], 3)) * (rng.random((p.shape[0], p.shape[1], 3)) < 0.5)
    phi[terminal] = 0.0
    w = rng.normal(size=(5, 3))
    linear = evoi.Model(p, features=phi, weights=w, terminal=terminal)
    dense = evoi.Model(p, np.einsum("sad,nd->nsa", phi, w), terminal=terminal)
    for method in ("greedy", "best-known"):
        a, b = linear.query(method, 2), dense.query(method, 2)
        scale = max(abs(b.epu), 1.0)
        assert a.epu == pytest.approx(b.epu, rel=0, abs=1e-12 * scale)
        assert a.evoi == pytest.approx(b.evoi, rel=0, abs=1e-12 * scale)
        assert a.subsets == b.subsets


def test_discounted_and_finite_horizon_by_hand():
    # One state that loops on itself, reward 1 per step.
    loop = np.ones((1, 1, 1))
    discounted = evoi.Model(loop, [[1.0]], gamma=0.9)
    np.testing.assert_allclose(discounted.values([0]), [10.0], rtol=1e-12)
    assert discounted.criterion == "discounted"
    horizon = evoi.Model(loop, [[1.0], [2.0]], horizon=3)
    # States (t, s) for t = 0..3; three decisions collect 3 rewards.
    assert horizon.num_states == 4 and horizon.horizon == 3
    np.testing.assert_allclose(horizon.values([0, 0, 0, 0]), [3.0, 6.0], rtol=1e-15)


def test_posterior_by_hand():
    after = evoi.posterior([0.5, 0.5], [[1.0, 0.0], [0.5, 0.5]], 0)
    np.testing.assert_allclose(after, [2 / 3, 1 / 3], rtol=1e-15)
    assert evoi.posterior([1.0, 0.0], [[1.0, 0.0], [0.5, 0.5]], 1) is None


def test_query_math_matches_the_methods():
    model = evoi.load_domain(EXAMPLES / "rock-collection.toml")
    q = model.query("greedy", 3)
    scale = max(abs(q.epu), 1.0)
    assert model.epu(q.responses) == pytest.approx(q.epu, rel=0, abs=1e-12 * scale)
    assert model.evoi(q.responses) == pytest.approx(q.evoi, rel=0, abs=1e-12 * scale)
    assert model.eus(q.policies, q.responses) == pytest.approx(q.eus, rel=0, abs=1e-12 * scale)
    s = model.score_policies(q.policies)
    np.testing.assert_array_equal(s.values, q.values)
    np.testing.assert_array_equal(s.responses, q.responses)
    for j, policy in enumerate(q.policies):
        np.testing.assert_array_equal(model.values(policy), q.values[:, j])
    t = model.query("disagreement", 2, beta=2.0, seed=4)
    st = model.score_trajectories(t.start, t.trajectories, beta=2.0)
    np.testing.assert_array_equal(st.responses, t.responses)
    assert (st.epu, st.evoi, st.value_without_asking) == (t.epu, t.evoi, t.value_without_asking)
    assert q.value_without_asking == model.solve()[1]
    assert q.epu <= q.epu_upper_bound and q.relative_gap >= 0
    # The bound in EVOI units, and the certified fraction of the best EVOI.
    assert q.evoi_upper_bound == max(q.epu_upper_bound - q.value_without_asking, q.evoi)
    assert q.certified_fraction == q.evoi / q.evoi_upper_bound and 0 <= q.certified_fraction <= 1


def test_queries_built_for_a_noisy_operator():
    """A Boltzmann operator's greedy query is built for her by default: its EPU under her is at
    least the paper's query's, which `noiseless_built_epu` reports and objective="noiseless"
    asks; the plain noiseless operator leaves the paper's query alone."""
    model = evoi.load_domain(EXAMPLES / "rock-collection.toml")
    built = model.query("greedy", 3, beta=2.0)
    plain = model.query("greedy", 3, beta=2.0, objective="noiseless")
    assert built.noiseless_built_epu == plain.epu and built.epu >= plain.epu
    assert plain.noiseless_built_epu is None
    # With an "about equal" answer the paper's query wastes most answers on it; the one built
    # for her does not (EPU 0.87 against 0.11 on this file).
    built = model.query("greedy", 2, beta=3.0, about_equal=0.02)
    plain = model.query("greedy", 2, beta=3.0, about_equal=0.02, objective="noiseless")
    assert built.noiseless_built_epu == plain.epu and built.epu > plain.epu + 0.5
    assert model.query("greedy", 3).noiseless_built_epu is None
    with pytest.raises(evoi.InvalidInputError, match="objective"):
        model.query("greedy", 3, beta=2.0, objective="loud")


def test_generator_parameters():
    small = evoi.rock(candidates=2, seed=3, width=3, height=6, rocks=4, positive=[2.0, 1.0], negative=-0.5)
    assert small.num_states == 18 and small.grid == (3, 6)
    layout = small.layout
    assert len(layout["rocks"]) == 4 and layout["positive"] == [2.0, 1.0] and layout["negative"] == -0.5
    assert sorted(r for own in layout["bonus"] for r in own) == [0, 1, 2, 3]
    # The paper's values by default; an explicit default changes nothing, another value does.
    paper, same = evoi.driving(seed=2), evoi.driving(seed=2, crash=-10.0)
    assert paper.query("greedy", 2).evoi == same.query("greedy", 2).evoi
    np.testing.assert_array_equal(paper.values(paper.solve()[0]), same.values(same.solve()[0]))
    milder = evoi.driving(seed=2, crash=-1.0)
    rng = np.random.default_rng(0)
    policies = rng.integers(0, paper.num_actions, size=(20, paper.num_states))
    assert any(not np.array_equal(paper.values(p), milder.values(p)) for p in policies)
    assert len(evoi.driving(seed=2, lanes=3, rows=8, cars=2).layout["cars"]) == 2


def test_list_of_dense_matrices_is_one_per_action():
    # S = A = 3, where reading the list as (S, A, S) would swap states and actions unnoticed.
    p, rewards, terminal = random_model(5, s=3, a=3)
    per_action = evoi.Model([p[:, j, :] for j in range(3)], rewards, terminal=terminal)
    dense = evoi.Model(p, rewards, terminal=terminal)
    for policy in ([0, 1, 2], [2, 0, 1], [1, 1, 0]):
        np.testing.assert_array_equal(per_action.values(policy), dense.values(policy))


def test_finite_horizon_layout_by_hand():
    # Two states: action 0 stays, action 1 moves to the other state. State 1 pays 1 per step for
    # candidate 0; state 0 pays 1 for candidate 1. Three decisions from state 0.
    p = np.zeros((2, 2, 2))
    p[0, 0, 0] = p[1, 0, 1] = p[0, 1, 1] = p[1, 1, 0] = 1.0
    base = np.array([[0.0, 1.0], [1.0, 0.0]])
    model = evoi.Model(p, base, horizon=3)
    assert model.num_states == 8  # states t * 2 + s for t = 0..3
    # Move at once, then stay: states 0, 1, 1 are occupied at t = 0, 1, 2.
    move_then_stay = np.array([1, 0, 0, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(model.values(move_then_stay), [2.0, 1.0])
    # Per-layer rewards, unrolled rewards, pair rewards and features all give the same model.
    unrolled = evoi.Model(p, np.tile(base, (1, 4)), horizon=3)
    pairs = evoi.Model(p, np.repeat(base[:, :, None], 2, axis=2), horizon=3)
    features = evoi.Model(p, features=np.eye(2)[:, [1, 0]], weights=np.eye(2), horizon=3)
    for other in (unrolled, pairs, features):
        for policy in (move_then_stay, np.zeros(8, dtype=int), np.ones(8, dtype=int)):
            np.testing.assert_array_equal(other.values(policy), model.values(policy))
    policy, value = model.solve([0.5, 0.5])
    assert value == 1.5  # any plan collects 3 steps of which half pay, on average


CHAIN = """
[tabular]
states = 5
actions = 2
start = 2
terminal = [0, 4]
criterion = "episodic"
transitions = [
  { state = 2, action = 0, to = [{ state = 1, p = 1.0 }] },
  { state = 2, action = 1, to = [{ state = 3, p = 1.0 }] },
  { state = 1, action = 0, to = [{ state = 0, p = 1.0 }] },
  { state = 1, action = 1, to = [{ state = 0, p = 1.0 }] },
  { state = 3, action = 0, to = [{ state = 4, p = 1.0 }] },
  { state = 3, action = 1, to = [{ state = 4, p = 1.0 }] },
]

[[candidates]]
name = "west"
state_rewards = [3.0, 0.0, 0.0, 0.0, 0.0]

[[candidates]]
name = "east"
state_rewards = [0.0, 0.0, 0.0, 0.0, 3.0]
"""


def test_a_terminal_states_reward_is_collected_on_arrival_from_arrays_as_from_a_file():
    # A chain whose two ends are terminal, each rewarded by one candidate: asking is worth
    # 3 - 1.5 = 1.5, from numpy arrays exactly as from the domain file.
    p = np.zeros((5, 2, 5))
    p[2, 0, 1] = p[2, 1, 3] = 1.0
    p[1, :, 0] = p[3, :, 4] = 1.0
    rewards = np.zeros((2, 5))
    rewards[0, 0] = rewards[1, 4] = 3.0
    arrays = evoi.Model(p, rewards, start=2, terminal=[0, 4], names=["west", "east"])
    file = evoi.parse_domain(CHAIN, "chain.toml")
    for model in (arrays, file):
        q = model.query("greedy", 2)
        assert (q.evoi, q.value_without_asking) == (1.5, 1.5)
        np.testing.assert_array_equal(model.values(model.candidate_policy(1)), [0.0, 3.0])
    # A pair reward on a terminal state, which has no actions, is refused rather than dropped.
    with pytest.raises(evoi.InvalidInputError, match="state 0 is terminal"):
        evoi.Model(p, np.ones((2, 5, 2)), start=2, terminal=[0, 4])


def test_samples_saved_by_numpy_load_merged(tmp_path):
    """[samples] reads what numpy.save writes (float64 C order, float32 Fortran order), merges
    repeated rows with their probabilities summed, and says how many remain."""
    rows = np.array([[1.0, -2.0], [0.5, 0.5], [1.0, -2.0], [0.25, 3.0], [1.0, -2.0]])
    np.save(tmp_path / "w64.npy", rows)
    np.save(tmp_path / "w32.npy", np.asfortranarray(rows.astype(np.float32)))
    np.save(tmp_path / "log.npy", np.log(np.array([1.0, 2.0, 1.0, 4.0, 2.0])))
    grid = (
        '[grid]\nwidth = 3\nheight = 3\nstart = [0, 0]\nterminal_rows = [2]\noff_grid = "north"\n'
        'moves = [{ name = "north", offset = [0, 1] }, { name = "east", offset = [1, 1] }]\n'
        "[features]\nwet = [[1, 1]]\ndry = [[0, 1], [2, 1]]\n"
    )
    for weights in ["w64.npy", "w32.npy"]:
        (tmp_path / "d.toml").write_text(
            grid + f'[samples]\nweights = "{weights}"\nfeatures = ["wet", "dry"]\nlog_weights = "log.npy"\n'
        )
        model = evoi.load_domain(tmp_path / "d.toml")
        assert model.num_candidates == 3 and model.samples_read == 5
        assert model.samples_note.startswith("5 samples read; 3 distinct candidates remain")
        assert model.candidate_names == ["sample 0", "sample 1", "sample 3"]
        np.testing.assert_allclose(model.prior, [4 / 10, 2 / 10, 4 / 10], rtol=1e-12)
    assert evoi.load_domain(EXAMPLES / "tabular.toml").samples_read is None


def test_repeated_weight_rows_merge_and_change_no_number():
    """Weights given with every row repeated 3 times (as MCMC samples repeat) give one
    candidate per distinct row, with the summed prior, and the same query, EVOI and posterior
    as the distinct rows given once."""
    rng = np.random.default_rng(5)
    s, a, d, n = 6, 2, 3, 7
    p = rng.random((s, a, s))
    p /= p.sum(axis=2, keepdims=True)
    features = rng.normal(size=(s, d))
    weights = rng.normal(size=(n, d))
    prior = rng.random(n)
    prior /= prior.sum()
    once = evoi.Model(p, features=features, weights=weights, prior=prior, gamma=0.9)
    order = np.concatenate([np.arange(n)] * 3)  # rows 0..n-1, then again twice
    thrice = evoi.Model(p, features=features, weights=weights[order], prior=prior[order] / 3, gamma=0.9)
    assert once.samples_read is None and thrice.samples_read == 3 * n
    assert thrice.num_candidates == n
    assert thrice.samples_note.startswith(f"{3 * n} samples read; {n} distinct candidates remain")
    assert thrice.candidate_names == [f"candidate {i}" for i in range(n)]
    np.testing.assert_allclose(thrice.prior, prior, rtol=1e-12)
    for method in ["greedy", "optimal"]:
        q1, q3 = once.query(method, k=3), thrice.query(method, k=3)
        assert q1.subsets == q3.subsets
        np.testing.assert_array_equal(q1.policies, q3.policies)
        assert q3.evoi == pytest.approx(q1.evoi, rel=1e-12)
        np.testing.assert_allclose(
            evoi.posterior(thrice.prior, q3.responses, 0), evoi.posterior(once.prior, q1.responses, 0), rtol=1e-12
        )
    # Named rows are candidates as given, repeats and all.
    named = evoi.Model(p, features=features, weights=weights[[0, 1, 0]], names=["a", "b", "c"], gamma=0.9)
    assert named.candidate_names == ["a", "b", "c"] and named.samples_read is None
    # A bad weight is named by its row as given, not as merged.
    bad = weights[[0, 1, 0, 2]].copy()
    bad[3, 1] = np.nan
    with pytest.raises(evoi.InvalidInputError, match="weight 1 of candidate 3: NaN"):
        evoi.Model(p, features=features, weights=bad, gamma=0.9)
    with pytest.raises(evoi.InvalidInputError, match="prior: 2 probabilities for 3 rows"):
        evoi.Model(p, features=features, weights=weights[[0, 1, 0]], prior=[0.5, 0.5], gamma=0.9)
