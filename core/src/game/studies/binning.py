"""Measures on a 2-D behaviour plane binned on a square grid: the re-binning of archives and
the coverage / QD-score table that compare archives of different resolutions.

The paper compares GAME's and ME's Hearthbreaker archives, whose cells differ (50 tasks of 20
cells against one task of 1000), by putting both on one grid: "we recomputed their archives on
a 2D grid with a bin size of 0.1" (Fig. "Hearthbreaker quality comparison between GAME and
ME"), and Table "Illumination comparison between GAME and ME ... against the starting deck"
bins both at 0.05. Following the reference (REFERENCE "Table 2", "Elo comparison"), the plane
is **min-max normalised over the union of the sets compared** (:func:`union_bounds`,
:func:`normalise`), then cut into square cells of side ``bin_size``: ``ceil(1 / bin_size)``
per axis, ``(1 / bin_size)²`` cells in all (400 at 0.05). A point's cell on each axis is
``floor(x / bin_size)``, the rule of the analysis' own 2-D planes
(:func:`game.analysis.measures.unit_bin_cells`), with the upper edge (``x = 1``, the largest
value of the union) in the last cell, not outside the grid.

- :func:`plane_cells`: each point's cell;
- :func:`rebin_best`: the best point of each occupied cell (the re-binned archive's elites);
- :func:`grid_table`: coverage (occupied cells / cells), QD-score (the sum over occupied
  cells of the cell's best raw fitness, divided by the number of cells: Table 2's
  "cell-max x 0.0025" at 400 cells) and the best fitness (:class:`GridTable`);
- :func:`top_by_fitness`: the ``k`` fittest of some points (the tournament's top-50 picks).

Fitness is raw (the domain's own units: Hearthbreaker's life difference in [-30, 30]), as the
paper prints it; a NaN fitness (an invalid outcome) takes no part. Ties in fitness within a
cell go to the point given first.
"""

from __future__ import annotations

import attrs
import numpy as np
from numpy.typing import ArrayLike

from ..analysis.measures import unit_bin_cells


@attrs.frozen
class GridTable:
    """A set of points' illumination of a binned plane (Table 2's three rows).

    Attributes:
        coverage: occupied cells / cells, in [0, 1].
        qd_score: the sum over occupied cells of the best fitness in the cell, / cells.
        best: the largest fitness (NaN for no point).
        filled: occupied cells.
        cells: cells of the grid, ``ceil(1 / bin_size)²``.
    """

    coverage: float
    qd_score: float
    best: float
    filled: int
    cells: int

    def to_json(self) -> dict[str, float]:
        return attrs.asdict(self)


def _points(points: ArrayLike) -> np.ndarray:
    p = np.asarray(points, dtype=np.float64)
    if p.size == 0:
        return p.reshape(0, 2)
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"points must have shape (n, 2), got {p.shape}")
    return p


def _check_bin(bin_size: float) -> None:
    if not 0 < bin_size <= 1:
        raise ValueError(f"bin_size must be in (0, 1], got {bin_size!r}")


