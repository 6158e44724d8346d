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
    return p, rng.normal(size=(n, s, a)), np.arange(s - 1, s)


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
    assert (st.epu, st.evoi) == (t.epu, t.evoi)
    assert q.value_without_asking == model.solve()[1]
    assert q.epu <= q.epu_upper_bound and q.relative_gap >= 0
