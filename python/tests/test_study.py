"""Simulated-user studies from Python: `evoi.study` writes what `evoi simulate` writes, byte for
byte, in one process, sharded through any client with `submit`, and as tasks on Dask
distributed (a LocalCluster of two worker processes); a shard of another model, a missing
shard and a Model sent to a client are refused with what to do."""

import concurrent.futures
import functools
import multiprocessing
import os
import subprocess
import sys

import pytest

import evoi
from conftest import EXAMPLES, ROOT

if os.environ.get("CI") == "true":
    import distributed  # cargo xtask test installs it: never skipped under CI
else:
    distributed = pytest.importorskip("distributed")

ROCK = EXAMPLES / "rock-collection.toml"
FILES = {"rows": "simulate.csv", "summary": "simulate-summary.csv", "paired": "simulate-paired.csv", "svg": "simulate.svg"}
# Seeds change a Boltzmann operator's answers, so the shards split sessions that differ.
OPTIONS = dict(methods=["greedy", "random"], rounds=3, seeds=2, beta=5.0)


def texts(study):
    return {name: getattr(study, name) for name in FILES}


class Inline:
    """The least client `evoi.study` takes: `submit` runs the task at once; `swap` replaces
    the model of the tasks it runs."""

    def __init__(self, swap=None):
        self.swap = swap

    def submit(self, function, model, *args):
        result = function(self.swap or model, *args)
        return _Done(result)


class _Done:
    def __init__(self, value):
        self.value = value

    def result(self):
        return self.value


@pytest.fixture(scope="module")
def single():
    """The study in this process, from the domain file."""
    return evoi.study(str(ROCK), 2, **OPTIONS)


def test_the_study_is_evoi_simulates_byte_for_byte(cli, single, tmp_path):
    cli("simulate", ROCK, "--k", 2, "--methods", "greedy,random", "--rounds", 3, "--seeds", 2, "--beta", 5,
        "--out", tmp_path / "cli", json_out=False)
    for name, file in FILES.items():
        assert (tmp_path / "cli" / file).read_text() == getattr(single, name), file
    single.save(tmp_path / "py")
    for file in FILES.values():
        assert (tmp_path / "py" / file).read_bytes() == (tmp_path / "cli" / file).read_bytes(), file
    assert single.sessions == 2 * 5 * 2
    assert single.rows.count("\n") == 1 + single.sessions * (3 + 1)
    # A file that is not a study's is never replaced.
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "simulate.csv").write_text("my notes\n")
    with pytest.raises(evoi.InvalidInputError, match="not replacing it"):
        single.save(tmp_path / "mine")
    assert (tmp_path / "mine" / "simulate.csv").read_text() == "my notes\n"


@pytest.mark.parametrize("tasks", [1, 3, 25])  # 25 > 20 sessions: some shards empty
def test_shards_through_any_client_merge_to_the_single_run(single, tasks):
    assert texts(evoi.study(str(ROCK), 2, client=Inline(), tasks=tasks, **OPTIONS)) == texts(single)


def test_a_shard_of_another_model_or_a_missing_one_is_refused():
    other = functools.partial(evoi.rock, candidates=5, seed=11)
    with pytest.raises(evoi.InvalidInputError, match="another study"):
        evoi.study(str(ROCK), 2, client=Inline(swap=other), tasks=2, **OPTIONS)
    model = evoi.load_domain(ROCK)
    shard = evoi._evoi._study(model, 2, shard=(1, 2), **OPTIONS)
    with pytest.raises(evoi.InvalidInputError, match=r"shards \[2\] of 2 are missing"):
        evoi._evoi._study(model, 2, merge=[shard], **OPTIONS)
    with pytest.raises(TypeError, match="function that builds it"):
        evoi.study(model, 2, client=Inline(), **OPTIONS)
    with pytest.raises(TypeError, match="expected an evoi.Model"):
        evoi.study(42, 2)
    with pytest.raises(ValueError, match="tasks"):
        evoi.study(str(ROCK), 2, client=Inline(), tasks=0)


class Recording(Inline):
    """An inline client that counts the tasks sent to it."""

    def __init__(self):
        super().__init__()
        self.sent = 0

    def submit(self, function, model, *args):
        self.sent += 1
        return super().submit(function, model, *args)


def test_options_are_checked_here_before_any_task_is_sent(single):
    for bad, match in [
        (dict(OPTIONS, methods=["greedy", "greedy"]), "method greedy is named twice"),
        (dict(OPTIONS, truths=[0, 0]), "candidate 0 is named twice as the truth"),
        (dict(OPTIONS, seeds=0), "at least one method, one truth, one seed"),
        (dict(OPTIONS, methods=["no-such-method"]), "no-such-method"),
    ]:
        client = Recording()
        with pytest.raises(evoi.InvalidInputError, match=match):
            evoi.study(str(ROCK), 2, client=client, tasks=2, **bad)
        assert client.sent == 0, bad
        with pytest.raises(evoi.InvalidInputError, match=match):
            evoi.study(str(ROCK), 2, **bad)
    with pytest.raises(evoi.InvalidInputError, match="shard 1/2000000"):
        evoi.study(str(ROCK), 2, client=Recording(), tasks=2_000_000, **OPTIONS)
    with pytest.raises(evoi.LimitError, match="at most 10000000"):
        evoi.study(str(ROCK), 2, client=Recording(), tasks=2, **dict(OPTIONS, seeds=10**6))
    with pytest.raises(ValueError, match="only with a client"):
        evoi.study(str(ROCK), 2, tasks=2, **OPTIONS)
    # The command line's comma-separated methods, and a numpy integer of tasks, are taken.
    np = pytest.importorskip("numpy")
    comma = dict(OPTIONS, methods="greedy,random")
    assert texts(evoi.study(str(ROCK), 2, client=Inline(), tasks=np.int64(2), **comma)) == texts(single)


def test_a_process_pool_runs_a_generator_built_model():
    rock = functools.partial(evoi.rock, candidates=4, seed=7)
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(2, mp_context=context) as pool:
        sharded = evoi.study(rock, 2, client=pool, **OPTIONS)
    assert texts(sharded) == texts(evoi.study(rock(), 2, **OPTIONS))


def test_dask_distributed_runs_the_study_as_tasks(single):
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            assert evoi.studies._task_count(client) == 2 * evoi.studies.TASKS_PER_WORKER
            assert texts(evoi.study(str(ROCK), 2, client=client, **OPTIONS)) == texts(single)
            # A lambda, as cloudpickle sends it, building the model on each worker.
            rock = lambda: evoi.rock(candidates=4, seed=7)  # noqa: E731
            assert texts(evoi.study(rock, 2, client=client, tasks=5, **OPTIONS)) == texts(
                evoi.study(rock(), 2, **OPTIONS)
            )


def test_the_dask_example_runs_and_finds_the_same_files():
    example = ROOT / "python" / "examples" / "dask_study.py"
    args = [sys.executable, str(example), "--seeds", "1", "--rounds", "2", "--repeats", "1"]
    out = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.count("files identical to one process's") == 2, out.stdout


def test_the_ray_example_when_ray_is_installed():
    # Ray is not among the test's installs (a 70 MB wheel): this runs where it is installed.
    pytest.importorskip("ray")
    example = ROOT / "python" / "examples" / "ray_study.py"
    args = [sys.executable, str(example), "--seeds", "1", "--rounds", "2"]
    out = subprocess.run(args, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    assert "files identical to one process's" in out.stdout, out.stdout
