"""Analysis of runs, as the paper measures them (section "Measures" and the case studies).

:func:`analyze` plays (or reuses) the intergenerational tournament of a run and computes, per
generation and side: Elo (:mod:`.elo`), coverage and QD-score on a 2-D PCA grid (per
generation and cumulative), the share of
new ranking vectors (open-endedness), solution size and behavioural complexity
(:mod:`.measures`); optionally seed robustness. The result is stored as JSON in the run store
(meta key ``analysis``) and the 2-D points in ``analysis_points``; everything reads the run
store only.

A per-side descriptor (``Descriptor.per_side``, e.g. hearthbreaker's ``mana``) is analysed
per side on the side's own half of each duel's behaviour (its own PCA, or its raw 2-D plane):
``analysis_points`` then holds a ``red`` and a ``blue`` point per duel instead of one
``both`` point.

Behavioural complexity needs action counts: a domain reports them as the features
``atomic_counts_red`` and ``atomic_counts_blue`` (how often each atomic action ran, over the
duel: the paper's entropy over atomics; read first when present) or ``actions_red`` and
``actions_blue`` (counts per action type). The entropy (log2) is over one side's counts.
"""

from __future__ import annotations

import json
import time
from typing import Any

import numpy as np
from scipy.stats import spearmanr

from ..components import archive_dim, side_part
from ..config import build
from ..evaluation import Reporter
from ..plugins import registry
from ..store import RunStore
from . import measures
from .elo import elo_ratings
from .tournament import (
    AnalysisError,
    Tournament,
    behaviours,
    parse_generations,
    play,
    run_config,
    scores,
)

__all__ = ["AnalysisError", "analyze", "tournament_points", "parse_generations"]

POINTS_SCHEMA = """
CREATE TABLE IF NOT EXISTS analysis_points (
    tag TEXT NOT NULL, side TEXT NOT NULL, red_id INTEGER NOT NULL, blue_id INTEGER NOT NULL,
    x REAL NOT NULL, y REAL NOT NULL, PRIMARY KEY (tag, side, red_id, blue_id));
"""


def _per_gen(gens: dict[int, np.ndarray], values: np.ndarray) -> dict[str, float]:
    return {str(g): float(np.mean(values[idx])) if len(idx) else float("nan")
            for g, idx in sorted(gens.items())}


def side_parts(descriptor: Any) -> dict[str, slice]:
    """The parts of a duel's behaviour analysed apart: each side's half for a per-side
    descriptor (keys ``red``, ``blue``), else the whole behaviour (key ``both``)."""

    if not descriptor.per_side:
        return {"both": slice(None)}
    return {side: side_part(descriptor, side) for side in ("red", "blue")}


def by_side(parts: dict[str, Any]) -> dict[str, Any]:
    """``{"red": ..., "blue": ...}`` of what :func:`side_parts`' keys map to."""
    return {side: parts.get(side, parts.get("both")) for side in ("red", "blue")}


def project(stores_and_tournaments: list[tuple[RunStore, Tournament]], seed: int = 0,
            sample: int = measures.PCA_SAMPLE, part: slice = slice(None)
            ) -> tuple[list[np.ndarray], measures.Projection]:
    """One PCA over the behaviours (their ``part``) of every given tournament; ``(R, B, 2)``
    points in [0, 1] (NaN where invalid) for each, and the projection."""
    rng = np.random.default_rng(seed)
    picks = []
    total = sum(int(t.valid.sum()) for _, t in stores_and_tournaments)
    share = min(1.0, sample / max(total, 1))
    for _, t in stores_and_tournaments:
        idx = np.argwhere(t.valid)
        keep = idx[rng.random(len(idx)) < share] if share < 1 else idx
        picks.append({(int(i), int(j)) for i, j in keep})
    fit = [x for (store, t), only in zip(stores_and_tournaments, picks, strict=True)
           for _, _, x in behaviours(store, t, only=only, part=part)]
    if not fit:
        raise AnalysisError("the tournament has no valid duel with a behaviour")
    proj = measures.Projection(np.concatenate(fit), seed=seed)
    out = []
    for store, t in stores_and_tournaments:
        pts = np.full((*t.valid.shape, 2), np.nan)
        for rows, cols, x in behaviours(store, t, part=part):
            pts[rows, cols] = proj.transform(x)
        out.append(pts)
    proj.fit_scale(np.concatenate([p.reshape(-1, 2) for p in out]))
    return [proj.scale(p) for p in out], proj


