"""Wrestling: how high robots go (the plausibility check of issue #12, item 8).

Prints, seeded, so that two versions of the simulation compare on the same robots:

1. the 1x4 column of vertical anti-phase actuators (types 6) against a passive opponent (one
   rigid voxel at the other wall): its mean and highest centre-of-mass height over a duel;
2. random valid robots (EvoGym's sampler) against random opponents, one duel each: the share
   whose mean centre-of-mass height is above 5 and above 10 voxels, the median and the 90th
   percentile, and (to watch locomotion) the share whose centre of mass moves > 1 voxel;
3. the same random bodies with every actuator made vertical and in one phase (type 6), the
   bodies most prone to hop (a quick run's tournament held such hoppers): the same shares.

A 5x5 robot at rest has its centre of mass at most 2.5 voxels up (its point masses' centres
are at y = 0 .. 5), so a mean above 5 is a robot that spends the duel in the air.

    python benchmarks/wrestling_heights.py [--robots N] [--seed S] [--set KEY=VALUE ...]

``--set`` passes a domain option to the evaluator (``--set amplitude=0.4``), so that an old
behaviour can be measured with the same script.
"""

from __future__ import annotations

import argparse
import os
import time

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import numpy as np  # noqa: E402
from game.model import Matchup  # noqa: E402
from game_wrestling import Duel, morphology  # noqa: E402
from game_wrestling.duel import centre_of_mass  # noqa: E402
from game_wrestling.physics import TIMESTEP, plan_body, simulate  # noqa: E402

COLUMN = [[0, 0, 0, 0, 0], [0, 0, 6, 0, 0], [0, 0, 6, 0, 0], [0, 0, 6, 0, 0], [0, 0, 6, 0, 0]]
PASSIVE = [[0] * 5] * 4 + [[0, 0, 1, 0, 0]]  # one rigid voxel: no actuator, it only sits


def _value(text: str):
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text


def column_heights(duel: Duel) -> np.ndarray:
    """The column's centre-of-mass height at timesteps 1..steps against the passive robot."""
    column, passive = plan_body(np.array(COLUMN), duel.params), plan_body(np.array(PASSIVE),
                                                                           duel.params)
    sim = simulate(column, passive, duel.params)
    return centre_of_mass(sim.points[:, : sim.n_left], column.mass)[1:, 1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=300, help="random robots (one duel each)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a domain option of the evaluator (repeatable)")
    args = parser.parse_args()
    options = dict(kv.split("=", 1) for kv in args.set)
    duel = Duel(**{k: _value(v) for k, v in options.items()})
    print(f"wrestling heights: {duel.params}")

    h = column_heights(duel)
    print(f"\n1. the 1x4 column of type-6 actuators against a passive voxel: mean centre-of-mass "
          f"height {h.mean():.2f} voxels, highest {h.max():.2f} (at rest: 2.00)")

    rng = np.random.default_rng(args.seed)
    matchups = [Matchup(morphology.sample(rng), morphology.sample(rng), 0)
                for _ in range(args.robots)]
    t0 = time.perf_counter()
    outcomes = duel.evaluate(matchups)
    wall = time.perf_counter() - t0
    valid = [o for o in outcomes if o.valid]
    heights = heights_of(valid)
    moved = np.array([abs(o.features["velocity"][0]) for o in valid]) * duel.n_steps * TIMESTEP
    print(f"\n2. {len(matchups)} random robots against random opponents ({len(valid)} valid "
          f"duels, {len(valid) / wall:.1f} duels/s wall): mean centre-of-mass height")
    print(f"  > 5 voxels: {np.mean(heights > 5):.1%}   > 10 voxels: {np.mean(heights > 10):.1%}"
          f"   median {np.median(heights):.2f}   90th percentile "
          f"{np.percentile(heights, 90):.2f}   highest {heights.max():.2f}")
    print(f"  centre of mass moved > 1 voxel: {np.mean(moved > 1):.0%} "
          f"(> 5: {np.mean(moved > 5):.0%}; median {np.median(moved):.2f} voxels)")

    hoppers = []
    for m in matchups:
        body = np.array(m.red)
        body[np.isin(body, morphology.ACTUATED)] = morphology.V_ANTI
        hoppers.append(Matchup(body, m.blue, 0))
    h3 = heights_of(duel.evaluate(hoppers))
    print("\n3. the same bodies, every actuator vertical and in one phase (type 6):")
    print(f"  > 5 voxels: {np.mean(h3 > 5):.1%}   > 10 voxels: {np.mean(h3 > 10):.1%}"
          f"   median {np.median(h3):.2f}   90th percentile {np.percentile(h3, 90):.2f}"
          f"   highest {h3.max():.2f}")


def heights_of(outcomes) -> np.ndarray:
    """Red's mean centre-of-mass height in each valid outcome."""
    return np.array([o.features["height"][0] for o in outcomes if o.valid])

if __name__ == "__main__":
    main()
