"""A simulated-user study run as Ray tasks, through the same `evoi.study` as Dask.

`evoi.study` takes any client with `submit(function, *args)` returning a future with
`result()`. Ray has no such executor of its own, but each Ray task's ObjectRef gives a
`concurrent.futures` future, so the client is the three lines of `RayClient` below. The study
(greedy and optimal on a rock collection of 10 candidates, 2 seeds, 8 rounds, 40 sessions)
gives the same four files, byte for byte, as in one process.

    pip install ray
    python python/examples/ray_study.py [--cpus 2] [--seeds 2] [--rounds 8]
"""

import argparse
import functools
import time

import ray

import evoi


class RayClient:
    """`evoi.study`'s client on Ray: each task a Ray task."""

    def submit(self, function, *args):
        return ray.remote(function).remote(*args).future()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cpus", type=int, default=2)
    parser.add_argument("--seeds", type=int, default=2)
    parser.add_argument("--rounds", type=int, default=8)
    args = parser.parse_args()

    rock = functools.partial(evoi.rock, candidates=10, seed=3)
    options = dict(methods=["greedy", "optimal"], seeds=args.seeds, rounds=args.rounds, beta=2.0)
    single = evoi.study(rock, 4, threads=1, **options)
    ray.init(num_cpus=args.cpus, include_dashboard=False, log_to_driver=False)
    try:
        start = time.perf_counter()
        study = evoi.study(rock, 4, client=RayClient(), tasks=4 * args.cpus, **options)
        seconds = time.perf_counter() - start
    finally:
        ray.shutdown()
    if any(getattr(study, f) != getattr(single, f) for f in ("rows", "summary", "paired", "svg")):
        raise SystemExit("the Ray study differs from the single-process one")
    print(f"{study.sessions} sessions as {4 * args.cpus} Ray tasks on {args.cpus} CPUs: {seconds:.2f} s; "
          "files identical to one process's")


if __name__ == "__main__":
    main()
