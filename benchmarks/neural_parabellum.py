"""Benchmark of the neural Parabellum controller (issue 18): battles per second of the neural
battle against the behaviour-tree battle on the same batch, side by side in one process.

    python benchmarks/neural_parabellum.py [--batch 16] [--repeats 5] [--steps 100]
        [--units 32] [--hidden 32] [--depth 3] [--geometry reference]

Both battles play ``--batch`` duels of ``--units`` units per type and side for ``--steps``
steps from the same start positions and seeds; the trees are random (the search space's
sampler, depth <= ``--depth``), the networks random (``NeuralPolicies.sample``, ``--hidden``
widths). Each repeat draws fresh genomes; the two controllers alternate within a round (the
same machine load for both), and the figures are medians over ``--repeats`` rounds of the
compiled function alone (compilation, the first call, is excluded and printed). Also prints
the mixed battle (Red's trees against Blue's networks, what a study's joint round-robin
plays). On a GPU, run with ``--batch 1024``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--units", type=int, default=32)
    ap.add_argument("--hidden", default="32")
    ap.add_argument("--depth", type=int, default=3)
    ap.add_argument("--geometry", default="reference", choices=("reference", "near"))
    args = ap.parse_args(argv)
    import jax
    import numpy as np
    from game_parabellum import battle as B
    from game_parabellum import make_search_space
    from game_parabellum.evaluator import Battle

    ev = Battle(steps=args.steps, units=args.units, batch=args.batch, geometry=args.geometry,
                controller="neural", hidden=args.hidden)
    trees = make_search_space("bt", init_depth=args.depth)
    nets = make_search_space("neural", hidden=args.hidden)
    rng = np.random.default_rng(0)
    pos = np.stack([B.start_positions(0, ev.units, ev.geometry)] * args.batch)
    seeds = np.arange(args.batch, dtype=np.uint32)
    stand = ev._program(("A", ("stand",)))
    zeros = np.zeros(ev.mlp.n_params, np.float32)
    fns = {
        "bt": B.battle_function(ev.units, ev.n_steps, "", ev.geometry),
        "neural": B.battle_function(ev.units, ev.n_steps, "", ev.geometry,
                                    ("neural", "neural"), ev.mlp.hidden, ev.mlp.activation),
        "bt vs neural": B.battle_function(ev.units, ev.n_steps, "", ev.geometry,
                                          ("bt", "neural"), ev.mlp.hidden, ev.mlp.activation),
    }

    def inputs(kind):
        if kind == "bt":
            progs = [(ev._program(trees.sample(rng, "red")), ev._program(trees.sample(rng,
                                                                                   "blue")))
                     for _ in range(args.batch)]
            return pos, seeds, B.stack_programs(progs)
        if kind == "neural":
            w = np.stack([np.stack([nets.sample(rng, "red"), nets.sample(rng, "blue")])
                          for _ in range(args.batch)])
            return pos, seeds, B.stack_programs([(stand, stand)] * args.batch), w
        progs = [(ev._program(trees.sample(rng, "red")), stand) for _ in range(args.batch)]
        w = np.stack([np.stack([zeros, nets.sample(rng, "blue")]) for _ in range(args.batch)])
        return pos, seeds, B.stack_programs(progs), w

    def timed(kind):
        x = inputs(kind)
        t = time.perf_counter()
        jax.block_until_ready(fns[kind](*x))
        return time.perf_counter() - t

    compile_s = {kind: timed(kind) for kind in fns}
    times: dict[str, list[float]] = {kind: [] for kind in fns}
    for _ in range(args.repeats):
        for kind in fns:
            times[kind].append(timed(kind))
    rate = {kind: args.batch / statistics.median(v) for kind, v in times.items()}
    print(f"JAX device: {jax.devices()}; cores usable: {len(os.sched_getaffinity(0))}; "
          f"jax {jax.__version__}")
    print(f"batch {args.batch}; {ev.n_units} units; {ev.n_steps} steps; geometry "
          f"{args.geometry}; median of {args.repeats}; trees of depth <= {args.depth}; "
          f"network {ev.mlp.describe()} ({ev.mlp.n_params} weights)")
    print("compile (first call, excluded): " + ", ".join(
        f"{k} {v:.2f} s" for k, v in compile_s.items()))
    for kind in fns:
        print(f"battles/s {kind:>13}: {rate[kind]:.1f}  (runs: "
              f"{', '.join(f'{args.batch / t:.1f}' for t in times[kind])})")
    print(f"neural / bt: {rate['neural'] / rate['bt']:.2f}")


if __name__ == "__main__":
    main()
