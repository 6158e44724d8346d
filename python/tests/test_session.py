"""A three-round session: Bayes' rule after each answer, undo, "about equal", and the plan."""

import numpy as np

import evoi
from conftest import EXAMPLES


def test_three_rounds_with_undo():
    model = evoi.load_domain(EXAMPLES / "rock-collection.toml")
    # (beta 1: a query built for a sharper operator can settle the belief in one answer.)
    session = evoi.Session(model, k=2, method="greedy", seed=1, beta=1.0)
    np.testing.assert_array_equal(session.belief, model.prior)
    answers = [0, 1, 0]
    asked = []
    for round_number, answer in enumerate(answers, start=1):
        q = session.question()
        assert q.round == round_number and q.num_options == 2
        before = session.belief
        after = session.answer(answer)
        # The library's posterior of the question's own response model, to the last bit, and
        # Bayes' rule computed here.
        np.testing.assert_array_equal(after, evoi.posterior(before, q.responses, answer))
        bayes = before * q.responses[:, answer]
        np.testing.assert_allclose(after, bayes / bayes.sum(), rtol=1e-14, atol=0)
        np.testing.assert_array_equal(session.belief, after)
        asked.append(q)
    assert [r[0] for r in session.rounds] == answers
    np.testing.assert_array_equal(session.rounds[0][1], model.prior)

    # Undo restores the belief before round 3 exactly, and asks round 3's question again.
    assert session.undo()
    np.testing.assert_array_equal(session.belief, session.rounds[-1][2])
    again = session.question()
    assert again.round == 3
    np.testing.assert_array_equal(again.policies, asked[2].policies)
    np.testing.assert_array_equal(again.responses, asked[2].responses)

    policy, value = session.plan()
    solved = model.solve(session.belief)
    np.testing.assert_array_equal(policy, solved[0])
    assert value == solved[1]
    # The plan's value under the belief is the belief-weighted mean of its values.
    assert abs(np.dot(session.belief, model.values(policy)) - value) <= 1e-12 * max(abs(value), 1.0)


def test_about_equal_and_certainty():
    model = evoi.load_domain(EXAMPLES / "tabular.toml")
    # Values (risky, safe): speed (0.9, 0.2), safety (-1.4, 1.0). Within 1.0 of each other,
    # speed's two are "about equal" and safety's are not: that answer means speed.
    # The largest range of a candidate's values is safety's 2.4: half of it is 1.2.
    session = evoi.Session(model, k=2, method="optimal", about_equal=0.5)
    q = session.question()
    assert q.responses.shape == (2, 3)
    np.testing.assert_array_equal(q.responses[:, 2], [1.0, 0.0])
    after = session.about_equal()
    np.testing.assert_array_equal(after, [1.0, 0.0])
    np.testing.assert_array_equal(after, evoi.posterior(model.prior, q.responses, 2))
    assert session.rounds[-1][0] == q.num_options
    # A noiseless answer separates the two candidates: nothing is left to ask.
    certain = evoi.Session(model, k=2, method="optimal", about_equal="off")
    q = certain.question()
    certain.answer(certain.simulated_answer(1))
    np.testing.assert_array_equal(certain.belief, [0.0, 1.0])
    assert certain.question() is None
    assert not evoi.Session(model).undo()


def test_trajectory_session_on_a_grid():
    model = evoi.load_domain(EXAMPLES / "custom-world.toml")
    session = evoi.Session(model, k=2, method="query-projection", seed=2)
    q = session.question()
    assert q.kind == "trajectory" and q.trajectories.shape[0] == 2
    after = session.answer(session.simulated_answer(0))
    np.testing.assert_array_equal(after, evoi.posterior(model.prior, q.responses, session.rounds[0][0]))


def test_a_ranking_answers_as_at_the_terminal():
    """A ranking of three plans (a list, best first): Bayes' rule with the Plackett-Luce
    likelihoods of the question's values, computed here; the same belief, bit for bit, as
    `evoi elicit` answered with the same ranking; bad rankings refused."""
    import itertools
    import json
    import subprocess
    import tempfile

    from conftest import evoi_bin

    beta = 2.0
    model = evoi.load_domain(EXAMPLES / "rock-collection.toml")
    session = evoi.Session(model, k=3, method="greedy", beta=beta, about_equal="off", rounds=1)
    q = session.question()
    assert q.num_options == 3
    for bad in ([0, 0, 1], [0, 1], [0, 1, 5], [True, 0, 1], ["a", 0, 1], "012", range(10**15), itertools.count()):
        try:
            session.answer(bad)
        except evoi.InvalidInputError as e:
            assert "ranking" in str(e), str(e)
        else:
            raise AssertionError(f"{bad} was accepted")
    order = [2, 0, 1]
    before = session.belief
    after = session.answer(order)
    # P(order | r) = prod_i exp(beta v_(i)) / sum_{l >= i} exp(beta v_(l)).
    v = q.values
    likelihood = np.ones(len(before))
    for i in range(3):
        rest = v[:, order[i:]]
        likelihood *= np.exp(beta * v[:, order[i]]) / np.exp(beta * rest).sum(axis=1)
    bayes = before * likelihood
    np.testing.assert_allclose(after, bayes / bayes.sum(), rtol=1e-12, atol=0)
    assert session.rounds[0][0] == order
    # A tuple or a numpy array ranks alike.
    for given in (tuple(order), np.array(order)):
        again = evoi.Session(model, k=3, method="greedy", beta=beta, about_equal="off", rounds=1)
        again.question()
        np.testing.assert_array_equal(again.answer(given), after)

    with tempfile.TemporaryDirectory() as tmp:
        transcript = f"{tmp}/t.json"
        args = [str(evoi_bin()), "elicit", str(EXAMPLES / "rock-collection.toml"), "--k", "3"]
        args += ["--method", "greedy", "--beta", "2", "--about-equal", "off", "--rounds", "1"]
        out = subprocess.run(args + ["--transcript", transcript], input="3 1 2\n", capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        with open(transcript) as f:
            saved = json.load(f)
    assert saved["rounds"][0]["answer"] == [3, 1, 2]
    np.testing.assert_array_equal(np.array(saved["final_belief"]), after)


def test_a_simulated_operator_who_ranks_answers_with_lists_as_the_command_line_does():
    """ranked_answers=True: the simulated operator's answers are rankings (lists), and a study
    of them gives the rows `evoi simulate --rank` writes, byte for byte."""
    import subprocess
    import tempfile

    from conftest import evoi_bin

    model = evoi.load_domain(EXAMPLES / "rock-collection.toml")
    session = evoi.Session(model, k=3, method="greedy", beta=0.5, about_equal="off", truth=1, ranked_answers=True)
    session.question()
    answer = session.answer_simulated()
    assert isinstance(answer, list) and sorted(answer) == [0, 1, 2]
    assert session.rounds[0][0] == answer

    study = evoi.study(model, 3, ["greedy"], rounds=2, seeds=2, beta=0.5, ranked_answers=True)
    with tempfile.TemporaryDirectory() as tmp:
        args = [str(evoi_bin()), "simulate", str(EXAMPLES / "rock-collection.toml"), "--k", "3"]
        args += ["--methods", "greedy", "--rounds", "2", "--seeds", "2", "--beta", "0.5", "--rank", "--out", tmp]
        out = subprocess.run(args, capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        with open(f"{tmp}/simulate.csv") as f:
            assert study.rows == f.read()
