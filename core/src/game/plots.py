"""Notebook plots of a run (the ``report`` extra: matplotlib, imported when a plot is drawn).

:func:`plot_archive` draws one generation's archive as a heat map on a matplotlib ``Axes``
(a new figure through ``pyplot`` when none is given, so that a notebook shows it).
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np

from .analysis.points import tournament_points
from .errors import AnalysisError, GameError
from .store import RunStore

__all__ = ["ARCHIVE_BINS", "ArchiveGrid", "archive_grid", "plot_archive"]

#: bins per axis of the heat map (the report's archive section bins alike)
ARCHIVE_BINS = 20

EXTRA_HINT = "install the report extra: pip install 'game-core[report]'"


@attrs.frozen
class ArchiveGrid:
    """A generation's archive binned for a heat map.

    Attributes:
        generation: the generation drawn.
        side: the side that evolved it.
        fitness: ``(bins, bins)`` float64, the best fitness in each bin (row: the y bin,
            column: the x bin), NaN where empty.
        extent: ``(x_min, x_max, y_min, y_max)`` of the binned plane.
        plane: what the axes are: ``"descriptor"`` (a 2-D descriptor's elites),
            ``"tournament"`` (the analysis' plane of the tournament duels of the
            generation's tasks) or ``"pca"`` (a 2-D PCA of the generation's elites, for a
            run not analysed).
        points: how many points were binned.
    """

    generation: int
    side: str
    fitness: np.ndarray
    extent: tuple[float, float, float, float]
    plane: str
    points: int


def archive_grid(store: RunStore, generation: int | None = None,
                 bins: int = ARCHIVE_BINS) -> ArchiveGrid:
    """Bin a generation's archive, as :func:`plot_archive` draws it.

    A 2-D descriptor's elites are binned on their behaviour, over the range of the
    generation's elites. For another dimension, the analysis' stored points are used when
    the run has been analysed (``game analyze``, or :func:`game.analyze` on this store): the
    tournament duels of the generation's tasks, on the analysis' plane ([0, 1]², a PCA for
    more than 2 dimensions), coloured by the generation's side's fitness; else the
    generation's elites on a 2-D PCA of their behaviours.

    Args:
        store: the run.
        generation: the generation (default: the last one with elites).
        bins: bins per axis.

    Raises:
        AnalysisError: the generation is not in the run or has no elites (one line).
    """
    sides = {r.generation: r.side for r in store.generation_rows()}
    elites = []
    for g in ([generation] if generation is not None else sorted(sides, reverse=True)):
        elites = store.elites(g) if g in sides else []
        if elites:
            generation = g
            break
    if not elites:
        with_elites = [g for g in sides if store.elites(g)]
        raise AnalysisError(
            f"{store.path.parent} has no elites yet" if generation is None else
             f"generation {generation} has no elites; generations with elites: "
             + (", ".join(map(str, with_elites)) or "none"))
    assert generation is not None
    side = sides[generation]
    behaviours = np.stack([e.behaviour for e in elites]).astype(np.float64)
    fitness = np.array([e.fitness for e in elites], dtype=np.float64)
    if behaviours.shape[1] == 2:
        xy, plane = behaviours, "descriptor"
    else:
        try:
            points = tournament_points(store, side)
        except AnalysisError:
            points = None
        mine = (None if points is None else
                np.isin(points.red_id if side == "red" else points.blue_id,
                        store.tasks(generation)))
        if mine is not None and mine.any():
            assert points is not None
            xy, fitness, plane = points.xy[mine], points.fitness(side)[mine], "tournament"
        else:
            xy, plane = _pca2(behaviours), "pca"
    lo, hi = xy.min(axis=0), xy.max(axis=0)
    if plane == "tournament":
        lo, hi = np.minimum(lo, 0.0), np.maximum(hi, 1.0)
    hi = np.where(hi > lo, hi, lo + 1.0)
    cell = np.clip(((xy - lo) / (hi - lo) * bins).astype(int), 0, bins - 1)
    grid = np.full((bins, bins), np.nan)
    for (i, j), f in zip(cell, fitness, strict=True):
        if not f <= grid[j, i]:  # NaN (empty) or better
            grid[j, i] = f
    extent = (float(lo[0]), float(hi[0]), float(lo[1]), float(hi[1]))
    return ArchiveGrid(generation, side, grid, extent, plane, len(xy))


def _pca2(x: np.ndarray) -> np.ndarray:
    """``(N, D)`` -> ``(N, 2)``: the projection on the two first principal components
    (zeros where the data has fewer than two)."""
    centred = x - x.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    out = np.zeros((len(x), 2))
    k = min(2, vt.shape[0])
    out[:, :k] = centred @ vt[:k].T
    return out


def plot_archive(store: RunStore, generation: int | None = None, ax: Any = None) -> Any:
    """Draw a generation's archive as a heat map of the best fitness per bin
    (:func:`archive_grid`: a 2-D descriptor's elites, or for another dimension the
    analysis' tournament plane, or a PCA of the elites when the run is not analysed).

    Args:
        store: the run.
        generation: the generation (default: the last one with elites).
        ax: a matplotlib ``Axes`` to draw on (default: a new figure's, via ``pyplot``).

    Returns:
        The ``Axes``: its one image (``ax.images[0]``) holds the ``(bins, bins)`` grid, a
        colour bar beside it.

    Raises:
        GameError: matplotlib is not installed (one line naming the extra).
        AnalysisError: the generation has no elites.
    """
    try:
        from matplotlib import colormaps
    except ImportError:
        raise GameError(f"plot_archive needs matplotlib; {EXTRA_HINT}") from None
    grid = archive_grid(store, generation)
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(5.0, 4.2), layout="constrained")
    image = ax.imshow(np.ma.masked_invalid(grid.fitness), origin="lower", aspect="auto",
                      extent=grid.extent,
                      cmap=colormaps["Reds" if grid.side == "red" else "Blues"])
    labels = {"descriptor": ("descriptor 1", "descriptor 2"),
              "tournament": ("tournament plane 1", "tournament plane 2"),
              "pca": ("elites' PC1", "elites' PC2")}[grid.plane]
    what = "duels" if grid.plane == "tournament" else "elites"
    ax.set(xlabel=labels[0], ylabel=labels[1],
           title=f"generation {grid.generation} ({grid.side}): {grid.points} {what}")
    ax.figure.colorbar(image, ax=ax, label=f"best {grid.side} fitness in bin")
    return ax
