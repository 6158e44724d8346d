"""Each exception class is raised for its kind of bad input, with the library's message."""

import numpy as np
import pytest

import evoi
from conftest import EXAMPLES


def corridor(**kwargs):
    """State 0 moves to the terminal state 1 with either action; two candidates."""
    p = np.zeros((2, 2, 2))
    p[0, :, 1] = 1.0
    return evoi.Model(p, np.array([[1.0, 0.0], [0.0, 0.0]]), terminal=[1], **kwargs)


def test_hierarchy():
    for cls in (evoi.InvalidInputError, evoi.SolverError, evoi.LimitError):
        assert issubclass(cls, evoi.EvoiError)
    assert issubclass(evoi.EvoiError, Exception)


def uniform(s, a, **kwargs):
    """S states, A actions, every move to a uniformly random state; discounted."""
    if "features" in kwargs:
        kwargs["weights"] = np.ones((1, kwargs["features"].shape[-1]))
    return evoi.Model(np.full((s, a, s), 1 / s), gamma=0.9, **kwargs)


@pytest.mark.parametrize(
    "build,message",
    [
        (lambda: evoi.Model(np.zeros((2, 2, 3)), np.zeros((1, 2))), "shape [2, 2, 3], expected a numpy array (S, A, S)"),
        (lambda: evoi.Model(np.full((2, 1, 2), 0.7), np.zeros((1, 2)), terminal=[1]), "sum to 1.4"),
        (lambda: evoi.Model(np.zeros((2, 1, 2)), np.zeros((1, 2)), terminal=[1]), "no transition given"),
        (lambda: corridor(prior=[0.5, 0.25, 0.25]), "3"),
        (lambda: corridor(prior=[1.5]), "probabilit"),
        (lambda: corridor(start=5), "start: 5 is out of range"),
        (lambda: evoi.Model(np.zeros((2, 1, 2)), np.zeros((1, 2)), terminal=[0.5]), "expected integers"),
        (lambda: corridor(gamma=0.9, horizon=3), "not both"),
        (lambda: corridor(gamma=1.5), "discount factor 1.5"),
        (lambda: corridor(names=["a"]), "candidate names: 1 given for 2"),
        (lambda: corridor(names=["a", "a"]), "candidate 1's name \"a\" repeats candidate 0's"),
        (lambda: corridor(names=["a", " "]), "candidate 1's name is empty"),
        # Shapes are checked against the model, not only by their number of entries.
        (lambda: uniform(2, 3, rewards=np.zeros((1, 3, 2))), "shape [1, 3, 2] for 2 states and 3"),
        (lambda: uniform(2, 3, rewards=np.zeros((1, 3))), "shape [1, 3] for 2 states"),
        (lambda: uniform(3, 2, features=np.ones((2, 1))), "features: an array of shape [2, 1] for 3 states"),
        (lambda: uniform(3, 2, features=np.ones((2, 3, 1))), "features: an array of shape [2, 3, 1]"),
        (lambda: evoi.Model([np.eye(2), np.eye(3)], np.zeros((1, 2))), "transitions[1]: 3 states, but the model has 2"),
        (lambda: evoi.Model([([0], [1], [1.0])], np.zeros((1,))), "do not say how many states"),
        (lambda: corridor().values(np.array([0, 2**63], dtype=np.uint64)), "above 9223372036854775807"),
        (lambda: corridor().score_trajectories(0, [[1, -1, 1]]), "a state after -1"),
        (lambda: corridor().query("greedy", 0), "k = 0"),
        (lambda: corridor().query("greedy", 2, about_equal="sometimes"), "about_equal"),
        (lambda: corridor().query("greedy", 2, about_equal=1.5), "about_equal = 1.5"),
        (lambda: corridor().query("greedy", 2, starts="some"), "starts"),
        (lambda: corridor().query("greedy", 2, backend="fast"), "backend"),
        (lambda: corridor().query("sampling-0", 1), "at least one sample"),
        # Rewards whose sums would overflow: refused, as a domain file's are (once infinite values).
        (lambda: uniform(2, 1, rewards=np.full((1, 2), 1e308)), "largest reward accepted, 1e150"),
        (lambda: uniform(2, 1, rewards=np.full((1, 2, 1), -1e151)), "largest reward accepted, 1e150"),
        (lambda: uniform(2, 1, features=np.full((2, 1, 1), 1e200)), "linear reward"),
        (lambda: uniform(2, 1, rewards=np.zeros((1, 2), dtype=complex)), "rewards: complex numbers"),
        (lambda: corridor().query("fastest", 1), 'unknown method "fastest"'),
        (lambda: corridor().values([0, 2]), "action: 2 is out of range"),
        (lambda: corridor().solve([-0.25, 0.5]), "-0.25"),
        (lambda: evoi.rock(candidates=3, setting=7), "setting: 7"),
        (lambda: evoi.rock(candidates=0), "at least one reward candidate"),
        (lambda: evoi.load_domain(EXAMPLES / "no-such-file.toml"), "cannot read"),
        (lambda: evoi.parse_domain("[grid]\nwidth = 0\n", "bad.toml"), "bad.toml"),
        (lambda: evoi.posterior([0.5, 0.5], [[0.5, 0.6], [1.0, 0.0]], 0), "sum to 1.1"),
        (
            lambda: evoi.load_domain(EXAMPLES / "tabular.toml").query("query-projection", 2, length=4),
            "no start state has 4 steps to go",
        ),
    ],
)
def test_invalid_input(build, message):
    with pytest.raises(evoi.InvalidInputError) as e:
        build()
    assert message in str(e.value)


