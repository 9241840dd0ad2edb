"""Seed robustness: the run's tournament replayed with another duel seed (tag ``seed-N``),
and how much the fitness and the Elo ranking change (Spearman of every task's Elo)."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from ..evaluation import Reporter
from ..store import RunStore
from .elo import Ratings, rate
from .results import SeedRobustness, Sides
from .tournament import AnalysisError, Tournament, play, scores


def check_robustness_seed(seed: int, duel_seed: int) -> None:
    """Refuse a robustness seed that would replay the run's own tournament: a negative one
    (a negative duel seed means "the run's own") or the run's duel seed itself, which would
    report perfect robustness by construction."""
    if seed < 0:
        raise AnalysisError(f"the robustness seed must not be negative, got {seed} (a negative "
                            "duel seed is the run's own: it would compare the run with itself)")
    if seed == duel_seed:
        raise AnalysisError(f"robustness seed {seed} is the run's own duel seed: the replay "
                            "would be the run's tournament itself; choose another seed")


def seed_robustness(store: RunStore, t: Tournament, ratings: Ratings, domain: Any, seed: int,
                    *, executor: str = "serial", workers: int | None = None,
                    reporter: Reporter | None = None,
                    executor_options: dict[str, Any] | None = None) -> SeedRobustness:
    """Replay (or reuse) tournament ``t``'s generations with duel seed ``seed`` and compare.

    Args:
        store: the run.
        t: the run's tournament (tag ``main``), rated ``ratings``.
        ratings: ``t``'s Elo.
        domain: the run's domain (its ``red_score``).
        seed: the replay's duel seed (:func:`check_robustness_seed`).
        executor, workers, reporter, executor_options: how the replay's duels are played.
    """
    from scipy.stats import spearmanr  # heavy: imported on first use

    generations = sorted({*t.red_gens, *t.blue_gens})
    t2 = play(store, generations, tag=f"seed-{seed}", seed=seed, executor=executor,
              workers=workers, reporter=reporter, executor_options=executor_options)
    both = t.valid & t2.valid
    again = rate(t2, scores(t2, domain))
    with warnings.catch_warnings():  # a constant ranking (tiny runs): rho is NaN, said so
        warnings.simplefilter("ignore")
        rho = spearmanr(ratings.all(), again.all()).statistic
        sides_ = [(s, spearmanr(a, b) if len(a) >= 2 else None)
                  for s, a, b in (("red", ratings.red, again.red),
                                  ("blue", ratings.blue, again.blue))]
    side_rho: dict[str, float | None] = {}
    side_p: dict[str, float | None] = {}
    for side, res in sides_:
        side_rho[side] = None if res is None or not np.isfinite(res.statistic) else float(
            res.statistic)
        side_p[side] = None if res is None or not np.isfinite(res.pvalue) else float(res.pvalue)
    change: dict[str, float | None] = {}
    absolute: dict[str, float | None] = {}
    for side, (a, b) in (("red", (t.fitness_red, t2.fitness_red)),
                         ("blue", (t.fitness_blue, t2.fitness_blue))):
        delta = (b - a)[both]
        change[side] = float(delta.mean()) if delta.size else None
        absolute[side] = float(np.abs(delta).mean()) if delta.size else None
    return SeedRobustness(seed, float(rho), int(both.sum()),
                          Sides(change["red"], change["blue"]),
                          Sides(absolute["red"], absolute["blue"]),
                          Sides(side_rho["red"], side_rho["blue"]),
                          Sides(side_p["red"], side_p["blue"]))
