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
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np
from scipy.stats import mannwhitneyu

from ..config import build
from ..evaluation import Context, Reporter, make_executor
from ..model import RED, digest
from ..plugins import registry
from ..store import RunStore
from . import analyze, by_side, check_grid, duel_points, side_measures
from .elo import elo_ratings
from .tournament import AnalysisError, load, run_config, scores, sides

IGNORED = ("seed", "eval_seed", "checkpoint_every", "store_all")


def variant_of(config: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """A variant's key (digest of the config without seeds) and the config it stands for."""
    core = {k: v for k, v in config.items() if k not in IGNORED}
    return digest(core), core


def compare(stores: list[RunStore], names: list[str], *, top: int = 10, executor: str = "serial",
            workers: int | None = None, bins: int = 100, bin_size: float = 0.1,
            raw_units: bool = False, reporter: Reporter | None = None
            ) -> dict[str, Any]:
    """Compare runs; returns JSON-compatible results (see the module docstring)."""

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
    picks: dict[str, list[tuple[int, int]]] = {"red": [], "blue": []}  # (run, solution id)
    tournaments = []
    for k, store in enumerate(stores):
        result = store.meta_or("analysis", None) or analyze(store, executor=executor,
                                                            workers=workers)
        red, blue = sides(store, sorted({*map(int, result["elo"]["red"]),
                                         *map(int, result["elo"]["blue"])}))
        tournaments.append(load(store, "main", red, blue))
        ratings = {int(i): v for i, v in result["ratings"].items()}
        for side, gens in (("red", red), ("blue", blue)):
            ids = sorted({i for ids in gens.values() for i in ids},
                         key=lambda i: (-ratings.get(i, -np.inf), i))
            picks[side].extend((k, i) for i in ids[:top])

    comps = build(first)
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
    domain = registry().get("domains", first.plugin)
    n_r, n_b = len(picks["red"]), len(picks["blue"])
    s = np.full((n_r, n_b), np.nan)
    valid = np.zeros((n_r, n_b), dtype=bool)
    for n, o in enumerate(outcomes):
        if o.valid:
            i, j = divmod(n, n_b)
            s[i, j] = domain.red_score(o.fitness_red, o.fitness_blue)
            valid[i, j] = True
    r_elo, b_elo = elo_ratings(np.nan_to_num(s), mask=valid)
    per_run = {k: [] for k in range(len(stores))}
    for (k, _), v in zip(picks["red"], r_elo, strict=True):
        per_run[k].append(float(v))
    for (k, _), v in zip(picks["blue"], b_elo, strict=True):
        per_run[k].append(float(v))

    variants: dict[str, dict[str, Any]] = {}
    for k, store in enumerate(stores):
        key, cfg = variant_of(store.meta("config"))
        variants.setdefault(key, {"config": cfg, "runs": []})["runs"].append(k)
    keys = list(variants)
    differing = sorted({field for a, b in itertools.combinations(keys, 2)
                        for field in variants[a]["config"]
                        if variants[a]["config"].get(field) != variants[b]["config"].get(field)})
    for key in keys:
        variants[key]["label"] = ", ".join(f"{f}={variants[key]['config'].get(f)}"
                                           for f in differing) or key
    tests = []
    n_tests = max(1, len(keys) * (len(keys) - 1) // 2)
    for a, b in itertools.combinations(keys, 2):
        xa = [v for k in variants[a]["runs"] for v in per_run[k]]
        xb = [v for k in variants[b]["runs"] for v in per_run[k]]
        res = mannwhitneyu(xa, xb, alternative="two-sided")
        tests.append({"a": variants[a]["label"], "b": variants[b]["label"],
                      "u": float(res.statistic), "p": float(res.pvalue),
                      "p_bonferroni": float(min(1.0, res.pvalue * n_tests))})

    # one joint PCA over every run (per side for a per-side descriptor), or raw 2-D points
    points, explained = duel_points(list(zip(stores, tournaments, strict=True)),
                                    comps.descriptor, raw_units)
    table = []
    for k, t in enumerate(tournaments):
        sc = scores(t, domain)
        m = side_measures(t, sc, by_side(points[k]), explained is None, bins, bin_size,
                          raw_units)
        row = {"run": names[k], "variant": variants[variant_of(stores[k].meta("config"))[0]][
            "label"], "elo_mean": float(np.mean(per_run[k])),
            "elo_median": float(np.median(per_run[k]))}
        for side in ("red", "blue"):
            row[f"coverage_{side}"] = float(np.mean(list(m["coverage"][side].values())))
            row[f"qd_score_{side}"] = float(np.mean(list(m["qd_score"][side].values())))
            # cumulative: over all the run's generations of the side (its last value)
            for key in ("coverage_cumulative", "qd_score_cumulative"):
                last = m[key][side]
                row[f"{key}_{side}"] = last[max(last, key=int)] if last else 0.0
        table.append(row)
    return {
        "runs": names,
        "top": top,
        "elo": {names[k]: v for k, v in per_run.items()},
        "variants": [{"label": variants[k]["label"], "runs": [names[i] for i in variants[k][
            "runs"]]} for k in keys],
        "mann_whitney": tests,
        "table": table,
        "pca": None if explained is None else {"explained_variance_ratio": explained["red"]},
        "grid": ({"bins": bins} if explained is not None else
                 {"bin_size": bin_size, "plane": "raw" if raw_units else "min-max"}),
    }
