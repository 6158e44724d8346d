"""Simulated-user studies from Python: in this process, or as tasks on a distributed engine.

`study` runs the study `evoi simulate` runs, with the same defaults and the same four files,
byte for byte. Given a `client` (a Dask `distributed.Client`, or any `concurrent.futures`
executor), it splits the study into shards (shard i of n runs every n-th session, as `evoi
simulate --shard i/n` does), runs each shard as one task, and merges their rows into the files
one process writes. Each task builds the model itself, from the domain file's path or the
function given, so a model is never pickled; the merge refuses shards of another model.
"""

import operator
import os
from typing import Any, Callable, Iterable, Optional, Union

from . import _evoi
from ._evoi import Model, Study

ModelSource = Union[Model, str, "os.PathLike[str]", Callable[[], Model]]


def study(
    model: ModelSource,
    k: int,
    methods: Optional[Iterable[str]] = None,
    *,
    rounds: Optional[int] = None,
    seeds: Optional[int] = None,
    seed: Optional[int] = None,
    truths: Optional[Iterable[int]] = None,
    beta: Optional[float] = None,
    about_equal: Union[float, str, None] = None,
    length: Optional[int] = None,
    samples: Optional[int] = None,
    starts: Optional[str] = None,
    backend: Optional[str] = None,
    time_limit: Optional[float] = None,
    budget: Optional[float] = None,
    objective: Optional[str] = None,
    interval: Optional[str] = None,
    threads: Optional[int] = None,
    ranked_answers: bool = False,
    client: Any = None,
    tasks: Optional[int] = None,
) -> Study:
    """A simulated-user study: each true candidate in turn answers `rounds` rounds of each
    method's questions of `k` options, over `seeds` seeds per method and truth.

    model: a `Model`; a domain file's path; or a function of no arguments that returns the
    model (such as `functools.partial(evoi.rock, candidates=10, seed=3)`; a lambda calling
    `evoi.from_gymnasium` with Dask or Ray, which send functions with cloudpickle, but not with
    a process pool, whose pickle refuses lambdas). With a `client`, a `Model` is refused: every
    task builds the model from its path or function, and so does this process, which checks
    the study before sending any task and merges the shards (the path must be readable both
    here and where the tasks run).

    Left out, the options are `evoi simulate`'s: methods greedy and random, 10 seeds from 0,
    every candidate the truth in turn, a session's default rounds, the noiseless operator
    without "about equal", and `t` intervals (`interval="bootstrap"` for the percentile
    bootstrap). `ranked_answers=True`: the simulated operators rank every option of questions
    of 3 to 5 options (`evoi simulate --rank`). `threads`: threads per process (default: all cores without a client, one per
    task with one); no result depends on it.

    client: runs the study as `tasks` tasks (default: 4 per Dask worker thread, or per executor
    worker; pass `tasks` on a cluster that adds workers later, which has none to count yet) through `client.submit(function, *args)` and each future's `result()`:
    a Dask `distributed.Client` or a `concurrent.futures` executor. The results are those of
    one process, byte for byte.

    Returns a `Study`: the text of the files `evoi simulate --out` writes (`rows`, `summary`,
    `paired`, `svg`), and `save(path)` to write them.
    """
    if isinstance(methods, str):
        methods = methods.split(",")  # as the command line's --methods
    options = dict(
        methods=None if methods is None else list(methods),
        rounds=rounds,
        seeds=seeds,
        seed=seed,
        truths=None if truths is None else list(truths),
        beta=beta,
        about_equal=about_equal,
        length=length,
        samples=samples,
        starts=starts,
        backend=backend,
        time_limit=time_limit,
        budget=budget,
        objective=objective,
        ranked_answers=ranked_answers,
    )
    if client is None:
        if tasks is not None:
            raise ValueError("tasks: the study is split into tasks only with a client")
        return _evoi._study(_built(model), k, interval=interval, threads=threads, **options)
    if isinstance(model, Model):
        raise TypeError(
            "study(client=...): pass the model's domain file path, or a function that builds it "
            "(such as functools.partial(evoi.rock, candidates=10, seed=3)), so that each task "
            "builds the model itself; a Model is not sent to other processes"
        )
    if not (isinstance(model, (str, os.PathLike)) or callable(model)):
        raise _not_a_source(model)
    n = _task_count(client) if tasks is None else operator.index(tasks)
    if n < 1:
        raise ValueError(f"tasks: {n!r}, expected a positive integer")
    threads = 1 if threads is None else threads
    # The merge runs here, so the model is built here too: first, so that a model or options
    # that cannot run fail once, before any task is sent.
    here = _built(model)
    _evoi._study(here, k, interval=interval, threads=threads, shard=(1, n), check=True, **options)
    futures = [client.submit(_shard, model, k, options, threads, (i, n)) for i in range(1, n + 1)]
    texts = [f.result() for f in futures]
    return _evoi._study(here, k, interval=interval, merge=texts, **options)


def _shard(model: ModelSource, k: int, options: dict, threads: int, shard: tuple) -> str:
    """One task: shard `shard` of the study, as the text of its shard file."""
    return _evoi._study(_built(model), k, threads=threads, shard=shard, **options)


def _built(model: ModelSource) -> Model:
    """The model itself, loaded from its path, or built by its function."""
    if isinstance(model, Model):
        return model
    if isinstance(model, (str, os.PathLike)):
        return _evoi.load_domain(model)
    if callable(model):
        built = model()
        if not isinstance(built, Model):
            raise TypeError(f"study: the model's function returned {type(built).__name__}, not an evoi.Model")
        return built
    raise _not_a_source(model)


def _not_a_source(model: object) -> TypeError:
    return TypeError(
        f"study: model is a {type(model).__name__}; expected an evoi.Model, a domain file's path, "
        "or a function of no arguments that returns a Model"
    )


# Tasks per worker thread by default: sessions differ in length, and a worker that finishes its
# task early takes another.
TASKS_PER_WORKER = 4


def _task_count(client: Any) -> int:
    """The tasks a study is split into by default: TASKS_PER_WORKER per Dask worker thread, or
    per `concurrent.futures` executor worker."""
    nthreads = getattr(client, "nthreads", None)
    if callable(nthreads):
        workers = sum(nthreads().values())
    else:
        workers = getattr(client, "_max_workers", None)
        workers = workers if isinstance(workers, int) else os.cpu_count() or 1
    return TASKS_PER_WORKER * max(1, workers)
