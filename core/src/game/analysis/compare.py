"""Comparison of runs: variants or replications of the same domain (paper, "Quality").

1. Each run is analysed (its intergenerational tournament, reused when stored).
2. The ``top`` (10) best solutions of each side of each run, by their Elo in their own run's
   tournament, meet in one round-robin: every picked Red against every picked Blue, played
   with the first run's domain settings and duel seed (the runs must share the domain and its
   options).
3. Elo over the round-robin; a run's Elo values are those of its picks (both sides).
4. Runs with the same configuration apart from the seed form a variant; Mann-Whitney U tests
   (two-sided) between every pair of variants on their picks' Elo values, Bonferroni-corrected
   (p times the number of pairs, capped at 1).
5. Coverage and QD-score side by side, on one PCA fitted over the tournaments of every run (a
   2-D descriptor's plane min-max normalised over every run, or raw with ``raw_units``): the
   mean over generations, and the cumulative value over all of them.

The result is a :class:`~.results.Comparison` (its ``to_json()`` is ``game compare --json``).
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from ..config import build
from ..evaluation import Context, Reporter, make_executor
from ..model import RED, digest
from ..plugins import registry
from ..store import RunStore
from .elo import elo_ratings
from .measures import SideMeasures, check_grid, side_measures
from .pipeline import analyze, stored
from .points import duel_points
from .results import Comparison, ComparisonRow, Grid, MannWhitney, PcaVariance, Sides, Variant
from .tournament import AnalysisError, Tournament, load, run_config, scores, sides

IGNORED = ("seed", "eval_seed", "checkpoint_every", "store_all")


def variant_of(config: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """A variant's key (digest of the config without seeds) and the config it stands for."""
    core = {k: v for k, v in config.items() if k not in IGNORED}
    return digest(core), core


def compare(stores: list[RunStore], names: list[str], *, top: int = 10, executor: str = "serial",
            workers: int | None = None, bins: int = 100, bin_size: float = 0.1,
            raw_units: bool = False, reporter: Reporter | None = None) -> Comparison:
    """Compare runs (see the module docstring for the steps).

    Args:
        stores: the runs, at least two, of one domain and its settings.
        names: a distinct name for each.
        top: best solutions of each side of each run in the round-robin.
        executor, workers: how the duels (and a missing analysis) are played.
        bins, bin_size, raw_units: the coverage grid, as :func:`~.pipeline.analyze`'s.
        reporter: progress of the round-robin.
    """

    if len(stores) < 2:
        raise AnalysisError("compare needs at least two runs")
    if len(set(names)) < len(names):
        raise AnalysisError("compare needs distinct names for its runs, got "
                            f"{', '.join(names)}")
    if isinstance(top, bool) or not isinstance(top, int) or top < 1:
        raise AnalysisError(f"top must be a whole number of at least 1, got {top!r}")
    check_grid(bins, bin_size)
    configs = [run_config(s) for s in stores]
    first = configs[0]
    for name, c in zip(names[1:], configs[1:], strict=True):
        if c.plugin != first.plugin or dict(c.domain) != dict(first.domain):
            raise AnalysisError(f"run {name} is of another domain or domain settings than "
                                f"{names[0]}; only runs of one domain can be compared")
    tournaments, picks = _picks(stores, top, executor, workers)
    comps = build(first)
    domain = registry().get("domains", first.plugin)
    per_run = _round_robin(stores, picks, first, comps, domain, executor, workers, reporter)
    variants = _variants(stores, names)
    tests = _tests(variants, names, per_run)
    # one joint PCA over every run (per side for a per-side descriptor), or raw 2-D points
    plane = duel_points(list(zip(stores, tournaments, strict=True)), comps.descriptor,
                        raw_units)
    grid = Grid.of(plane.pca, bins, bin_size, raw_units)
    label = {run: v.label for v in variants for run in v.runs}
    table = []
    for k, t in enumerate(tournaments):
        m = side_measures(t, scores(t, domain), plane.sides(k), grid)
        table.append(_row(names[k], label[names[k]], per_run[k], m))
    return Comparison(
        runs=tuple(names),
        top=top,
        elo={names[k]: tuple(v) for k, v in per_run.items()},
        variants=tuple(variants),
        mann_whitney=tuple(tests),
        table=tuple(table),
        pca=None if plane.explained is None else PcaVariance(plane.explained.red),
        grid=grid,
    )


def _picks(stores: list[RunStore], top: int, executor: str, workers: int | None
           ) -> tuple[list[Tournament], dict[str, list[tuple[int, int]]]]:
    """Step 1 and the picks of step 2: each run's tournament, and the ``top`` best tasks of
    each side of each run by their own run's Elo, as (run, solution id) by side."""
    picks: dict[str, list[tuple[int, int]]] = {"red": [], "blue": []}
    tournaments = []
    for k, store in enumerate(stores):
        result = stored(store) or analyze(store, executor=executor, workers=workers)
        red, blue = sides(store, sorted({*result.generations.red, *result.generations.blue}))
        tournaments.append(load(store, "main", red, blue))
        for side, gens in (("red", red), ("blue", blue)):
            ids = sorted({i for ids in gens.values() for i in ids},
                         key=lambda i: (-result.ratings.get(i, -np.inf), i))
            picks[side].extend((k, i) for i in ids[:top])
    return tournaments, picks


