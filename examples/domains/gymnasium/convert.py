"""Converts three of gymnasium's toy-text environments into evoi domain files with named pair
features and 50 candidates drawn from a documented prior. Run from the repository root with
gymnasium installed:

    python examples/domains/gymnasium/convert.py

It writes frozenlake-8x8.toml, cliffwalking.toml and taxi.toml beside itself, and SHA256SUMS.
The tables are read by `evoi.gym.gymnasium_tables`, as `evoi.from_gymnasium` reads them, so a
file and `from_gymnasium` give the same model. Each feature's value at a (state, action) pair is
the probability of a kind of transition, so the environment's own reward is a weighting of the
features (the script checks it to 1e-12); the prior draws weights around that weighting.
"""

import hashlib
import sys
from pathlib import Path

import gymnasium
import numpy as np

from evoi.gym import gymnasium_tables

HERE = Path(__file__).resolve().parent

# file, environment id and keyword arguments, a title, the features (name -> which transitions
# count: a function of (reward, done)), the environment's own reward as feature weights, and
# the prior of each weight (normal: mean, sd), wide enough that the candidates disagree about
# the best plan (centred on the environment's own weights, every candidate of CliffWalking and
# Taxi would share one).
ENVIRONMENTS = [
    (
        "frozenlake-8x8.toml",
        "FrozenLake-v1",
        {"map_name": "8x8", "is_slippery": True},
        "FrozenLake 8x8 (slippery)",
        {"goal": lambda r, done: r > 0, "hole": lambda r, done: done and r == 0, "step": None},
        {"goal": 1.0, "hole": 0.0, "step": 0.0},
        {"goal": (1.0, 0.5), "hole": (-0.5, 0.5), "step": (-0.01, 0.01)},
    ),
    (
        "cliffwalking.toml",
        "CliffWalking-v1",
        {},
        "CliffWalking",
        {"cliff": lambda r, done: r == -100, "goal": lambda r, done: done, "step": None},
        {"cliff": -99.0, "goal": 0.0, "step": -1.0},
        {"cliff": (-50.0, 50.0), "goal": (0.0, 20.0), "step": (-0.5, 0.5)},
    ),
    (
        "taxi.toml",
        "Taxi-v4",
        {},
        "Taxi",
        {"delivered": lambda r, done: r == 20, "illegal": lambda r, done: r == -10, "step": None},
        {"delivered": 21.0, "illegal": -9.0, "step": -1.0},
        {"delivered": (10.0, 10.0), "illegal": (-5.0, 5.0), "step": (-0.5, 0.5)},
    ),
]
COUNT = 50
SEED = 2017
# CliffWalking has no time limit (some policies never end its episodes): 100 steps here, as
# this project's tests of from_gymnasium give it.
HORIZONS = {"CliffWalking-v1": 100}


def number(x: float) -> str:
    """A float as TOML, round-tripping exactly."""
    return repr(float(x))


def convert(file, env_id, make, title, features, own, prior):
    env = gymnasium.make(env_id, **make)
    t = gymnasium_tables(env)
    transitions, rewards, start, terminal, rows = t["transitions"], t["rewards"], t["start"], t["terminal"], t["rows"]
    s_count, a_count = rewards.shape
    limit = env.spec.max_episode_steps
    horizon = limit or HORIZONS[env_id]
    # Feature values per pair: the probability of the transitions that count (1 for "step").
    values = {}
    for name, counts in features.items():
        v = np.zeros((s_count, a_count))
        for s in range(s_count):
            for a in range(a_count):
                v[s, a] = 1.0 if counts is None else sum(p for p, _, r, done in rows[s][a] if counts(r, done))
        values[name] = v
    live = ~terminal
    weighted = sum(own[name] * values[name] for name in features)
    gap = np.abs(weighted - rewards)[live].max()
    assert gap <= 1e-12 * max(1.0, np.abs(rewards).max()), f"{env_id}: the features miss the reward by {gap}"
    lines = [
        f"# {title}, converted from gymnasium {gymnasium.__version__}'s {env_id}"
        + (f" ({', '.join(f'{k}={v!r}' for k, v in make.items())})" if make else "")
        + " by convert.py (beside this file; SHA256SUMS holds this file's checksum).",
        "# Features: each is the probability, at a (state, action) pair, of a kind of transition;",
        "# the environment's own reward is " + " + ".join(f"{w:g} x {n}" for n, w in own.items()) + ".",
        f"# The {COUNT} candidates are drawn with seed {SEED}, each weight from a normal distribution:",
        "# " + ", ".join(f"{n} ~ N({m:g}, {sd:g}^2)" for n, (m, sd) in prior.items()) + ".",
        "# The criterion is the episode as gymnasium runs it: undiscounted, "
        + (f"its time limit ({limit} steps) the horizon." if limit else f"for {horizon} steps (gymnasium sets no time limit)."),
        f'name = "{title}"',
        "",
        "[tabular]",
        f"states = {s_count}",
        f"actions = {a_count}",
    ]
    starts = np.nonzero(start)[0]
    if len(starts) == 1:
        lines.append(f"start = {starts[0]}")
    else:
        lines.append("start_distribution = [" + ", ".join(f"{{ state = {s}, p = {number(start[s])} }}" for s in starts) + "]")
    lines += [
        "terminal = [" + ", ".join(str(s) for s in np.nonzero(terminal)[0]) + "]",
        'criterion = "finite-horizon"',
        f"horizon = {horizon}",
        "transitions = [",
    ]
    for s in np.nonzero(live)[0]:
        for a in range(a_count):
            to = ", ".join(f"{{ state = {n}, p = {number(transitions[s, a, n])} }}" for n in np.nonzero(transitions[s, a])[0])
            lines.append(f"  {{ state = {s}, action = {a}, to = [{to}] }},")
    lines += ["]", "", "[tabular.features]"]
    for name in sorted(features):
        v = values[name]
        pairs = [(s, a) for s in np.nonzero(live)[0] for a in range(a_count) if v[s, a] != 0.0]
        lines.append(f"{name} = [")
        lines += [f"  {{ state = {s}, action = {a}, value = {number(v[s, a])} }}," for s, a in pairs]
        lines.append("]")
    lines += ["", "[sampled]", f"count = {COUNT}", f"seed = {SEED}", 'name_prefix = "candidate"', "", "[sampled.weights]"]
    for name in sorted(prior):
        m, sd = prior[name]
        lines.append(f'{name} = {{ distribution = "normal", mean = {number(m)}, sd = {number(sd)} }}')
    text = "\n".join(lines) + "\n"
    (HERE / file).write_text(text)
    return f"{hashlib.sha256(text.encode()).hexdigest()}  {file}\n"


def main():
    sums = "".join(convert(*e) for e in ENVIRONMENTS)
    (HERE / "SHA256SUMS").write_text(sums)
    sys.stdout.write(sums)


if __name__ == "__main__":
    main()
