""":func:`analyze`: the paper's measures of one run, step by step, each step in its module:

1. the intergenerational tournament, played or reused (:mod:`.tournament`), and Red's score
   in each duel from the domain's mapping;
2. Elo of every task (:mod:`.elo`);
3. the duels as 2-D points: a PCA of their behaviours, or a 2-D descriptor's plane
   (:mod:`.points`);
4. coverage and QD-score per generation and cumulative, novelty, size and behavioural
   complexity, and the domain's own measures of each generation's best pair (e.g.
   exploitability, for an evaluator that declares ``pair_measures``) (:mod:`.measures`);
5. optionally seed robustness (:mod:`.robustness`);

and the result, an :class:`~.results.Analysis`, cached in the run store as JSON (meta key
``analysis``; :func:`stored` reads it back) with the points in ``analysis_points``.
Everything reads the run store only.
"""

from __future__ import annotations

import time
from typing import Any

from ..config import build
from ..evaluation import Reporter
from ..plugins import registry
from ..store import RunStore
from .elo import rate
from .measures import check_grid, complexity, pair_measures, side_measures, sizes
from .points import duel_points, raw_limits, store_points
from .results import Analysis, Grid, PcaVariance, Sides
from .robustness import check_robustness_seed, seed_robustness
from .tournament import AnalysisError, play, run_config, scores


def analyze(store: RunStore, generations: list[int] | None = None, *, executor: str = "serial",
            workers: int | None = None, bins: int = 100, bin_size: float = 0.1,
            raw_units: bool = False, robustness_seed: int | None = None,
            reporter: Reporter | None = None,
            executor_options: dict[str, Any] | None = None) -> Analysis:
    """Play (or reuse) the intergenerational tournament and compute the paper's measures.

    Args:
        store: the run.
        generations: generations of both sides in the tournament (default: 1..n_gen).
        executor: how missing duels are evaluated (``serial``, ``process``, a plugin's).
        workers: its worker processes (default: one per core).
        bins: PCA grid resolution (cells per axis).
        bin_size: cell side for 2-D descriptors (no PCA), on their plane min-max normalised
            to [0, 1] (the reference's).
        raw_units: bin a 2-D descriptor's raw values instead, within its declared bounds
            (refused, before any duel is played, when it declares none).
        robustness_seed: also replay the tournament with this duel seed and report the
            change (mean and mean absolute fitness change, Spearman of the Elo ratings); not
            negative, not the run's own duel seed (:class:`AnalysisError`).
        reporter: progress of the tournament.
        executor_options: the executor's options (e.g. a Dask ``scheduler``).

    Returns:
        The analysis (its JSON is also stored in meta key ``analysis`` when the store can be
        written).
    """

    check_grid(bins, bin_size)
    config = run_config(store)
    if robustness_seed is not None:
        check_robustness_seed(robustness_seed, config.duel_seed)
    domain = registry().get("domains", config.plugin)
    built = build(config)
    descriptor = built.descriptor
    raw_limits(descriptor, raw_units)  # a --raw-units it cannot honour is refused first
    timings: dict[str, float] = {}

    t0 = time.perf_counter()
    t = play(store, generations, executor=executor, workers=workers, reporter=reporter,
             executor_options=executor_options)
    timings["tournament"] = time.perf_counter() - t0
    s = scores(t, domain)

    t0 = time.perf_counter()
    ratings = rate(t, s)
    timings["elo"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    plane = duel_points([(store, t)], descriptor, raw_units)
    grid = Grid.of(plane.pca, bins, bin_size, raw_units)
    timings["projection"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    measured = side_measures(t, s, plane.sides(0), grid)
    timings["coverage_novelty"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    domain_measures = pair_measures(store, t, ratings.red, ratings.blue, built.search_space,
                                    built.evaluator)
    if domain_measures:
        timings["pair_measures"] = time.perf_counter() - t0

    robust = None
    if robustness_seed is not None:
        robust = seed_robustness(store, t, ratings, domain, robustness_seed,
                                 executor=executor, workers=workers, reporter=reporter,
                                 executor_options=executor_options)
    result = Analysis(
        generations=Sides(tuple(sorted(t.red_gens)), tuple(sorted(t.blue_gens))),
        elo=ratings.per_generation(t),
        coverage=measured.coverage,
        qd_score=measured.qd_score,
        coverage_cumulative=measured.coverage_cumulative,
        qd_score_cumulative=measured.qd_score_cumulative,
        novelty=measured.novelty,
        size=sizes(store, t),
        complexity=complexity(t),
        ratings=ratings.by_id(t),
        # explained variance of the one PCA, or of each side's (per-side descriptors)
        pca=None if plane.explained is None else PcaVariance(plane.explained.red,
                                                             plane.explained),
        per_side=bool(descriptor.per_side),
        grid=grid,
        duels=int(t.valid.size),
        invalid_duels=int((~t.valid).sum()),
        seed_robustness=robust,
        pair_measures=domain_measures,
        timings={k: round(v, 4) for k, v in timings.items()},
    )
    store_points(store, t, plane.points[0])
    if store.writable:  # else computed only (a read-only store: see RunStore.open)
        store.set_meta("analysis", result.to_json())
    return result


def stored(store: RunStore) -> Analysis | None:
    """The analysis cached in a run store, or None when it has none, or one this release
    cannot read (damaged or crafted: it is analysed again rather than shown)."""
    value = store.meta_or("analysis", None)
    if value is None:
        return None
    try:
        return Analysis.from_json(value)
    except AnalysisError:
        return None
