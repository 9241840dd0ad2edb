"""Time of the analysis computations over a paper-scale tournament, the duels excluded.

A 1000 x 1000 Red-versus-Blue score matrix (10 generations of 100 tasks per side) with a
2560-D behaviour per duel (10^6 behaviours, 10 GB as float32: generated in chunks, never held
at once). Timed steps: Elo; the PCA fit on its sample; projecting every behaviour; coverage
and QD-score per generation and side on the 100 x 100 grid; novelty (ranking vectors).
Target: all steps together under 30 s on this machine.

    python benchmarks/analysis.py [--players 1000] [--dim 2560]
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from game.analysis.elo import elo_ratings  # noqa: E402
from game.analysis.measures import (  # noqa: E402
    PCA_SAMPLE,
    Projection,
    coverage_qd,
    grid_cells,
    novelty,
)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--players", type=int, default=1000)
    parser.add_argument("--dim", type=int, default=2560)
    parser.add_argument("--chunk", type=int, default=20000)
    args = parser.parse_args()
    n, dim = args.players, args.dim
    rng = np.random.default_rng(0)
    strength_r, strength_b = rng.normal(0, 200, n), rng.normal(0, 200, n)
    p = 1 / (1 + 10 ** ((strength_b[None] - strength_r[:, None]) / 400))
    scores = (rng.random((n, n)) < p).astype(np.float64)
    gens = {g: np.arange(g * n // 10, (g + 1) * n // 10) for g in range(10)}
    basis = rng.normal(size=(32, dim)).astype(np.float32)

    def chunk(start: int, size: int) -> np.ndarray:
        r = np.random.default_rng(start)
        z = r.normal(size=(size, 32)).astype(np.float32)
        return z @ basis + 0.1 * r.normal(size=(size, dim)).astype(np.float32)

    timings = {}
    t0 = time.perf_counter()
    elo_ratings(scores)
    timings["elo"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    proj = Projection(chunk(n * n + 1, PCA_SAMPLE))
    timings["pca fit"] = time.perf_counter() - t0

    points = np.empty((n * n, 2))
    projecting = 0.0
    for start in range(0, n * n, args.chunk):
        x = chunk(start, min(args.chunk, n * n - start))
        t0 = time.perf_counter()
        points[start : start + len(x)] = proj.transform(x)
        projecting += time.perf_counter() - t0
    timings["projection of every behaviour"] = projecting

    t0 = time.perf_counter()
    proj.fit_scale(points)
    xy = proj.scale(points).reshape(n, n, 2)
    for mine, pts in ((scores, xy), (1 - scores.T, xy.transpose(1, 0, 2))):
        for rows in gens.values():
            coverage_qd(grid_cells(pts[rows].reshape(-1, 2), 100), mine[rows].reshape(-1),
                        10000)
    timings["coverage and QD-score"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    novelty(scores, gens)
    novelty(1 - scores.T, gens)
    timings["novelty"] = time.perf_counter() - t0

    print(f"{n} x {n} tournament, {dim}-D behaviours ({n * n:,} duels)")
    for k, v in timings.items():
        print(f"  {k:<32} {v:7.2f} s")
    total = sum(timings.values())
    print(f"total {total:.2f} s (target < 30 s): {'met' if total < 30 else 'NOT met'}")


if __name__ == "__main__":
    main()
