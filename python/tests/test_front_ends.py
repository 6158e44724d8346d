"""One question through every front end: `evoi query --format json`, `Model.query`,
`Session.question` and the question of `evoi serve`'s first session give the same query,
responses, EUS, EPU and EVOI, to the last bit, for every registry method under a noiseless
operator, a Boltzmann one (beta 2) and one who may answer "about equal", on rock collection,
driving and a tabular domain file."""

import json
import subprocess
import urllib.request

import numpy as np
import pytest

import evoi
from conftest import EXAMPLES, evoi_bin

# (file, k, trajectory length): the tabular model's episodes last two steps.
DOMAINS = [("rock-collection.toml", 3, 4), ("driving.toml", 3, 4), ("tabular.toml", 2, 1)]
# Keyword arguments and their flags.
OPERATORS = {
    "noiseless": ({"about_equal": "off"}, ["--about-equal", "off"]),
    "boltzmann": ({"beta": 2.0, "about_equal": "off"}, ["--beta", "2", "--about-equal", "off"]),
    "about-equal": ({"about_equal": 0.05}, ["--about-equal", "0.05"]),
}
CASES = [(d, m, o) for d in DOMAINS for m in evoi.METHODS for o in OPERATORS]


def served_question(file, k, method, flags):
    """The first question of a session of `evoi serve` with these settings (seed 0)."""
    args = [str(evoi_bin()), "serve", str(EXAMPLES / file), "--k", str(k), "--method", method, "--port", "0"]
    server = subprocess.Popen(args + flags, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        url = None
        for line in server.stdout:
            if line.strip().startswith("http://"):
                url = line.strip()
                break
        assert url, server.stderr.read()
        base, token = url.split("/?token=")
        request = urllib.request.Request(
            f"{base}/api/sessions", method="POST", data=b"", headers={"X-Evoi-Token": token}
        )
        with urllib.request.urlopen(request, timeout=120) as reply:
            return json.loads(reply.read())["question"]
    finally:
        server.kill()
        server.wait()


@pytest.mark.parametrize("domain,method,operator", CASES, ids=[f"{d[0]}-{m}-{o}" for d, m, o in CASES])
def test_every_front_end_asks_the_same_question(cli, domain, method, operator):
    file, k, length = domain
    kwargs, flags = OPERATORS[operator]
    flags = flags + ["--length", str(length)]
    model = evoi.load_domain(EXAMPLES / file)
    # The session's round 1 draws with its own seed; the other front ends are given it.
    # (Any EVOI is asked: a session stops below `min_evoi`, 1e-9 by default.)
    session = evoi.Session(model, k=k, method=method, seed=0, length=length, min_evoi=-1.0, **kwargs)
    asked = session.question()
    seed = asked.seed
    queried = model.query(method, k, seed=seed, length=length, **kwargs)
    printed = cli("query", EXAMPLES / file, "--k", k, "--method", method, "--seed", seed, "--format", "json", *flags)
    served = served_question(file, k, method, flags + ["--seed", "0", "--min-evoi", "-1"])
    assert served["seed"] == printed["seed"] == queried.seed == seed
    responses = np.array(printed["responses"])
    for got in (asked, queried):
        assert (got.method, got.kind, got.num_options) == (printed["method"], printed["kind"], printed["k"])
        np.testing.assert_array_equal(got.responses, responses)
        fields = ("eus", "epu", "evoi", "value_without_asking", "epu_upper_bound", "fewer_note")
        for field in fields + ("evoi_upper_bound", "certified_fraction", "criterion_value", "noiseless_built_epu"):
            assert getattr(got, field) == printed[field], field
        backend = printed["backend"] or {}
        assert (got.backend, got.backend_reason) == (backend.get("ran"), backend.get("reason"))
        assert got.operator == printed["operator"]["description"]
        assert got.about_equal_threshold == printed["operator"]["about_equal_threshold"]
    np.testing.assert_array_equal(np.array(served["responses"]), responses)
    for field in ("eus", "epu", "evoi", "value_without_asking"):
        assert served[field] == printed[field], field
    assert served["operator"] == printed["operator"]["description"]
    assert served["fewer_note"] == printed["fewer_note"]
    assert (served["backend"], served["backend_reason"]) == (backend.get("ran"), backend.get("reason"))
    # The options themselves.
    if printed["kind"] == "policy":
        np.testing.assert_array_equal(asked.policies, queried.policies)
        assert asked.subsets == queried.subsets == [o["subset"] for o in printed["options"]]
        assert [o["states"] for o in served["options"]] == [o["states"] for o in printed["options"]]
    else:
        np.testing.assert_array_equal(asked.trajectories, queried.trajectories)
        start = printed["start"]
        assert asked.start == queried.start == start
        for got, o in zip(asked.trajectories, printed["options"]):
            assert [s for s in got if s >= 0] == o["states"]
        assert [o["states"] for o in served["options"]] == [[start] + o["states"] for o in printed["options"]]
