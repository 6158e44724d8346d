"""Environments in and policies out: FrozenLake 8x8, CliffWalking and Taxi through
`from_gymnasium`, and three of seals' tabular environments through `from_seals`. Each
environment's own optimal value equals a value iteration written here from the environment's
own tables; a greedy query and a 3-round session run on each with perturbed candidates; the
rollout example's mean return is within 3 standard errors of the exact value."""

import os
import subprocess
import sys

import numpy as np
import pytest

import evoi
from conftest import ROOT

if os.environ.get("CI") == "true":
    import gymnasium as gym  # cargo xtask test installs it: never skipped under CI
    import seals  # noqa: F401
else:
    gym = pytest.importorskip("gymnasium")
    pytest.importorskip("seals")

GYMNASIUM = [
    ("FrozenLake-v1", {"map_name": "8x8"}, None),
    ("CliffWalking-v1", {}, 100),
    ("Taxi-v4", {}, None),
]
SEALS = ["seals/CliffWorld7x4-v0", "seals/RiskyPath-v0", "seals/Branching-v0"]


def close(a, b):
    return abs(a - b) <= 1e-9 * max(abs(a), abs(b), 1.0)


def gym_value(env, horizon):
    """max_pi E[sum of rewards over `horizon` steps] from the start, by backward induction over
    the environment's P, an episode ending at a transition marked done."""
    u = env.unwrapped
    n, a = len(u.P), len(u.P[0])
    v = np.zeros(n)
    for _ in range(horizon):
        q = np.zeros((n, a))
        for s in range(n):
            for b in range(a):
                q[s, b] = sum(p * (r + (0.0 if done else v[t])) for p, t, r, done in u.P[s][b])
        v = q.max(axis=1)
    return float(u.initial_state_distrib @ v)


def seals_value(env):
    """The same over seals' matrices: the reward of (s, a, s') at each of `horizon` steps."""
    u = env.unwrapped
    t, r = u.transition_matrix, u.reward_matrix
    horizon = u.horizon or env.spec.max_episode_steps
    v = np.zeros(t.shape[0])
    for _ in range(horizon):
        if r.ndim == 3:
            q = (t * (r + v[None, None, :])).sum(axis=2)
        else:
            own = r[:, None] if r.ndim == 1 else r
            q = own + t @ v
        v = q.max(axis=1)
    return float(u.initial_state_dist @ v)


def ask_and_answer(model):
    """A greedy query of 2 options and a 3-round session answered by candidate 1."""
    q = model.query("greedy", k=2)
    bound = q.epu_upper_bound
    assert q.evoi >= 0.0 and q.epu <= bound + 1e-12 * max(abs(bound), 1.0)
    session = evoi.Session(model, k=2, method="greedy", rounds=3, truth=1)
    while session.question() is not None:
        session.answer_simulated()
    assert 1 <= len(session.rounds) <= 3, session.stopped
    policy, value = session.plan()
    assert policy.shape == (model.num_states,) and np.isfinite(value)


def perturbations(states, seed, scale):
    """Two candidates beside the environment's reward, of its scale (its largest |reward|), so
    that their plans differ from its."""
    rng = np.random.default_rng(seed)
    return {
        "likes some states": rng.normal(0.0, 2.0 * scale, states),
        "dislikes others": -rng.exponential(2.0 * scale, states),
    }


@pytest.mark.parametrize("name,make,horizon", GYMNASIUM)
def test_gymnasium_environments(name, make, horizon):
    env = gym.make(name, **make)
    model = evoi.from_gymnasium(env, horizon=horizon)
    steps = horizon or env.spec.max_episode_steps
    assert (model.num_candidates, model.horizon, model.candidate_names) == (1, steps, ["env"])
    _, value = model.solve()
    expected = gym_value(env, steps)
    assert close(value, expected), (name, value, expected)
    states = len(env.unwrapped.P)
    scale = max(abs(r) for s in env.unwrapped.P.values() for rows in s.values() for _, _, r, _ in rows)
    perturbed = evoi.from_gymnasium(env, horizon=horizon, perturbations=perturbations(states, 7, scale))
    assert perturbed.candidate_names == ["env", "likes some states", "dislikes others"]
    # The environment's own reward is candidate 0 still.
    assert close(perturbed.values(model.solve()[0])[0], value)
    ask_and_answer(perturbed)


