"""How often random trees meet: the share of random duels that deal any damage, per geometry.

    python benchmarks/parabellum_geometry.py [--duels 200] [--depth 3] [--shape reference]

Each duel pairs two random trees (the search space's initial trees, ``domain.init_depth``) on
the full battle (5 x 32 units a side, 100 steps), with the run's fixed duel seed 0; a duel
"deals damage" when either side's fitness is above 0. ``near`` is this plugin's geometry (16 m
between the sides), ``reference`` the reference code's (about 40 m; REFERENCE.md 1).
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from game.model import Matchup
from game_parabellum import Battle
from game_parabellum.battle import GEOMETRIES
from game_parabellum.variation import Trees


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duels", type=int, default=200)
    ap.add_argument("--depth", type=int, default=3)
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--shape", default="reference", choices=("reference", "ours"),
                    help="domain.init_shape of the random trees")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    space = Trees(init_depth=args.depth, init_shape=args.shape)
    pairs = [(space.sample(rng, "red"), space.sample(rng, "blue")) for _ in range(args.duels)]
    for geometry in GEOMETRIES:
        ev = Battle(steps=args.steps, batch=16, geometry=geometry)
        t = time.perf_counter()
        out = ev.evaluate([Matchup(r, b, 0) for r, b in pairs])
        f = np.array([[o.fitness_red, o.fitness_blue] for o in out])
        hit = (f > 0).any(1)
        print(f"{geometry:9}: {hit.mean():6.1%} of {args.duels} random duels deal damage "
              f"(both sides: {(f > 0).all(1).mean():.1%}); mean fitness {f.mean():.4f}; "
              f"{time.perf_counter() - t:.1f} s")


if __name__ == "__main__":
    main()