def union_bounds(*point_sets: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Each axis's minimum and maximum over every finite point of every set (the union the
    plane is normalised on): ``lo (2,)``, ``hi (2,)``; zeros and ones without any point."""
    rows = [p for p in (_points(s) for s in point_sets) if len(p)]
    flat = np.concatenate(rows) if rows else np.zeros((0, 2))
    ok = np.isfinite(flat).all(axis=1)
    if not ok.any():
        return np.zeros(2), np.ones(2)
    return flat[ok].min(axis=0), flat[ok].max(axis=0)


def normalise(points: ArrayLike, lo: ArrayLike, hi: ArrayLike) -> np.ndarray:
    """``points (n, 2)`` min-max scaled with ``lo`` and ``hi`` (``(2,)`` each): ``lo`` maps to
    0, ``hi`` to 1; an axis without spread (``hi == lo``) maps to 0."""
    p = _points(points)
    lo = np.asarray(lo, dtype=np.float64)
    hi = np.asarray(hi, dtype=np.float64)
    span = np.where(hi > lo, hi - lo, 1.0)
    return (p - lo) / span


def plane_cells(points: ArrayLike, bin_size: float, lo: ArrayLike, hi: ArrayLike
                ) -> tuple[np.ndarray, int]:
    """The cell of each point on the plane normalised with ``lo`` and ``hi``, cut into square
    cells of side ``bin_size``: ``(n,)`` int cell indices (``i * per_axis + j`` for the
    cells ``i`` of the first axis and ``j`` of the second), and the number of cells. A point
    at the upper edge falls in the last cell; one outside ``[lo, hi]`` in the nearest edge
    cell."""
    _check_bin(bin_size)
    p = normalise(points, lo, hi)
    if not len(p):
        per_axis = int(np.ceil(1 / bin_size - 1e-9))
        return np.zeros(0, dtype=np.int64), per_axis * per_axis
    return unit_bin_cells(p, bin_size)


def _best_per_cell(c: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Indices (into ``c`` and ``f``) of the best finite fitness of each occupied cell, in
    cell order; ties go to the lowest index."""
    idx = np.flatnonzero(np.isfinite(f))
    if not len(idx):
        return np.zeros(0, dtype=np.int64)
    # sorted by cell, then fitness descending, then index (lexsort: last key first)
    order = idx[np.lexsort((idx, -f[idx], c[idx]))]
    first = np.ones(len(order), dtype=bool)
    first[1:] = c[order][1:] != c[order][:-1]
    return order[first]


def rebin_best(points: ArrayLike, fitness: ArrayLike, bin_size: float, lo: ArrayLike,
               hi: ArrayLike) -> np.ndarray:
    """The re-binned archive: for each occupied cell (:func:`plane_cells`), the index of its
    point of highest fitness (ties: the first given), in cell order; points of NaN fitness
    are left out.

    Args:
        points: ``(n, 2)`` behaviours.
        fitness: ``(n,)`` their fitness.
        bin_size: the cells' side on the normalised plane (0.1 in the paper's tournament).
        lo, hi: ``(2,)`` the normalisation (:func:`union_bounds` of every set compared).

    Returns:
        ``(k,)`` int indices into ``points``, one per occupied cell.
    """
    f = np.asarray(fitness, dtype=np.float64)
    c, _ = plane_cells(points, bin_size, lo, hi)
    if len(f) != len(c):
        raise ValueError(f"{len(c)} points but {len(f)} fitness values")
    return _best_per_cell(c, f)


def grid_table(points: ArrayLike, fitness: ArrayLike, bin_size: float, lo: ArrayLike,
               hi: ArrayLike) -> GridTable:
    """Coverage, QD-score and best fitness of ``points`` on the grid (Table 2's measures).

    Args:
        points: ``(n, 2)`` behaviours.
        fitness: ``(n,)`` their raw fitness (NaN: left out).
        bin_size: the cells' side on the normalised plane (0.05 in Table 2: 400 cells).
        lo, hi: ``(2,)`` the normalisation (:func:`union_bounds` of every set compared).
    """
    f = np.asarray(fitness, dtype=np.float64)
    c, n_cells = plane_cells(points, bin_size, lo, hi)
    if len(f) != len(c):
        raise ValueError(f"{len(c)} points but {len(f)} fitness values")
    best = _best_per_cell(c, f)
    return GridTable(coverage=len(best) / n_cells,
                     qd_score=float(f[best].sum() / n_cells) if len(best) else 0.0,
                     best=float(f[best].max()) if len(best) else float("nan"),
                     filled=int(len(best)), cells=int(n_cells))


def top_by_fitness(indices: ArrayLike, fitness: ArrayLike, k: int) -> list[int]:
    """The ``k`` of ``indices`` of highest ``fitness[i]`` (NaN left out), best first; ties
    in the order given."""
    f = np.asarray(fitness, dtype=np.float64)
    ok = [int(i) for i in np.asarray(indices, dtype=np.int64).ravel() if np.isfinite(f[i])]
    return sorted(ok, key=lambda i: -f[i])[:max(0, int(k))]