def test_gymnasium_names_and_grids():
    lake = evoi.from_gymnasium("FrozenLake-v1", make={"map_name": "8x8"})
    assert lake.grid == (8, 8) and lake.name == "FrozenLake-v1"
    cliff = evoi.from_gymnasium("CliffWalking-v1", horizon=50)
    assert cliff.grid == (12, 4)
    taxi = evoi.from_gymnasium(gym.make("Taxi-v4"))
    assert taxi.grid is None and taxi.num_actions == 6


@pytest.mark.parametrize("name", SEALS)
def test_seals_environments(name):
    env = gym.make(name)
    model = evoi.from_seals(env)
    _, value = model.solve()
    expected = seals_value(env)
    assert close(value, expected), (name, value, expected)
    states = env.unwrapped.transition_matrix.shape[0]
    scale = float(np.abs(env.unwrapped.reward_matrix).max())
    ask_and_answer(evoi.from_seals(env, perturbations=perturbations(states, 3, scale)))


def test_a_policy_acts_in_its_environment():
    env = gym.make("seals/CliffWorld7x4-v0")
    model = evoi.from_seals(env)
    policy, _ = model.solve()
    act = evoi.as_gymnasium_policy(policy, model, env=env)
    states = env.unwrapped.transition_matrix.shape[0]
    observations = env.unwrapped.observation_matrix
    # At step t in state s, the action of the unrolled state t * S + s, by index or by the
    # state's observation vector.
    for t in range(model.horizon):
        for s in range(states):
            assert act(s, t) == policy[t * states + s] == act(observations[s], t)
    obs, _ = env.reset(seed=0)
    for t in range(model.horizon):
        obs, _, terminated, truncated, _ = env.step(act(obs, t))
        if terminated or truncated:
            break
    for bad_t in [model.horizon, -1, 1.5]:
        with pytest.raises(evoi.InvalidInputError, match="steps 0 to"):
            act(0, bad_t)
    for bad_obs in [states, -1, 2.0]:
        with pytest.raises(evoi.InvalidInputError, match="not a state"):
            act(bad_obs, 0)
    lake = evoi.from_gymnasium("FrozenLake-v1", make={"map_name": "8x8"}, gamma=0.95)
    stationary = evoi.as_gymnasium_policy(lake.solve()[0], lake)
    assert [stationary(s) for s in range(64)] == list(lake.solve()[0])


def test_what_cannot_be_read_is_refused():
    with pytest.raises(evoi.InvalidInputError, match="not one of seals' tabular environments"):
        evoi.from_seals("seals/LargestSum-v0")
    with pytest.raises(evoi.InvalidInputError, match="no tabular model"):
        evoi.from_gymnasium("CartPole-v1")
    with pytest.raises(evoi.InvalidInputError, match="no time limit"):
        evoi.from_gymnasium("CliffWalking-v1")
    with pytest.raises(evoi.InvalidInputError, match="perturbation 'x': shape"):
        evoi.from_gymnasium("Taxi-v4", perturbations={"x": np.zeros(3)})
    with pytest.raises(evoi.InvalidInputError, match="one of them"):
        evoi.from_gymnasium("Taxi-v4", rewards=np.zeros((2, 500)), perturbations={"x": np.zeros(500)})


def test_without_the_package_the_function_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "gymnasium", None)
    with pytest.raises(ImportError, match=r"pip install 'evoi\[gym\]'"):
        evoi.from_gymnasium("FrozenLake-v1")
    monkeypatch.setitem(sys.modules, "gymnasium", gym)
    monkeypatch.setitem(sys.modules, "seals", None)
    with pytest.raises(ImportError, match=r"needs the seals package: pip install 'evoi\[seals\]'"):
        evoi.from_seals("seals/CliffWorld7x4-v0")


def test_the_rollout_example_is_within_three_standard_errors():
    out = subprocess.run(
        [sys.executable, "-W", "ignore", str(ROOT / "python" / "examples" / "gymnasium_rollout.py")],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    assert "mean return over 1000 episodes" in out.stdout and "(within 3)" in out.stdout, out.stdout