def duel_points(stores_and_tournaments: list[tuple[RunStore, Tournament]], descriptor: Any,
                raw_units: bool = False
                ) -> tuple[list[dict[str, np.ndarray]], dict[str, Any] | None]:
    """Each tournament's 2-D duel points, keyed as :func:`side_parts`, and the PCA's explained
    variance by side (None when the behaviours, or each side's half, are 2-D: no PCA).

    One PCA is fitted over every given tournament (per side for a per-side descriptor). A 2-D
    plane is min-max normalised over every given tournament (per side likewise), as the
    reference does, unless ``raw_units`` (its raw values).
    """

    raw2d = archive_dim(descriptor) == 2
    runs: list[dict[str, np.ndarray]] = [{} for _ in stores_and_tournaments]
    explained: dict[str, list[float]] = {}
    for key, part in side_parts(descriptor).items():
        if raw2d:
            for k, (store, t) in enumerate(stores_and_tournaments):
                pts = np.full((*t.valid.shape, 2), np.nan)
                for rows, cols, x in behaviours(store, t, part=part):
                    pts[rows, cols] = x
                runs[k][key] = pts
            if not raw_units:
                scaled = measures.minmax([run[key] for run in runs])
                for run, pts in zip(runs, scaled, strict=True):
                    run[key] = pts
        else:
            points, proj = project(stores_and_tournaments, part=part)
            for k, pts in enumerate(points):
                runs[k][key] = pts
            explained[key] = proj.explained_variance_ratio
    return runs, (None if raw2d else by_side(explained))


def side_measures(t: Tournament, s: np.ndarray, points: dict[str, np.ndarray] | None,
                  raw2d: bool, bins: int, bin_size: float, raw_units: bool = False
                  ) -> dict[str, dict[str, dict[str, float]]]:
    """Coverage, QD-score and novelty per generation for both sides of one tournament, and
    coverage and QD-score cumulative over the side's generations (``coverage_cumulative``,
    ``qd_score_cumulative``: the duels of every generation up to each, on the same grid).

    ``points``: each side's ``(R, B, 2)`` points of the duels (see :func:`by_side`), in
    [0, 1] unless ``raw_units`` (a 2-D plane's raw values, binned as they are).
    """
    out: dict[str, dict[str, dict[str, float]]] = {
        "coverage": {}, "qd_score": {}, "coverage_cumulative": {}, "qd_score_cumulative": {},
        "novelty": {}}
    for side, gens, mine in (("red", t.red_gens, s), ("blue", t.blue_gens, 1.0 - s.T)):
        out["novelty"][side] = {str(g): v for g, v in measures.novelty(mine, gens).items()}
        if points is None:
            continue
        pts = points[side] if side == "red" else points[side].transpose(1, 0, 2)
        cov, qd, cov_cum, qd_cum = {}, {}, {}, {}
        seen_cells, seen_values = [], []
        for g, rows in sorted(gens.items()):
            xy = pts[rows].reshape(-1, 2)
            val = mine[rows].reshape(-1)
            ok = np.isfinite(xy).all(axis=1) & np.isfinite(val)
            if raw2d and raw_units:
                cells = measures.bin_cells(xy[ok], bin_size)
                n_cells = int(np.ceil(1 / bin_size)) ** 2
            elif raw2d:
                cells, n_cells = measures.unit_bin_cells(xy[ok], bin_size)
            else:
                cells = measures.grid_cells(xy[ok], bins)
                n_cells = bins * bins
            cov[str(g)], qd[str(g)] = measures.coverage_qd(cells, val[ok], n_cells)
            seen_cells.append(cells)
            seen_values.append(val[ok])
            cov_cum[str(g)], qd_cum[str(g)] = measures.coverage_qd(
                np.concatenate(seen_cells), np.concatenate(seen_values), n_cells)
        out["coverage"][side], out["qd_score"][side] = cov, qd
        out["coverage_cumulative"][side], out["qd_score_cumulative"][side] = cov_cum, qd_cum
    return out


def check_grid(bins: int, bin_size: float) -> None:
    """Refuse a coverage grid that has no cells (``bins`` below 1) or cells that are not in
    (0, 1] (``bin_size``; NaN included)."""
    if isinstance(bins, bool) or not isinstance(bins, (int, np.integer)) or bins < 1:
        raise AnalysisError(f"bins must be a whole number of at least 1, got {bins!r}")
    if not 0 < bin_size <= 1:
        raise AnalysisError(f"bin_size must be in (0, 1], got {bin_size!r}")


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


