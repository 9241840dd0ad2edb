"""Wrestling duel speed, Python overhead, process scaling, and how many random robots move.

Plays full 200-step duels of random robots (sampled as a run's first candidates are) against
10 random task robots, as a generation does, and prints:

1. duels per second per core, from the CPU time of the evaluating thread (so a busy machine
   does not deflate it) and from wall time; target >= 10;
2. Python overhead against the time inside pymunk's own ``space.step``, measured in the same
   duels with the same clock (CPU time): everything else the evaluator does per duel (building
   the pymunk space, setting rest lengths, reading positions, checks, the outcome), split into
   its parts; target <= 30 %;
3. the ``process`` executor on 1 and on 2 workers, the same batch, wall time after the pools
   have started; target >= 1.7x on 2 workers;
4. the share of random robots whose centre of mass moves more than 1 (2, 5) voxels in a duel;
5. the renderer's time per 224x224 frame.

    python benchmarks/wrestling.py [--duels N] [--batch N] [--repeats R] [--seed S]
                                   [--frame PATH.png]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import numpy as np  # noqa: E402
from common import process_scaling  # noqa: E402
from game.model import Matchup  # noqa: E402
from game_wrestling import ArenaRenderer, Duel, morphology  # noqa: E402
from game_wrestling.physics import TIMESTEP  # noqa: E402


def random_matchups(n: int, seed: int, n_task: int = 10) -> list[Matchup]:
    """Random candidates (Red) against ``n_task`` random tasks (Blue), in turn."""
    rng = np.random.default_rng(seed)
    tasks = [morphology.sample(rng) for _ in range(n_task)]
    return [Matchup(morphology.sample(rng), tasks[i % n_task], seed) for i in range(n)]


def serial(matchups: list[Matchup]) -> tuple[Duel, list, float, float]:
    duel = Duel()
    duel.clock = time.thread_time
    duel.evaluate(matchups[:2])  # imports and caches warm
    for key in duel.stats:
        duel.stats[key] = 0
    wall, cpu = time.perf_counter(), time.thread_time()
    outcomes = duel.evaluate(matchups)
    return duel, outcomes, time.perf_counter() - wall, time.thread_time() - cpu


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duels", type=int, default=300, help="duels for 1, 2, 4 (serial)")
    parser.add_argument("--batch", type=int, default=240, help="duels for the scaling test")
    parser.add_argument("--repeats", type=int, default=2, help="scaling runs (best is kept)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--frame", help="also write one rendered frame to this PNG")
    args = parser.parse_args()

    matchups = random_matchups(args.duels, args.seed)
    duel, outcomes, wall, cpu = serial(matchups)
    n = len(matchups)
    valid = [o for o in outcomes if o.valid]
    st = duel.stats
    step, sim, build = st["step_seconds"], st["total_seconds"], st["build_seconds"]
    print(f"wrestling: {n} duels of {duel.n_steps} steps (random candidates against 10 random "
          f"tasks), pymunk {sys.modules['pymunk'].version}, {duel.params.substeps} substeps, "
          f"{duel.params.iterations} iterations, {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.1f} before")
    print(f"invalid outcomes: {n - len(valid)}")
    print("\n1. speed (one core, serial)")
    print(f"  CPU time per duel   {cpu / n * 1e3:6.1f} ms  -> {n / cpu:5.1f} duels/s per core "
          f"(target >= 10: {'met' if n / cpu >= 10 else 'NOT met'})")
    print(f"  wall time per duel  {wall / n * 1e3:6.1f} ms  -> {n / wall:5.1f} duels/s")

    overhead = cpu - step
    loop = sim - build - step
    outside = cpu - sim
    print("\n2. Python overhead against pymunk's space.step (CPU time, same duels)")
    print(f"  inside space.step        {step / n * 1e3:6.2f} ms per duel")
    print(f"  building the space       {build / n * 1e3:6.2f} ms (bodies, shapes, springs)")
    print(f"  per-step Python          {loop / n * 1e3:6.2f} ms (rest lengths, bulk position "
          "reads, checks)")
    print(f"  around the simulation    {outside / n * 1e3:6.2f} ms (body plans, fitness, "
          "features, trajectory)")
    print(f"  overhead / step ratio    {overhead / step:6.2f}  (all of it; target <= 0.30: "
          f"{'met' if overhead / step <= 0.30 else 'NOT met'})")
    print(f"  per-step Python / step   {loop / step:6.2f}  (the stepping loop alone)")

    seconds = process_scaling(Duel(), matchups[: args.batch], args.repeats, warm=8)
    speedup = seconds[1] / seconds[2]
    print(f"\n3. process executor, {min(args.batch, n)} duels, best of {args.repeats}")
    for w, s in seconds.items():
        print(f"  {w} worker{'s' if w > 1 else ' '}  {s:6.2f} s  ({min(args.batch, n) / s:5.1f} "
              "duels/s)")
    print(f"  speed-up on 2 workers: {speedup:.2f}x (target >= 1.7: "
          f"{'met' if speedup >= 1.7 else 'NOT met'}); load average now "
          f"{os.getloadavg()[0]:.1f} (other processes share the cores)")

    duration = duel.n_steps * TIMESTEP
    moved = np.abs(np.concatenate([o.features["velocity"] for o in valid])) * duration
    print(f"\n4. random robots (both sides of {len(valid)} valid duels): centre of mass moved")
    print("  " + ", ".join(f"> {d} voxel{'s' if d > 1 else ''}: {np.mean(moved > d):.0%}"
                           for d in (1, 2, 5)) + f"; median {np.median(moved):.2f} voxels")

    renderer = ArenaRenderer()
    steps = list(range(1, duel.n_steps + 1, 4))
    t = time.perf_counter()
    for o in valid[:10]:
        renderer.render(o, steps)
    per_frame = (time.perf_counter() - t) / (10 * len(steps))
    print(f"\n5. renderer: {per_frame * 1e3:.2f} ms per 224x224 frame")
    if args.frame:
        write_png(renderer.render(valid[0], [duel.n_steps // 2])[0], args.frame)
        print(f"  frame at timestep {duel.n_steps // 2} of duel 0 written to {args.frame}")


def write_png(frame: np.ndarray, path: str) -> None:
    try:
        import imageio.v3 as iio
    except ImportError:
        sys.exit("--frame needs imageio: pip install 'game-wrestling[video]'")
    iio.imwrite(path, frame)


if __name__ == "__main__":
    main()
