"""Benchmark of the Parabellum battle (issue 7): battles per second, batched, and where a step's
time goes.

    python benchmarks/parabellum.py [--batch 16] [--repeats 5] [--cores 0] [--processes 2]

Plays batches of ``--batch`` battles between random trees (the search space's sampler, a
different set each repeat, so nothing is cached but the compiled function) and prints: the
JAX device (``jax.devices()``) and the torch device a VEM would use
(``descriptor.device=auto``; the battle itself uses none), the compile time (first call,
excluded from the rates), battles per second (median of ``--repeats``), and the breakdown
of a step into sensing (pairwise distances, sight, reach, the per-unit fact table), the tree
walk and the rest (target choice, combat, movement), measured by compiled variants that stop
after each phase (differences of medians).
XLA's CPU client uses a thread pool as large as the cores the process may use: ``--cores 0``
measures one core; ``--processes 2`` also measures two processes side by side, each playing
its own batches (what the process executor's two workers do; a worker's batches are the
core's batch_size 64 cut into 4 chunks of 16: ``--batch 16``). The processes compile and draw
their inputs first, then wait at a barrier and start playing together; the rate is all their
battles over the common window, from the first start to the last end (the system-wide
monotonic clock), and the window the processes really overlapped is printed with it.
On a GPU, run with ``--batch 1024`` (or more).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time


def vem_device() -> str:
    """Where game-clip's ``descriptor.device=auto`` would run a VEM in this process."""
    try:
        import torch
    except ImportError:
        return "torch is not installed"
    if torch.cuda.is_available():
        return f"cuda:0 ({torch.cuda.get_device_name(0)}), torch {torch.__version__}"
    return f"cpu (torch {torch.__version__} sees no CUDA device)"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--depth", type=int, default=3,
                    help="depth limit of the random trees (the tree walk grows with leaves)")
    ap.add_argument("--cores", type=str, default="",
                    help="run on these cores only (e.g. 0 or 0,1): XLA sizes its pool by them")
    ap.add_argument("--processes", type=int, default=0,
                    help="also run this many single-threaded processes side by side")
    ap.add_argument("--no-breakdown", action="store_true")
    ap.add_argument("--geometry", default="reference", choices=("reference", "near"),
                    help="domain.geometry of the battles")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.cores:
        os.sched_setaffinity(0, {int(c) for c in args.cores.split(",")})
    import jax
    import numpy as np
    from game_parabellum import battle as B
    from game_parabellum import trees as T
    from game_parabellum.evaluator import Battle
    from game_parabellum.variation import Trees

    ev = Battle(steps=args.steps, batch=args.batch, geometry=args.geometry)
    space = Trees(init_depth=args.depth)
    rng = np.random.default_rng(0)

    def batch_inputs():
        pairs = [(space.sample(rng, "red"), space.sample(rng, "blue"))
                 for _ in range(args.batch)]
        progs = B.stack_programs([(ev._program(r), ev._program(b)) for r, b in pairs])
        pos = np.stack([B.start_positions(0, ev.units, ev.geometry)] * args.batch)
        return pos, np.zeros(args.batch, np.uint32), progs

    cpu = []

    def timed(fn, inputs):
        t, c = time.perf_counter(), time.process_time()
        jax.block_until_ready(fn(*inputs))
        cpu.append(time.process_time() - c)
        return time.perf_counter() - t

    fn = B.battle_function(ev.units, ev.n_steps, "", ev.geometry)
    compile_s = timed(fn, batch_inputs())
    if args.child:
        inputs = [batch_inputs() for _ in range(args.repeats)]  # drawn before the barrier
        print("ready", flush=True)
        sys.stdin.readline()  # the barrier: the parent says go once every child is ready
        start = time.monotonic()
        for x in inputs:
            jax.block_until_ready(fn(*x))
        end = time.monotonic()
        print(json.dumps({"start": start, "end": end, "battles": args.batch * args.repeats}))
        return
    cpu.clear()
    times = [timed(fn, batch_inputs()) for _ in range(args.repeats)]
    full = statistics.median(times)
    full_cpu = statistics.median(cpu)
    print(f"JAX device: {jax.devices()} (default backend {jax.default_backend()}); "
          f"cores usable: {len(os.sched_getaffinity(0))}")
    print(f"torch device of a VEM (descriptor.device=auto; none is used here): {vem_device()}")
    leaves = [len(T.leaves(space.sample(rng, "red"))) for _ in range(200)]
    print(f"jax {jax.__version__}; XLA_FLAGS={os.environ.get('XLA_FLAGS', '')!r}; "
          f"batch {args.batch}; {ev.n_units} units; {ev.n_steps} steps; "
          f"median of {args.repeats}; random trees of depth <= {args.depth} "
          f"({np.mean(leaves):.1f} leaves on average, {max(leaves)} at most)")
    print(f"compile (first call, excluded): {compile_s:.2f} s")
    print(f"battles/s (batched, one process): {args.batch / full:.1f}  "
          f"({full / args.batch * 1e3:.1f} ms per battle; runs: "
          f"{', '.join(f'{args.batch / t:.1f}' for t in times)}); "
          f"CPU time {full_cpu / args.batch * 1e3:.1f} ms per battle")
    from game.model import Matchup

    end_to_end = []
    for _ in range(args.repeats):
        matchups = [Matchup(space.sample(rng, "red"), space.sample(rng, "blue"), 0)
                    for _ in range(args.batch)]
        t = time.perf_counter()
        ev.evaluate(matchups)
        end_to_end.append(time.perf_counter() - t)
    print(f"battles/s through Battle.evaluate (trees compiled, outcomes built): "
          f"{args.batch / statistics.median(end_to_end):.1f}")
    if not args.no_breakdown:
        # CPU time (process_time), the variants measured in turn round after round, same
        # inputs for all in a round: steadier than wall time on a shared machine
        stops = ("", "sensing", "tree", "targets")
        fns = {stop: B.battle_function(ev.units, ev.n_steps, stop, ev.geometry)
               for stop in stops}
        samples: dict[str, list[float]] = {stop: [] for stop in stops}
        for stop in stops[1:]:
            timed(fns[stop], batch_inputs())  # compile
        for _ in range(2 * args.repeats):
            inputs = batch_inputs()
            for stop in stops:
                cpu.clear()
                timed(fns[stop], inputs)
                samples[stop].append(cpu[0])
        phases = {stop: statistics.median(v) for stop, v in samples.items()}
        per_step = 1e6 / (args.batch * ev.n_steps)
        sensing = phases["sensing"]
        tree = phases["tree"] - phases["sensing"]
        targets = phases["targets"] - phases["tree"]
        rest = phases[""] - phases["targets"]
        print(f"per step of one battle (CPU us, medians of {2 * args.repeats}): "
              f"sensing {sensing * per_step:.1f}, tree walk {tree * per_step:.1f}, "
              f"target choice {targets * per_step:.1f}, "
              f"combat+movement {rest * per_step:.1f}, total {phases[''] * per_step:.1f}")
    if args.processes:
        import subprocess

        cmd = [sys.executable, __file__, "--child", "--depth", str(args.depth), "--batch",
               str(args.batch), "--repeats", str(args.repeats), "--steps", str(args.steps),
               "--geometry", args.geometry]
        procs = [subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
                 for _ in range(args.processes)]
        for p in procs:  # every child compiled and drew its inputs
            while (line := p.stdout.readline()) and line.strip() != "ready":
                pass
            if not line:
                sys.exit(f"a child process ended before the barrier (exit {p.wait()})")
        for p in procs:
            p.stdin.write("go\n")
            p.stdin.flush()
        runs = [json.loads(p.communicate()[0].strip().splitlines()[-1]) for p in procs]
        first, last = min(r["start"] for r in runs), max(r["end"] for r in runs)
        overlap = max(0.0, min(r["end"] for r in runs) - max(r["start"] for r in runs))
        battles = sum(r["battles"] for r in runs)
        window = last - first
        alone = " + ".join(f"{r['battles'] / (r['end'] - r['start']):.1f}" for r in runs)
        print(f"battles/s ({args.processes} processes side by side, started together): "
              f"{battles / window:.1f} ({battles} battles over the common window of "
              f"{window:.2f} s, first start to last end; all {args.processes} ran at once for "
              f"{overlap:.2f} s, {overlap / window:.0%} of it; each child's own rate: {alone})")


if __name__ == "__main__":
    main()
