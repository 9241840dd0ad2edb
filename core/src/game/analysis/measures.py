"""The paper's measures over a tournament: coverage and QD-score on a grid of behaviours,
open-endedness (new ranking vectors), behavioural complexity (action entropy).

Coverage and QD-score (paper, "Visual Diversity"): behaviours are projected on the two first
principal components of one PCA fitted over every behaviour being compared (a seeded sample
of at most ``PCA_SAMPLE`` of them when there are more), min-max scaled to [0, 1], and binned on a
``bins x bins`` grid (100 x 100 in the paper). A 2-D descriptor needs no PCA: its plane is
min-max normalised to [0, 1] (each axis over every point being compared, as the reference does)
and binned with square cells of side ``bin_size`` (:func:`unit_bin_cells`; the reference's
Hearthbreaker table uses 0.05, its Elo grid 0.1); ``raw_units`` keeps the raw values instead
(:func:`bin_cells`, values taken in [0, 1]). A side's elites in a generation are, per cell, the
best score among the duels its tasks played; coverage is the share of occupied cells, QD-score
the sum of the elites' scores divided by the number of cells (the mean over all cells, empty
ones counting 0). Both are also given cumulatively, as the reference plots them: over the duels
of the side's generations up to and including each one, on the same grid. Scores, not raw
fitness, are used so that the QD-score is non-negative and comparable across domains.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
from scipy.stats import rankdata
from sklearn.decomposition import PCA

PCA_SAMPLE = 20000


class Projection:
    """A 2-D PCA fitted on a sample of behaviours, then min-max scaling to [0, 1]."""

    def __init__(self, sample: np.ndarray, seed: int = 0):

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


def bin_cells(xy: np.ndarray, bin_size: float) -> np.ndarray:
    """Cell keys of raw 2-D points on a grid of square cells of side ``bin_size``."""
    ij = np.floor(np.asarray(xy, dtype=np.float64) / bin_size).astype(np.int64)
    return ij[:, 0] * 1_000_003 + ij[:, 1]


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