def _round_robin(stores: list[RunStore], picks: dict[str, list[tuple[int, int]]], first: Any,
                 comps: Any, domain: Any, executor: str, workers: int | None,
                 reporter: Reporter | None) -> dict[int, list[float]]:
    """Steps 2 and 3: every picked Red against every picked Blue with the first run's
    settings, and each run's picks' Elo over that round-robin (Red's, then Blue's)."""
    space = comps.search_space
    genomes = {}
    for k, store in enumerate(stores):
        wanted = [i for side in picks.values() for (kk, i) in side if kk == k]
        for sid, genome in store.decode_genomes(space, wanted, what="a best solution").items():
            genomes[(k, sid)] = genome
    pairs = [(r, b) for r in picks["red"] for b in picks["blue"]]
    engine = make_executor(comps, executor, workers)
    reporter = reporter or Reporter()
    try:
        ctx = Context(first, comps, stores[0], engine, reporter)
        reporter.start_tournament(0, len(pairs), 0)
        outcomes = []
        for start in range(0, len(pairs), 256):
            chunk = pairs[start : start + 256]
            out, _, _ = ctx.play(RED, [genomes[r] for r, _ in chunk],
                                 [genomes[b] for _, b in chunk], {})
            outcomes.extend(out)
            reporter.update_tournament(start + len(chunk))
    finally:
        engine.close()
    n_r, n_b = len(picks["red"]), len(picks["blue"])
    s = np.full((n_r, n_b), np.nan)
    valid = np.zeros((n_r, n_b), dtype=bool)
    for n, o in enumerate(outcomes):
        if o.valid:
            i, j = divmod(n, n_b)
            s[i, j] = domain.red_score(o.fitness_red, o.fitness_blue)
            valid[i, j] = True
    r_elo, b_elo = elo_ratings(np.nan_to_num(s), mask=valid)
    per_run: dict[int, list[float]] = {k: [] for k in range(len(stores))}
    for (k, _), v in zip(picks["red"], r_elo, strict=True):
        per_run[k].append(float(v))
    for (k, _), v in zip(picks["blue"], b_elo, strict=True):
        per_run[k].append(float(v))
    return per_run


def _variants(stores: list[RunStore], names: list[str]) -> list[Variant]:
    """Step 4's variants: runs with one configuration apart from the seeds, labelled by the
    settings that differ between variants, in the order of their first run."""
    configs: dict[str, dict[str, Any]] = {}
    runs: dict[str, list[str]] = {}
    for store, name in zip(stores, names, strict=True):
        key, cfg = variant_of(store.meta("config"))
        configs.setdefault(key, cfg)
        runs.setdefault(key, []).append(name)
    keys = list(configs)
    differing = sorted({field for a, b in itertools.combinations(keys, 2)
                        for field in configs[a] if configs[a].get(field) != configs[b].get(field)})
    return [Variant(", ".join(f"{f}={configs[key].get(f)}" for f in differing) or key,
                    tuple(runs[key])) for key in keys]


def _tests(variants: list[Variant], names: list[str], per_run: dict[int, list[float]]
           ) -> list[MannWhitney]:
    """Step 4's tests: Mann-Whitney U (two-sided) between every pair of variants on their
    picks' Elo values, Bonferroni-corrected (p times the number of pairs, at most 1)."""
    from scipy.stats import mannwhitneyu  # heavy: imported on first use

    index = {name: k for k, name in enumerate(names)}
    tests = []
    n_tests = max(1, len(variants) * (len(variants) - 1) // 2)
    for a, b in itertools.combinations(variants, 2):
        xa = [x for run in a.runs for x in per_run[index[run]]]
        xb = [x for run in b.runs for x in per_run[index[run]]]
        res = mannwhitneyu(xa, xb, alternative="two-sided")
        tests.append(MannWhitney(a.label, b.label, float(res.statistic), float(res.pvalue),
                                 float(min(1.0, res.pvalue * n_tests))))
    return tests


def _row(name: str, variant: str, elo: list[float], m: SideMeasures) -> ComparisonRow:
    """Step 5: one run's row; coverage and QD-score averaged over its generations, and
    cumulative over all of them (the last generation's cumulative value)."""

    def mean(series: Sides[dict[int, float]]) -> Sides[float]:
        return series.map(lambda s: float(np.mean(list(s.values()))))

    def last(series: Sides[dict[int, float]]) -> Sides[float]:
        return series.map(lambda s: s[max(s)] if s else 0.0)

    return ComparisonRow(name, variant, float(np.mean(elo)), float(np.median(elo)),
                         mean(m.coverage), mean(m.qd_score), last(m.coverage_cumulative),
                         last(m.qd_score_cumulative))
