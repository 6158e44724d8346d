"""A simulated-user study run as tasks on Dask distributed, timed on 1 and on 2 workers.

The study (40 sessions by default: greedy and optimal on a rock collection of 10 candidates, 2
seeds each, a Boltzmann operator, 8 rounds of questions of 4 options) runs once in this
process, then on local Dask clusters of each worker count in turn, `--repeats` times; each
worker is a process of one thread and runs 4 tasks. Every run gives the same four files, byte
for byte; the median times are printed.

    pip install 'evoi[dask]'
    python python/examples/dask_study.py [--workers 1 2] [--seeds 2] [--rounds 8] [--repeats 3]
"""

import argparse
import functools
import statistics
import time

import distributed

import evoi


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=8)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()

    # Each task builds the model from this function: a Model itself is not sent to workers.
    rock = functools.partial(evoi.rock, candidates=10, seed=3)
    options = dict(methods=["greedy", "optimal"], seeds=args.seeds, rounds=args.rounds, beta=2.0)
    sessions = 2 * 10 * args.seeds
    start = time.perf_counter()
    single = evoi.study(rock, 4, threads=1, **options)
    print(f"{sessions} sessions in this process, 1 thread: {time.perf_counter() - start:.2f} s")

    # The worker counts alternate (1, 2, 1, 2, ...), so that a slow spell of a shared machine
    # falls on both; each time is the study's alone, the cluster's start left out.
    times = {workers: [] for workers in args.workers}
    for _ in range(args.repeats):
        for workers in args.workers:
            with distributed.LocalCluster(
                n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster, distributed.Client(cluster) as client:
                client.wait_for_workers(workers)
                start = time.perf_counter()
                study = evoi.study(rock, 4, client=client, **options)
                times[workers].append(time.perf_counter() - start)
            if any(getattr(study, f) != getattr(single, f) for f in ("rows", "summary", "paired", "svg")):
                raise SystemExit(f"the study on {workers} Dask workers differs from the single-process one")
    first = statistics.median(times[args.workers[0]])
    for workers, seconds in times.items():
        tasks = evoi.studies.TASKS_PER_WORKER * workers
        median = statistics.median(seconds)
        runs = ", ".join(f"{t:.2f}" for t in seconds)
        print(
            f"{workers} Dask worker(s), {tasks} tasks: median {median:.2f} s ({runs}), "
            f"{median / first:.2f} x {args.workers[0]} worker(s); files identical to one process's"
        )

if __name__ == "__main__":
    main()
