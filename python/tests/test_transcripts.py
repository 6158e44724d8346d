"""One transcript format for every front end: a session saved by `evoi elicit` resumes in
Python, and one saved by Python resumes at the terminal (`evoi elicit --resume FILE` alone) and
in the browser server (`evoi serve --resume FILE`), each continuing to the questions and
beliefs an uninterrupted session has."""

import json
import subprocess
import urllib.request

import numpy as np
import pytest

import evoi
from conftest import EXAMPLES, evoi_bin

ROCK = EXAMPLES / "rock-collection.toml"


def run_evoi(*args, stdin=""):
    out = subprocess.run([str(evoi_bin()), *map(str, args)], input=stdin, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr + out.stdout
    return out.stdout


def test_a_terminal_transcript_resumes_in_python(tmp_path):
    saved = tmp_path / "terminal.json"
    # (beta 0.5: queries built for a sharper operator settle the belief before round 4.)
    args = ("elicit", ROCK, "--k", 2, "--method", "greedy", "--beta", 0.5, "--operator", "candidate:3")
    run_evoi(*args, "--rounds", 2, "--transcript", saved)
    whole = tmp_path / "whole.json"
    run_evoi(*args, "--rounds", 4, "--transcript", whole)
    model = evoi.load_domain(ROCK)
    session = evoi.Session.resume(model, saved, rounds=4)
    assert len(session.rounds) == 2
    np.testing.assert_array_equal(session.belief, json.loads(saved.read_text())["final_belief"])
    # The simulated operator of the transcript answers on, as the uninterrupted one did.
    while session.question() is not None:
        session.answer_simulated()
    expected = json.loads(whole.read_text())
    # (Answer "=" is "about equal", the answer after the k = 2 options.)
    assert [r[0] for r in session.rounds] == [2 if r["answer"] == "=" else r["answer"] - 1 for r in expected["rounds"]]
    np.testing.assert_array_equal(session.belief, expected["final_belief"])
    assert "asked all 4 rounds" in session.stopped


def test_a_python_transcript_resumes_at_the_terminal_and_in_the_browser_server(tmp_path):
    model = evoi.load_domain(ROCK)
    session = evoi.Session(model, k=2, method="greedy", beta=0.1, seed=4)
    for answer in (0, 1):
        session.question()
        session.answer(answer)
    saved = tmp_path / "python.json"
    session.save(saved)
    assert json.loads(session.transcript()) == json.loads(saved.read_text())
    # The terminal continues it with `--resume` alone: the same next question.
    nxt = session.question()
    text = run_evoi("elicit", ROCK, "--resume", saved, "--transcript", tmp_path / "on.json", stdin="1\nq\n")
    assert "Resumed after 2 answered rounds." in text
    # Its worth in four significant digits, as the terminal writes it.
    assert f"== Round 3 ==\nThis question is worth {nxt.evoi:#.4g} to the robot" in text
    on = json.loads((tmp_path / "on.json").read_text())
    assert len(on["rounds"]) == 3 and on["rounds"][2]["query"]["evoi"] == nxt.evoi
    session.answer(0)
    np.testing.assert_array_equal(on["rounds"][2]["posterior"], session.belief)
    # The browser server's new sessions continue it too.
    server = subprocess.Popen(
        [str(evoi_bin()), "serve", str(ROCK), "--resume", str(saved), "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        url = next(line.strip() for line in server.stdout if line.strip().startswith("http://"))
        base, token = url.split("/?token=")
        request = urllib.request.Request(f"{base}/api/sessions", method="POST", data=b"", headers={"X-Evoi-Token": token})
        with urllib.request.urlopen(request, timeout=120) as reply:
            state = json.loads(reply.read())
    finally:
        server.kill()
        server.wait()
    assert state["answered"] == 2
    assert state["question"]["round"] == 3 and state["question"]["evoi"] == nxt.evoi
    np.testing.assert_array_equal(state["belief"], session.rounds[1][2])


def test_a_transcript_of_another_version_or_domain_is_refused_by_name(tmp_path):
    model = evoi.load_domain(ROCK)
    session = evoi.Session(model, k=2, method="greedy")
    session.question()
    session.answer(0)
    text = session.transcript()
    with pytest.raises(evoi.InvalidInputError, match="evoi-transcript/1"):
        evoi.Session.from_json(model, text.replace("evoi-transcript/2", "evoi-transcript/1"))
    with pytest.raises(evoi.InvalidInputError, match="another model"):
        evoi.Session.from_json(evoi.load_domain(EXAMPLES / "tabular.toml"), text)
    # A file that is not a transcript is never replaced.
    mine = tmp_path / "notes.json"
    mine.write_text('{"my": "notes"}')
    with pytest.raises(evoi.InvalidInputError, match="not an evoi transcript"):
        session.save(mine)
    assert mine.read_text() == '{"my": "notes"}'


def test_saving_again_continues_but_another_sessions_rounds_need_overwrite(tmp_path):
    model = evoi.load_domain(ROCK)
    first = evoi.Session(model, k=2, method="greedy")
    first.question()
    first.answer(0)
    saved = tmp_path / "t.json"
    first.save(saved)
    # The same session, further on, saves over its earlier transcript.
    first.question()
    first.answer(1)
    first.save(saved)
    assert len(json.loads(saved.read_text())["rounds"]) == 2
    # Another session does not replace those rounds unless told to.
    other = evoi.Session(model, k=2, method="greedy", seed=3)
    with pytest.raises(evoi.InvalidInputError, match="2 answered round"):
        other.save(saved)
    assert len(json.loads(saved.read_text())["rounds"]) == 2
    other.save(saved, overwrite=True)
    assert json.loads(saved.read_text())["rounds"] == []
