"""The domain files converted from gymnasium (examples/domains/gymnasium): their checksums, 50
sampled candidates each, and, with the environment's own reward written as feature weights,
the optimal value a value iteration over the environment's own tables gives."""

import hashlib
import os
import re

import pytest

import evoi
from conftest import EXAMPLES

if os.environ.get("CI") == "true":
    import gymnasium as gym  # cargo xtask test installs it: never skipped under CI
else:
    gym = pytest.importorskip("gymnasium")

from test_gym import close, gym_value  # noqa: E402

FOLDER = EXAMPLES / "gymnasium"
# file: the environment, its keyword arguments, the episode length, and its own reward as
# weights of the file's features (convert.py checks that they give the environment's reward).
FILES = {
    "frozenlake-8x8.toml": ("FrozenLake-v1", {"map_name": "8x8", "is_slippery": True}, 100, {"goal": 1.0}),
    "cliffwalking.toml": ("CliffWalking-v1", {}, 100, {"cliff": -99.0, "step": -1.0}),
    "taxi.toml": ("Taxi-v4", {}, 200, {"delivered": 21.0, "illegal": -9.0, "step": -1.0}),
}


def test_the_files_are_as_converted():
    sums = (FOLDER / "SHA256SUMS").read_text().split("\n")
    listed = {line.split("  ")[1]: line.split("  ")[0] for line in sums if line}
    assert set(listed) == set(FILES)
    for file, digest in listed.items():
        assert hashlib.sha256((FOLDER / file).read_bytes()).hexdigest() == digest, file


@pytest.mark.parametrize("file", sorted(FILES))
def test_the_environments_own_reward_has_its_optimal_value(file, tmp_path):
    env_id, make, horizon, own = FILES[file]
    text = (FOLDER / file).read_text()
    sampled = evoi.load_domain(FOLDER / file)
    assert sampled.num_candidates == 50 and sampled.horizon == horizon
    # The same model with one candidate, the environment's own weights, instead of [sampled].
    weights = ", ".join(f"{name} = {w!r}" for name, w in own.items())
    head = text[: text.index("[sampled]")]
    assert re.search(r"^\[tabular\.features\]", head, re.M)
    path = tmp_path / file
    path.write_text(head + f'[[candidates]]\nname = "env"\nweights = {{ {weights} }}\n')
    model = evoi.load_domain(path)
    assert (model.num_states, model.num_actions) == (sampled.num_states, sampled.num_actions)
    expected = gym_value(gym.make(env_id, **make), horizon)
    got = model.query("greedy", k=1).value_without_asking
    assert close(got, expected), (file, got, expected)
