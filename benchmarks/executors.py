"""Throughput of the serial, process and dask executors on ~10 ms duels.

The example domain (blotto) with ``work_ms = 10`` burns 10 ms of CPU per duel, like a real
simulator. Each executor plays the same matchups in batches of 64 (the core's default
batch_size); after one warm-up batch (pool / cluster start-up is not counted) the benchmark
times ``--batches`` batches, repeats, and prints median duels per second. ``process`` and
``dask`` use 2 workers (``dask``: a 2-worker LocalCluster of processes, loopback). Targets:
dask >= 90 % of process; both >= 1.7x serial.

    python benchmarks/executors.py [--batches N] [--repeats R] [--work-ms MS]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")
os.environ.setdefault("GAME_LOAD_PLUGINS", "game-blotto")

import numpy as np  # noqa: E402
from game.config import build, resolve  # noqa: E402
from game.evaluation import make_executor  # noqa: E402
from game.model import Matchup  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batches", type=int, default=8)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--work-ms", type=float, default=10.0)
    args = parser.parse_args()
    comps = build(resolve("blotto", overrides={"domain": {"work_ms": args.work_ms}}))
    rng = np.random.default_rng(0)
    space = comps.search_space
    batches = [[Matchup(space.sample(rng, "red"), space.sample(rng, "blue"), 0)
                for _ in range(64)] for _ in range(args.batches)]
    rates: dict[str, list[float]] = {}
    reference = None
    for name, workers in (("serial", 1), ("process", 2), ("dask", 2)):
        executor = make_executor(comps, name, workers)
        try:
            executor.map(batches[0])  # warm-up: workers started, job installed
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                outcomes = [o for b in batches for o in executor.map(b)]
                rates.setdefault(name, []).append(len(outcomes) / (time.perf_counter() - t0))
            fitness = [o.fitness_red for o in outcomes]
            reference = reference or fitness
            assert fitness == reference, f"{name} gave different outcomes"
        finally:
            executor.close()
    med = {k: statistics.median(v) for k, v in rates.items()}
    print(f"blotto with work_ms={args.work_ms}: {args.batches} batches of 64 duels, "
          f"{args.repeats} repeats, median duels/s")
    for name in ("serial", "process", "dask"):
        print(f"  {name:<8} {med[name]:8.1f} duels/s   ({med[name] / med['serial']:.2f}x serial)")
    ratio = med["dask"] / med["process"]
    print(f"dask / process = {ratio:.1%} (target >= 90 %): {'met' if ratio >= 0.9 else 'NOT met'}")
    for name in ("process", "dask"):
        x = med[name] / med["serial"]
        print(f"{name} / serial = {x:.2f}x (target >= 1.7x): {'met' if x >= 1.7 else 'NOT met'}")


if __name__ == "__main__":
    main()