def analyze(store: RunStore, generations: list[int] | None = None, *, executor: str = "serial",
            workers: int | None = None, bins: int = 100, bin_size: float = 0.1,
            raw_units: bool = False, robustness_seed: int | None = None,
            reporter: Reporter | None = None) -> dict[str, Any]:
    """Play (or reuse) the intergenerational tournament and compute the paper's measures.

    Args:
        store: the run.
        generations: generations of both sides in the tournament (default: 1..n_gen).
        executor, workers: how missing duels are evaluated.
        bins: PCA grid resolution (cells per axis).
        bin_size: cell side for 2-D descriptors (no PCA), on their plane min-max normalised
            to [0, 1] (the reference's).
        raw_units: bin a 2-D descriptor's raw values instead (taken in [0, 1]).
        robustness_seed: also replay the tournament with this duel seed and report the
            change (mean and mean absolute fitness change, Spearman of the Elo ratings); not
            negative, not the run's own duel seed (:class:`AnalysisError`).
        reporter: progress of the tournament.

    Returns:
        The analysis as JSON-compatible data (also stored in meta key ``analysis``).
    """

    check_grid(bins, bin_size)
    config = run_config(store)
    if robustness_seed is not None:
        check_robustness_seed(robustness_seed, config.duel_seed)
    domain = registry().get("domains", config.plugin)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    t = play(store, generations, executor=executor, workers=workers, reporter=reporter)
    timings["tournament"] = time.perf_counter() - t0
    gens_used = sorted({*t.red_gens, *t.blue_gens})
    s = scores(t, domain)

    t0 = time.perf_counter()
    r_elo, b_elo = elo_ratings(np.nan_to_num(s), mask=t.valid)
    timings["elo"] = time.perf_counter() - t0

    t0 = time.perf_counter()

    descriptor = build(config).descriptor
    (pts,), explained = duel_points([(store, t)], descriptor, raw_units)
    raw2d = explained is None
    timings["projection"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    per_side = side_measures(t, s, by_side(pts), raw2d, bins, bin_size, raw_units)
    timings["coverage_novelty"] = time.perf_counter() - t0

    ids = [*map(int, t.red_ids), *map(int, t.blue_ids)]
    marks = ",".join("?" * len(ids))
    sizes = dict(store.conn.execute(f"SELECT id, size FROM solutions WHERE id IN ({marks})", ids))
    if len(sizes) < len(set(ids)):
        missing = min(set(ids) - set(sizes))
        raise store._damaged(f"solution {missing}, a task of the tournament, is not in the "
                             "solutions table")
    size = {"red": _per_gen(t.red_gens, np.array([sizes[int(i)] for i in t.red_ids])),
            "blue": _per_gen(t.blue_gens, np.array([sizes[int(i)] for i in t.blue_ids]))}
    complexity = _complexity(t)

    result: dict[str, Any] = {
        "generations": {"red": sorted(t.red_gens), "blue": sorted(t.blue_gens)},
        "elo": {"red": _per_gen(t.red_gens, r_elo), "blue": _per_gen(t.blue_gens, b_elo)},
        **per_side,
        "size": size,
        "complexity": complexity,
        "ratings": {**{str(int(i)): float(v) for i, v in zip(t.red_ids, r_elo, strict=True)},
                    **{str(int(i)): float(v) for i, v in zip(t.blue_ids, b_elo, strict=True)}},
        # explained variance of the one PCA, or of each side's (per-side descriptors)
        "pca": None if raw2d else {"explained_variance_ratio": explained["red"],
                                   "explained_by_side": explained},
        "per_side": descriptor.per_side,
        "grid": ({"bin_size": bin_size, "plane": "raw" if raw_units else "min-max"} if raw2d
                 else {"bins": bins}),
        "duels": int(t.valid.size),
        "invalid_duels": int((~t.valid).sum()),
        "seed_robustness": None,
    }
    if robustness_seed is not None:
        t2 = play(store, gens_used, tag=f"seed-{robustness_seed}", seed=robustness_seed,
                  executor=executor, workers=workers, reporter=reporter)
        both = t.valid & t2.valid
        r2, b2 = elo_ratings(np.nan_to_num(scores(t2, domain)), mask=t2.valid)
        rho = spearmanr(np.concatenate([r_elo, b_elo]), np.concatenate([r2, b2])).statistic
        robust: dict[str, Any] = {"seed": robustness_seed, "elo_spearman": float(rho),
                                  "duels_valid_in_both": int(both.sum())}
        for side, (a, b) in (("red", (t.fitness_red, t2.fitness_red)),
                             ("blue", (t.fitness_blue, t2.fitness_blue))):
            delta = (b - a)[both]
            robust[f"mean_fitness_change_{side}"] = float(delta.mean()) if delta.size else None
            robust[f"mean_absolute_fitness_change_{side}"] = (
                float(np.abs(delta).mean()) if delta.size else None)
        result["seed_robustness"] = robust
    result["timings"] = {k: round(v, 4) for k, v in timings.items()}
    _store_points(store, t, pts)
    if store.writable:  # else computed only (a read-only store: see RunStore.open)
        store.set_meta("analysis", result)
    return result


def _complexity(t: Tournament) -> dict[str, dict[str, float]] | None:
    """Mean entropy of each side's action counts per generation (None without action counts):
    the ``atomic_counts_*`` features when the domain has them, else ``actions_*``."""
    first = next((f for f in t.features.flat if f), None)
    prefix = next((p for p in ("atomic_counts", "actions") if first and f"{p}_red" in first),
                  None)
    if prefix is None:
        return None
    out = {}
    for side, gens, key in (("red", t.red_gens, f"{prefix}_red"), ("blue", t.blue_gens,
                                                                     f"{prefix}_blue")):
        ent = np.full(t.valid.shape, np.nan)
        for i, j in zip(*np.nonzero(t.valid), strict=True):
            ent[i, j] = measures.entropy(t.features[i, j].get(key, ()))
        ent = ent if side == "red" else ent.T
        out[side] = {str(g): float(np.nanmean(ent[rows])) for g, rows in sorted(gens.items())}
    return out


def _store_points(store: RunStore, t: Tournament, points: dict[str, np.ndarray]) -> None:
    rows = [(t.tag, key, int(t.red_ids[i]), int(t.blue_ids[j]), float(pts[i, j, 0]),
             float(pts[i, j, 1]))
            for key, pts in points.items()
            for i, j in zip(*np.nonzero(np.isfinite(pts).all(axis=2)), strict=True)]
    if store.writable:
        with store.conn:
            columns = [r[1] for r in store.conn.execute("PRAGMA table_info(analysis_points)")]
            if columns and "side" not in columns:  # an older store's points: derived, redrawn
                store.conn.execute("DROP TABLE analysis_points")
    store.ensure_tables(POINTS_SCHEMA)
    with store.conn:
        store.conn.execute("DELETE FROM analysis_points WHERE tag = ?", (t.tag,))
        store.conn.executemany("INSERT INTO analysis_points VALUES (?, ?, ?, ?, ?, ?)", rows)


def tournament_points(store: RunStore, side: str = "red") -> dict[str, np.ndarray]:
    """The analysed tournament's 2-D points (PCA, min-max scaled) with both sides' fitness.

    ``side``: whose points, for a per-side descriptor (otherwise every duel has one point).
    Returns arrays ``xy (N, 2)``, ``fitness_red``, ``fitness_blue``, ``red_id``, ``blue_id``.
    """
    try:
        rows = store.conn.execute(
            "SELECT p.x, p.y, d.fitness_red, d.fitness_blue, p.red_id, p.blue_id"
            " FROM analysis_points p JOIN analysis_duels d ON d.tag = p.tag AND"
            " d.red_id = p.red_id AND d.blue_id = p.blue_id WHERE p.tag = 'main'"
            " AND p.side IN (?, 'both') ORDER BY p.red_id, p.blue_id", (side,)).fetchall()
    except Exception:  # noqa: BLE001 - tables absent: never analysed
        rows = []
    if not rows:
        raise AnalysisError("this run has not been analysed: run `game analyze` first")
    a = np.array(rows, dtype=np.float64)
    return {"xy": a[:, :2], "fitness_red": a[:, 2], "fitness_blue": a[:, 3],
            "red_id": a[:, 4].astype(np.int64), "blue_id": a[:, 5].astype(np.int64)}


def stored(store: RunStore) -> dict[str, Any] | None:
    """The stored analysis of a run, or None."""
    value = store.meta_or("analysis", None)
    return json.loads(json.dumps(value)) if value is not None else None