def test_limit_optimal_past_18_candidates():
    model = evoi.rock(candidates=20, seed=1)
    with pytest.raises(evoi.LimitError, match="18"):
        model.query("optimal", 2)
    # The methods that serve any n answer, with their bound.
    q = model.query("best-known", 2)
    assert q.epu <= q.epu_upper_bound


class Huge:
    """A sparse matrix as scipy's look, of a trillion states: refused before any allocation."""

    shape = (10**12, 10**12)

    def tocoo(self):
        return self

    row = col = np.array([0])
    data = np.array([1.0])


@pytest.mark.parametrize(
    "transitions",
    # np.empty reserves its memory without touching it; the model refuses before copying it.
    [[Huge()], np.empty((1, 2**26, 1))],
    ids=["sparse-1e12", "dense-2^26-actions"],
)
def test_limit_before_allocating(transitions):
    with pytest.raises(evoi.LimitError, match="state-action pairs"):
        evoi.Model(transitions, None if isinstance(transitions, list) else np.zeros((1, 1)))


@pytest.mark.parametrize(
    "build,message",
    [
        # Broadcast views cost numpy nothing; a copy would be 28.8 GB, 8 TB and 16 GB.
        (lambda: evoi.Model(np.broadcast_to(0.0, (60000, 1, 60000)), np.zeros((1, 60000))), "holds 3600000000 numbers"),
        (lambda: uniform(2, 1, rewards=np.broadcast_to(0.0, (2**20, 2**20))), "holds 1099511627776 numbers"),
        (lambda: corridor().solve(np.broadcast_to(0.5, (2**31,))), "holds 2147483648 numbers"),
        # Integer views converted to float64 would be copied too.
        (lambda: corridor().values(np.broadcast_to(0, (2**29,))), "more than the 268435456"),
        (lambda: corridor().query("sampling-99999999999999", 1), "at most 100000"),
        (lambda: corridor().query("sampling-pool-18446744073709551615", 1), "at most 100000"),
    ],
)
def test_limit_before_copying(build, message):
    assert evoi.MAX_ARRAY_ELEMENTS == 2**28
    with pytest.raises(evoi.LimitError) as e:
        build()
    assert message in str(e.value)


def test_empty_model():
    with pytest.raises(evoi.InvalidInputError, match="at least one state"):
        evoi.Model(np.empty((0, 2**40, 0)), np.zeros((1, 0)))


def test_solver_status_singular_evaluation():
    # Leaving state 0 has probability 1e-300: proper, but its evaluation is singular to working
    # precision.
    p = np.zeros((2, 1, 2))
    p[0, 0] = [1.0, 1e-300]
    model = evoi.Model(p, np.array([[1.0, 0.0]]), terminal=[1])
    with pytest.raises(evoi.SolverError, match="singular"):
        model.values([0, 0])


def test_session_errors():
    session = evoi.Session(evoi.load_domain(EXAMPLES / "tabular.toml"), k=2)
    with pytest.raises(evoi.InvalidInputError, match="no question is open"):
        session.answer(0)
    q = session.question()
    with pytest.raises(evoi.InvalidInputError, match="answer 5: the question has options 0 to 1"):
        session.answer(5)
    off = evoi.Session(session.model, k=2, about_equal="off")
    off.question()
    with pytest.raises(evoi.InvalidInputError, match="about equal"):
        off.about_equal()
    assert q.num_options == 2
    with pytest.raises(evoi.InvalidInputError, match="k = 0"):
        evoi.Session(session.model, k=0)


def test_a_method_this_build_leaves_out_names_its_feature():
    # The package builds without HiGHS by default: greedy-milp and the MILP backend need the
    # cargo feature `milp`, and say how to get it. (Built with it, both run.)
    model = evoi.load_domain(EXAMPLES / "tabular.toml")
    if "greedy-milp" in evoi.METHODS:
        assert model.query("greedy-milp", 2).epu_upper_bound is not None
        assert model.query("greedy", 2, backend="milp").num_options == 2
        return
    assert "milp" in evoi.UNAVAILABLE_METHODS["greedy-milp"]
    for call in (lambda: model.query("greedy-milp", 2), lambda: model.query("greedy", 2, backend="milp")):
        with pytest.raises(evoi.InvalidInputError, match='--features milp'):
            call()
    # Every other method runs.
    assert {"greedy", "optimal", "best-known", "query-projection"} <= set(evoi.METHODS)


def test_an_answer_is_an_int_not_a_bool():
    session = evoi.Session(evoi.load_domain(EXAMPLES / "tabular.toml"), k=2, method="greedy")
    session.question()
    with pytest.raises(evoi.InvalidInputError, match="not a bool"):
        session.answer(True)
    with pytest.raises(evoi.InvalidInputError, match="expected an option's index"):
        session.answer("1")
    assert session.rounds == []


def test_a_world_whose_best_plan_takes_millions_of_steps_is_refused():
    # At state 0 the first action stays with probability 1 - 1e-7, and candidate 0 is paid for
    # staying: its best plan takes 1e7 steps on average.
    p = np.zeros((2, 2, 2))
    p[0, 0] = [1.0 - 1e-7, 1e-7]
    p[0, 1, 1] = 1.0
    with pytest.raises(evoi.InvalidInputError, match=r"best plan takes 1\.000e7 steps .* state 0 \(taking \"action 0\"\)"):
        evoi.Model(p, np.array([[1.0, 0.0], [-1.0, 0.0]]), terminal=[1])
    # A discount bounds every episode: the same world loads.
    evoi.Model(p, np.array([[1.0, 0.0], [-1.0, 0.0]]), terminal=[1], gamma=0.99)
