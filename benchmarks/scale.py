"""Where the descriptor runs: duels/s, bytes per duel and the main process's memory.

Wrestling duels described by the ``efficientnet-lite0`` VEM (game-clip; its weights ship in a
wheel), on the ``process`` executor or a Dask LocalCluster (``--executor dask``), with 1 and 2
workers, and ``describe_where`` = ``main`` (the workers send back 5 frames of 224 x 224 RGB a
duel and the main process embeds them) or ``workers`` (each worker embeds the duels it
played and sends back their behaviours). Each configuration runs in a fresh subprocess, so
that its peak RSS (``resource.getrusage``, the main process alone: workers are separate
processes) does not carry over from another. In it, one warm-up batch starts the workers and
loads their models (not counted; its time, less a timed batch's, is the workers' model load,
printed once); then ``--batches`` batches of ``--duels`` duels are timed, each through
``Context.play`` as a run plays them (executor, then the descriptor where it is set, then the
checks), and duels/s is the median over them. Bytes per duel: the pickled size of the
outcomes the executor returned, over the duels. The last table lists the pickled size of one
outcome's fields as the workers return it. Targets (2 cores): with ``workers``, 2 workers
>= 1.8x one; bytes per duel drop >= 100x from ``main`` to ``workers``.

With ``--executor dask`` one more configuration runs, ``two-stage``: a cluster of one
simulation worker and one embedding worker (it declares the resource ``GPU=1``; on a machine
without one it embeds on the CPU), ``describe_resources=GPU``: each chunk is played and
rendered on the first, its frames go to the second, which embeds them and sends back the
behaviours. Its duels/s shows the cost of sending frames between workers; its bytes per duel
and main-process RSS, that no frame reaches the main process.

``--device cuda`` embeds on the GPU (``descriptor.device``); where torch sees no CUDA device
the benchmark says so and prints no figure.

    python benchmarks/scale.py [--executor process|dask] [--duels N] [--batches B]
                               [--chunk C] [--device auto|cpu|cuda]
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import resource
import statistics
import subprocess
import sys
import time

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")
os.environ.setdefault("GAME_LOAD_PLUGINS", "game-wrestling,game-clip")

import game_clip  # noqa: E402, F401 - sets OMP_WAIT_POLICY=PASSIVE before torch loads
import numpy as np  # noqa: E402
from game.config import build, resolve  # noqa: E402
from game.evaluation import Context, Reporter, describe_on_workers, make_executor  # noqa: E402
from game.model import RED, Outcome  # noqa: E402

WHERE = ("main", "workers")
TWO_STAGE = "two-stage"
WORKERS = (1, 2)
SPEEDUP_TARGET = 1.8
BYTES_TARGET = 100.0


def configuration(where: str, chunk: int, device: str):
    """The run's config: wrestling, ``efficientnet-lite0`` on ``device``, ``where`` (or
    ``two-stage``: on the workers, described where the resource ``GPU`` is)."""
    resources = {"describe_resources": "GPU"} if where == TWO_STAGE else {}
    return resolve("wrestling", overrides={
        "components": {"descriptor": "efficientnet-lite0"},
        "describe_where": "workers" if where == TWO_STAGE else where,
        "describe_chunk": chunk, "descriptor": {"device": device}, **resources})


def two_stage_cluster():
    """A Dask cluster of one simulation worker and one embedding worker (``GPU=1``)."""
    import logging

    from distributed import Nanny, Scheduler, SpecCluster
    from game.dask_executor import QUIET_SCHEDULER

    def worker(**resources):
        return {"cls": Nanny, "options": {"nthreads": 1, "resources": resources}}

    return SpecCluster(workers={"simulate": worker(), "embed": worker(GPU=1)},
                       scheduler={"cls": Scheduler,
                                  "options": {**QUIET_SCHEDULER, "host": "127.0.0.1"}},
                       silence_logs=logging.ERROR)


def genomes(comps, n: int, seed: int) -> tuple[list, list]:
    """``n`` random Red robots and, in turn, 10 random Blue tasks, as a generation plays."""
    rng = np.random.default_rng(seed)
    space = comps.search_space
    tasks = [space.sample(rng, "blue") for _ in range(10)]
    return [space.sample(rng, "red") for _ in range(n)], [tasks[i % 10] for i in range(n)]


class Recorded:
    """An executor that also counts the pickled bytes of the outcomes it returns."""

    def __init__(self, executor):
        self.executor, self.workers = executor, executor.workers
        self.sent: list[int] = []
        self.last: list[Outcome] = []

    def map(self, matchups):
        self.last = self.executor.map(matchups)
        self.sent.append(len(pickle.dumps(self.last, pickle.HIGHEST_PROTOCOL)))
        return self.last


def field_sizes(outcome: Outcome) -> dict[str, int]:
    """Pickled bytes of each field of ``outcome`` (each feature apart) and of the whole."""
    sizes = {"whole outcome": len(pickle.dumps(outcome, pickle.HIGHEST_PROTOCOL))}
    for name in ("behaviour", "frames", "trajectory"):
        value = getattr(outcome, name)
        if value is not None:
            sizes[name] = len(pickle.dumps(value, pickle.HIGHEST_PROTOCOL))
    for name, value in (outcome.features or {}).items():
        sizes[f"features[{name!r}] ({np.size(value)} numbers)"] = len(
            pickle.dumps(value, pickle.HIGHEST_PROTOCOL))
    return sizes


def child(args: argparse.Namespace) -> None:
    """One configuration, in this (fresh) process: print its figures as one JSON line."""
    config = configuration(args.where, args.chunk, args.device)
    comps = build(config)
    cluster = two_stage_cluster() if args.where == TWO_STAGE else None
    options = {"scheduler": cluster.scheduler_address} if cluster is not None else {}
    on_workers = describe_on_workers(comps, args.executor, args.workers, bool(options))
    assert on_workers == (args.where != "main"), "describe_where was not honoured"
    warm = genomes(comps, 2 * args.workers * args.chunk, seed=1)
    batches = [genomes(comps, args.duels, seed=2 + b) for b in range(args.batches)]
    rates = []
    with make_executor(comps, args.executor, args.workers, **options) as executor:
        recorded = Recorded(executor)
        # a run's evaluation step: play on the executor, describe where it is set, check
        ctx = Context(config, comps, None, recorded, Reporter())  # type: ignore[arg-type]
        t0 = time.perf_counter()
        ctx.play(RED, *warm, {})  # workers started, job installed, models loaded: not timed
        warm_s = time.perf_counter() - t0
        recorded.sent = []
        for reds, blues in batches:
            t0 = time.perf_counter()
            _, valid_mask, behaviours = ctx.play(RED, reds, blues, {})
            rates.append(len(reds) / (time.perf_counter() - t0))
            assert behaviours.shape == (valid_mask.sum(), comps.descriptor.dim)
    if cluster is not None:
        cluster.close()
    outcomes = recorded.last
    valid = [o for o in outcomes if o.valid]
    duels = args.duels * args.batches
    sent = sum(recorded.sent)
    print(json.dumps({
        "rate": statistics.median(rates), "rates": rates, "bytes": sent / duels,
        "valid": len(valid), "n": len(outcomes),
        "rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "warm_s": warm_s, "warm_duels": len(warm[0]),
        "fields": field_sizes(valid[0]) if valid else {},
    }))


def run_child(args: argparse.Namespace, workers: int, where: str) -> dict:
    """The figures of one configuration, measured in a fresh subprocess."""
    command = [sys.executable, __file__, "--child", "--executor", args.executor,
               "--workers", str(workers), "--where", where, "--duels", str(args.duels),
               "--batches", str(args.batches), "--chunk", str(args.chunk),
               "--device", args.device]
    done = subprocess.run(command, capture_output=True, text=True, check=False)
    if done.returncode:
        sys.exit(f"Error: {executor_label(args, workers, where)} failed:\n{done.stderr}")
    return json.loads(done.stdout.strip().splitlines()[-1])


def executor_label(args: argparse.Namespace, workers: int, where: str) -> str:
    return f"{args.executor} x{workers} describe_where={where}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--executor", default="process", choices=("process", "dask"))
    parser.add_argument("--duels", type=int, default=32, help="duels per timed batch")
    parser.add_argument("--batches", type=int, default=2, help="timed batches (median)")
    parser.add_argument("--chunk", type=int, default=8, help="describe_chunk")
    parser.add_argument("--device", default="cpu", help="descriptor.device: auto, cpu, cuda")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--workers", type=int, default=1, help=argparse.SUPPRESS)
    parser.add_argument("--where", default="main", choices=(*WHERE, TWO_STAGE),
                        help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args)
        return
    if args.device.startswith("cuda"):
        import torch

        if not torch.cuda.is_available():
            print(f"device {args.device}: no GPU available (torch {torch.__version__} sees no "
                  "CUDA device), so there is no GPU figure")
            return
    t_start = time.perf_counter()
    results = {(w, where): run_child(args, w, where) for w in WORKERS for where in WHERE}
    if args.executor == "dask":  # 1 simulation + 1 embedding worker
        results[2, TWO_STAGE] = run_child(args, 2, TWO_STAGE)
    print(f"wrestling duels described by efficientnet-lite0 (5 frames of 224x224, "
          f"device {args.device}), executor {args.executor}, describe_chunk {args.chunk}; "
          f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the end")
    print(f"{args.batches} timed batches of {args.duels} duels per configuration after one "
          "warm-up batch, each configuration in a fresh process; duels/s: median of the "
          "batches")
    print(f"{'workers':>7} {'describe_where':>14} {'duels/s':>8} {'batches duels/s':>18} "
          f"{'kB/duel':>8} {'main peak RSS MB':>16} {'valid':>6}")
    for (w, where), r in results.items():
        batches = " ".join(f"{x:.2f}" for x in r["rates"])
        w = "1+1" if where == TWO_STAGE else w
        print(f"{w:>7} {where:>14} {r['rate']:>8.2f} {batches:>18} {r['bytes'] / 1e3:>8.1f} "
              f"{r['rss_mb']:>16.0f} {r['valid']:>3}/{r['n']}")
    one = results[1, "workers"]
    per_duel = 1 / one["rate"]
    load = one["warm_s"] - one["warm_duels"] * per_duel
    print(f"workers' model load (1 worker, describe_where=workers): about {load:.1f} s "
          f"(warm-up batch {one['warm_s']:.1f} s for {one['warm_duels']} duels, less their "
          "timed cost)")
    for where in WHERE:
        x = results[2, where]["rate"] / results[1, where]["rate"]
        target = (f" (target >= {SPEEDUP_TARGET}x): "
                  f"{'met' if x >= SPEEDUP_TARGET else 'NOT met'}") if where == "workers" else ""
        print(f"{where}: 2 workers / 1 worker = {x:.2f}x{target}")
    drop = results[2, "main"]["bytes"] / results[2, "workers"]["bytes"]
    print(f"bytes per duel, main / workers (2 workers) = {drop:.1f}x (target >= "
          f"{BYTES_TARGET:.0f}x): {'met' if drop >= BYTES_TARGET else 'NOT met'}")
    if (2, TWO_STAGE) in results:
        two, one = results[2, TWO_STAGE], results[2, "workers"]
        print(f"two-stage (1 simulation + 1 embedding worker) / 2 workers = "
              f"{two['rate'] / one['rate']:.2f}x duels/s; bytes per duel back "
              f"{two['bytes'] / 1e3:.1f} kB (main: {results[2, 'main']['bytes'] / 1e3:.1f} kB)")
    print("one valid outcome as the workers return it (describe_where=workers), pickled bytes:")
    for name, size in results[2, "workers"]["fields"].items():
        print(f"  {name:<40} {size:>8}")
    print(f"total {time.perf_counter() - t_start:.0f} s")


if __name__ == "__main__":
    main()
