"""The paper's measures over a tournament: coverage and QD-score on a grid of behaviours,
open-endedness (new ranking vectors), behavioural complexity (action entropy).

Coverage and QD-score (paper, "Visual Diversity"): behaviours are projected on the two first
principal components of one PCA fitted over every behaviour being compared (a seeded sample of
at most ``PCA_SAMPLE`` of them when there are more), min-max scaled to [0, 1], and binned on a
``bins x bins`` grid (100 x 100 in the paper). A 2-D descriptor needs no PCA: its plane is
min-max normalised to [0, 1] (each axis over every point being compared, as the reference does)
and binned with square cells of side ``bin_size`` (:func:`unit_bin_cells`; the reference's
Hearthbreaker table uses 0.05, its Elo grid 0.1); ``raw_units`` places the values within the
descriptor's declared bounds instead (each axis's ``[low, high]`` as [0, 1]:
:func:`~.points.within_bounds`), binned alike, so coverage is at most 1. A side's elites in a
generation are, per cell, the best score among the duels its tasks played; coverage is the
share of occupied cells, QD-score the sum of the elites' scores divided by the number of cells
(the mean over all cells, empty ones counting 0). Both are also given cumulatively, as the
reference plots them: over the duels of the side's generations up to and including each one, on
the same grid. Scores, not raw fitness, are used so that the QD-score is non-negative and
comparable across domains.

Solution size is the domain's size of each task, averaged per generation. Behavioural
complexity needs action counts: a domain reports them as the features ``atomic_counts_red``
and ``atomic_counts_blue`` (how often each atomic action ran, over the duel: the paper's
entropy over atomics; read first when present) or ``actions_red`` and ``actions_blue``
(counts per action type). The entropy (log2) is over one side's counts.

:func:`side_measures` gives a tournament's coverage, QD-score and novelty
(:class:`SideMeasures`); :func:`sizes` and :func:`complexity` its size and complexity.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import attrs
import numpy as np

from ..store import RunStore
from .results import Grid, Series, Sides
from .tournament import AnalysisError, Tournament

PCA_SAMPLE = 20000


class Projection:
    """A 2-D PCA fitted on a sample of behaviours, then min-max scaling to [0, 1]."""

    def __init__(self, sample: np.ndarray, seed: int = 0):
        from sklearn.decomposition import PCA  # heavy: imported on first use

        sample = np.asarray(sample, dtype=np.float64)
        n_comp = min(2, sample.shape[1], max(1, sample.shape[0]))
        self.pca = PCA(n_components=n_comp, random_state=seed).fit(sample)
        self.explained_variance_ratio = [float(v) for v in self.pca.explained_variance_ratio_]
        self.lo: np.ndarray | None = None
        self.hi: np.ndarray | None = None

    def transform(self, x: np.ndarray) -> np.ndarray:
        """``(n, 2)`` principal coordinates (a second column of zeros for 1-D data)."""
        y = self.pca.transform(np.asarray(x, dtype=np.float64))
        if y.shape[1] == 1:
            y = np.column_stack([y, np.zeros(len(y))])
        return y

    def fit_scale(self, points: np.ndarray) -> None:
        """Take the min-max scaling from every projected point (NaN rows ignored)."""
        ok = np.isfinite(points).all(axis=1)
        self.lo = points[ok].min(axis=0) if ok.any() else np.zeros(2)
        self.hi = points[ok].max(axis=0) if ok.any() else np.ones(2)

    def scale(self, points: np.ndarray) -> np.ndarray:
        """Points min-max scaled to [0, 1] with the scaling of :meth:`fit_scale`."""
        if self.lo is None or self.hi is None:
            raise ValueError("scale() before fit_scale()")
        span = np.where(self.hi > self.lo, self.hi - self.lo, 1.0)
        return (points - self.lo) / span


def grid_cells(xy: np.ndarray, bins: int) -> np.ndarray:
    """Cell index of each point of ``xy`` ``(n, 2)`` in [0, 1]² on a ``bins x bins`` grid."""
    ij = np.clip((np.asarray(xy) * bins).astype(np.int64), 0, bins - 1)
    return ij[:, 0] * bins + ij[:, 1]


def minmax(points: list[np.ndarray]) -> list[np.ndarray]:
    """Points ``(..., 2)`` min-max scaled to [0, 1], each axis over all of ``points`` together
    (NaN rows ignored; an axis without spread maps to 0)."""
    flat = np.concatenate([np.asarray(p, dtype=np.float64).reshape(-1, 2) for p in points])
    ok = np.isfinite(flat).all(axis=1)
    lo = flat[ok].min(axis=0) if ok.any() else np.zeros(2)
    hi = flat[ok].max(axis=0) if ok.any() else np.ones(2)
    span = np.where(hi > lo, hi - lo, 1.0)
    return [(np.asarray(p, dtype=np.float64) - lo) / span for p in points]


def unit_bin_cells(xy: np.ndarray, bin_size: float) -> tuple[np.ndarray, int]:
    """Cell index of each point of ``xy`` ``(n, 2)`` in [0, 1]² on square cells of side
    ``bin_size`` (``ceil(1 / bin_size)`` per axis, 1 itself in the last), and the number of
    cells."""
    per_axis = int(np.ceil(1 / bin_size - 1e-9))
    ij = np.clip(np.floor(np.asarray(xy, dtype=np.float64) / bin_size).astype(np.int64), 0,
                 per_axis - 1)
    return ij[:, 0] * per_axis + ij[:, 1], per_axis * per_axis


def coverage_qd(cells: np.ndarray, values: np.ndarray, n_cells: int) -> tuple[float, float]:
    """Coverage and QD-score of the elites (best value per cell) among ``n_cells`` cells.

    Args:
        cells: ``(n,)`` cell of each point.
        values: ``(n,)`` score of each point, in [0, 1].
        n_cells: the grid's number of cells.
    """
    if len(cells) == 0:
        return 0.0, 0.0
    order = np.lexsort((-values, cells))
    first = np.ones(len(order), dtype=bool)
    first[1:] = cells[order][1:] != cells[order][:-1]
    elites = values[order][first]
    return float(len(elites) / n_cells), float(elites.sum() / n_cells)


def ranking_vectors(scores: np.ndarray) -> list[tuple[int, ...]]:
    """Each row's ranking of the columns (1 = the column it scores best against; ties share
    the lowest rank; invalid duels, NaN, rank last)."""

    from scipy.stats import rankdata  # heavy: imported on first use

    s = np.where(np.isfinite(scores), scores, -1.0)
    ranks = rankdata(-s, method="min", axis=1).astype(np.int64)
    return [tuple(r) for r in ranks]


def novelty(scores: np.ndarray, generations: dict[int, np.ndarray]) -> dict[int, float]:
    """Open-endedness: per generation, the share of its tasks whose ranking vector of all
    opponents was not seen among the tasks of the earlier generations of the same side.

    Args:
        scores: ``(P, O)`` this side's score against each opponent (rows: this side).
        generations: generation -> row indices of its tasks.
    """
    vectors = ranking_vectors(scores)
    seen: set[tuple[int, ...]] = set()
    out: dict[int, float] = {}
    for g in sorted(generations):
        rows = generations[g]
        mine = [vectors[i] for i in rows]
        out[g] = float(np.mean([v not in seen for v in mine])) if len(mine) else 0.0
        seen.update(mine)
    return out


def entropy(counts: Iterable[float]) -> float:
    """Shannon entropy in bits of a distribution given by non-negative counts (0 if empty)."""
    c = np.asarray(list(counts), dtype=np.float64)
    total = c.sum()
    if total <= 0:
        return 0.0
    p = c[c > 0] / total
    return float(-(p * np.log2(p)).sum())


def check_grid(bins: int, bin_size: float) -> None:
    """Refuse a coverage grid that has no cells (``bins`` below 1) or cells that are not in
    (0, 1] (``bin_size``; NaN included)."""
    if isinstance(bins, bool) or not isinstance(bins, (int, np.integer)) or bins < 1:
        raise AnalysisError(f"bins must be a whole number of at least 1, got {bins!r}")
    if not 0 < bin_size <= 1:
        raise AnalysisError(f"bin_size must be in (0, 1], got {bin_size!r}")


@attrs.frozen
class SideMeasures:
    """Coverage, QD-score and novelty of one tournament, per side and generation.

    Attributes:
        coverage: each side's coverage per generation.
        qd_score: each side's QD-score per generation.
        coverage_cumulative: each side's coverage over the duels of its generations up to
            each, on the same grid.
        qd_score_cumulative: each side's QD-score likewise.
        novelty: each side's share of new ranking vectors per generation.
    """

    coverage: Sides[Series]
    qd_score: Sides[Series]
    coverage_cumulative: Sides[Series]
    qd_score_cumulative: Sides[Series]
    novelty: Sides[Series]


def side_measures(t: Tournament, s: np.ndarray, points: Sides[np.ndarray] | None,
                  grid: Grid) -> SideMeasures:
    """Coverage, QD-score and novelty per generation for both sides of one tournament, and
    coverage and QD-score cumulative over the side's generations.

    Args:
        t: the tournament.
        s: ``(R, B)`` Red's score in each duel (NaN where invalid); Blue's is ``1 - s``.
        points: each side's ``(R, B, 2)`` points of the duels, in [0, 1] (a PCA's, a 2-D
            plane min-max normalised or within the descriptor's bounds); None: novelty only
            (coverage series empty).
        grid: the PCA grid (``bins``) or a 2-D plane's cells (``bin_size``, ``plane``).
    """
    out: dict[str, dict[str, Series]] = {
        "coverage": {}, "qd_score": {}, "coverage_cumulative": {}, "qd_score_cumulative": {},
        "novelty": {}}
    size = 1.0 if grid.bin_size is None else grid.bin_size  # a 2-D plane's cells
    for side, gens, mine in (("red", t.red_gens, s), ("blue", t.blue_gens, 1.0 - s.T)):
        out["novelty"][side] = novelty(mine, gens)
        for key in ("coverage", "qd_score", "coverage_cumulative", "qd_score_cumulative"):
            out[key][side] = {}
        if points is None:
            continue
        pts = points.red if side == "red" else points.blue.transpose(1, 0, 2)
        seen_cells, seen_values = [], []
        for g, rows in sorted(gens.items()):
            xy = pts[rows].reshape(-1, 2)
            val = mine[rows].reshape(-1)
            ok = np.isfinite(xy).all(axis=1) & np.isfinite(val)
            if grid.bins is not None:
                cells = grid_cells(xy[ok], grid.bins)
                n_cells = grid.bins * grid.bins
            else:  # min-max or within the bounds: [0, 1]² either way
                cells, n_cells = unit_bin_cells(xy[ok], size)
            out["coverage"][side][g], out["qd_score"][side][g] = coverage_qd(
                cells, val[ok], n_cells)
            seen_cells.append(cells)
            seen_values.append(val[ok])
            cum = coverage_qd(np.concatenate(seen_cells), np.concatenate(seen_values), n_cells)
            out["coverage_cumulative"][side][g], out["qd_score_cumulative"][side][g] = cum
    return SideMeasures(**{k: Sides(v["red"], v["blue"]) for k, v in out.items()})


def sizes(store: RunStore, t: Tournament) -> Sides[Series]:
    """Each side's mean solution size per generation of ``t`` (the ``size`` the domain gave
    each solution when it was stored)."""
    ids = [*map(int, t.red_ids), *map(int, t.blue_ids)]
    marks = ",".join("?" * len(ids))
    size = dict(store.conn.execute(f"SELECT id, size FROM solutions WHERE id IN ({marks})", ids))
    if len(size) < len(set(ids)):
        missing = min(set(ids) - set(size))
        raise store._damaged(f"solution {missing}, a task of the tournament, is not in the "
                             "solutions table")
    return Sides(t.per_generation("red", np.array([size[int(i)] for i in t.red_ids])),
                 t.per_generation("blue", np.array([size[int(i)] for i in t.blue_ids])))


def pair_measures(store: RunStore, t: Tournament, red_elo: np.ndarray, blue_elo: np.ndarray,
                  space: Any, evaluator: Any) -> dict[str, Series]:
    """The domain's own measures of the best pair at each generation, by name and generation.

    For an evaluator that declares ``pair_measures`` (names, e.g. ``("exploitability",)``):
    at each generation ``g`` of the tournament from the first at which both sides have
    tasks, the pair is the Red task with the highest Elo among Red's latest tasks (of its
    last generation up to ``g``) and the same for Blue (ties to the first); both are decoded
    and expressed, and ``evaluator.measure_pair(red, blue)`` gives one value per name (e.g.
    OpenSpiel's exploitability of their joint policy). Sides evolve in turns, so a pair
    changes one side at a time, as the arms race does. ``{}`` for an evaluator without any.
    """
    names = tuple(getattr(evaluator, "pair_measures", ()) or ())
    if not names:
        return {}
    out: dict[str, Series] = {name: {} for name in names}
    red_gens = sorted(g for g, idx in t.red_gens.items() if len(idx))
    blue_gens = sorted(g for g, idx in t.blue_gens.items() if len(idx))
    for g in sorted({*red_gens, *blue_gens}):
        last_red = [x for x in red_gens if x <= g]
        last_blue = [x for x in blue_gens if x <= g]
        if not last_red or not last_blue:
            continue
        rows, cols = t.red_gens[last_red[-1]], t.blue_gens[last_blue[-1]]
        r = int(t.red_ids[rows[int(np.argmax(red_elo[rows]))]])
        b = int(t.blue_ids[cols[int(np.argmax(blue_elo[cols]))]])
        genomes = store.decode_genomes(space, [r, b], what="a generation's best task")
        values = evaluator.measure_pair(space.express(genomes[r], "red"),
                                        space.express(genomes[b], "blue"))
        for name in names:
            try:
                out[name][g] = float(values[name])
            except (KeyError, TypeError, ValueError):
                raise AnalysisError(
                    f"the evaluator's measure_pair gave no number for {name!r}, one of the "
                    f"pair_measures it declares") from None
    return out


def complexity(t: Tournament) -> Sides[Series] | None:
    """Mean entropy of each side's action counts per generation (None without action counts):
    the ``atomic_counts_*`` features when the domain has them, else ``actions_*``."""
    first = next((f for f in t.features.flat if f), None)
    prefix = next((p for p in ("atomic_counts", "actions") if first and f"{p}_red" in first),
                  None)
    if prefix is None:
        return None
    out = {}
    for side, gens in (("red", t.red_gens), ("blue", t.blue_gens)):
        ent = np.full(t.valid.shape, np.nan)
        for i, j in zip(*np.nonzero(t.valid), strict=True):
            ent[i, j] = entropy(t.features[i, j].get(f"{prefix}_{side}", ()))
        ent = ent if side == "red" else ent.T
        out[side] = {g: float(np.nanmean(ent[rows])) for g, rows in sorted(gens.items())}
    return Sides(out["red"], out["blue"])
