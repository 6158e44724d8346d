"""Every method gives in Python what `evoi query --format json` gives, on the shipped examples."""

import json

import numpy as np
import pytest

import evoi
from conftest import EXAMPLES

# Every method on the five-candidate rock instance; on the others, one of each kind of method
# (the 200-candidate sampled garden rules out `optimal`, exact up to 18 candidates).
CASES = [("rock-collection.toml", m) for m in evoi.METHODS] + [
    (file, m)
    for file in ("custom-world.toml", "driving.toml", "sampled-world.toml", "tabular.toml")
    for m in ("greedy", "best-known", "sampling-10", "query-projection", "random")
]


def numbers(x):
    return None if x is None else np.asarray(x, dtype=float)


@pytest.mark.parametrize("file,method", CASES, ids=[f"{f}-{m}" for f, m in CASES])
def test_query_equals_cli_json(cli, file, method):
    path = EXAMPLES / file
    # The tabular model's episodes last two steps, so no state has more than one to go.
    length = 1 if file == "tabular.toml" else 4
    args = ("--k", 2, "--method", method, "--seed", 3, "--length", length, "--format", "json")
    expected = cli("query", path, *args)
    model = evoi.load_domain(path)
    got = model.query(method, expected["k"], seed=3, length=length)
    assert got.method == expected["method"]
    assert got.kind == expected["kind"]
    assert got.num_options == len(expected["options"])
    # The JSON holds every float exactly (shortest round-trip form): equal to the last bit.
    np.testing.assert_array_equal(got.responses, np.array(expected["responses"]))
    for field in (
        "eus",
        "epu",
        "evoi",
        "value_without_asking",
        "epu_upper_bound",
        "relative_gap",
        "evoi_upper_bound",
        "certified_fraction",
        "criterion_value",
        "noiseless_built_epu",
    ):
        assert getattr(got, field) == expected[field], field
    np.testing.assert_array_equal(expected["belief"], model.prior)
    if got.kind == "policy":
        assert got.subsets == [o["subset"] for o in expected["options"]]
        assert got.policies.shape == (got.num_options, model.num_states)
    else:
        assert got.start == expected["start"]
        for row, option in zip(got.trajectories, expected["options"]):
            assert [s for s in row if s >= 0] == option["states"]


def test_session_equals_cli_elicit_transcript(cli, tmp_path):
    # A simulated Boltzmann operator holding candidate 2 answers three rounds of `evoi elicit`
    # and of a Python session with the same options: the same questions, answers and beliefs.
    path = EXAMPLES / "rock-collection.toml"
    transcript = tmp_path / "transcript.json"
    cli(
        "elicit", path, "--k", 2, "--method", "greedy", "--seed", 5, "--beta", 4, "--about-equal", "off",
        "--operator", "candidate:2", "--rounds", 3, "--transcript", transcript, json_out=False,
    )
    rounds = json.loads(transcript.read_text())["rounds"]
    assert len(rounds) == 3
    session = evoi.Session(evoi.load_domain(path), k=2, method="greedy", seed=5, beta=4.0, about_equal="off")
    for r in rounds:
        q = session.question()
        assert q.round == r["round"]
        assert q.evoi == r["query"]["evoi"]
        np.testing.assert_array_equal(q.responses, np.array(r["query"]["responses"]))
        np.testing.assert_array_equal(session.belief, r["before"])
        answer = session.simulated_answer(2)
        assert answer + 1 == r["answer"]
        np.testing.assert_array_equal(session.answer(answer), r["posterior"])
