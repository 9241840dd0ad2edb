"""Section **Archive** (2-D descriptors): the last generation of each side's elites, binned on
the descriptor, coloured by the best fitness of each bin; the bins as CSV (``archive.csv``:
one row per bin of each side's map, empty ones too, its range on the plot's x and y axes)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...model import BLUE, RED
from ..points import plane_labels, run_descriptor
from .context import ReportContext
from .page import Section, esc, figure_html, note, write_csv
from .plots import cmap, figure, save

ARCHIVE_BINS = 20


def archive_section(ctx: ReportContext) -> Section:
    """The heat map of the final elites, or why there is none."""
    return Section("archive", "Archive", _content(ctx))


def _content(ctx: ReportContext) -> str:
    store = ctx.store
    first = store.conn.execute("SELECT behaviour FROM elites LIMIT 1").fetchone()
    if first is None:
        return note("No elites stored yet.")
    dim = len(store._unblob(first[0]))
    if dim != 2:
        return note(f"The run's descriptor is {dim}-dimensional; the archive is drawn as a "
                    "heat map only for 2-D descriptors (its behaviour space is shown in "
                    "<a href=\"#pca\">Behaviour space</a>).")
    last = {}
    for row in store.generation_rows():
        if row.generation > 0 and store.elites(row.generation):
            last[row.side] = row.generation
    vecs = [store._unblob(b) for (b,) in store.conn.execute("SELECT behaviour FROM elites")]
    if len({len(v) for v in vecs}) > 1:
        raise store._damaged("elite behaviours have different lengths")
    every = np.stack(vecs).astype(np.float64)
    lo, hi = np.nanmin(every, axis=0), np.nanmax(every, axis=0)
    hi = np.where(hi > lo, hi, lo + 1.0)
    sides = [s for s in (RED, BLUE) if s in last]
    descriptor = run_descriptor(store)  # its labels name the axes
    fig = figure(4.8 * len(sides), 4.2)
    axes = np.atleast_1d(fig.subplots(1, len(sides)))
    texts = []
    rows: list[list[Any]] = []  # the CSV's
    edges = [np.linspace(lo[d], hi[d], ARCHIVE_BINS + 1) for d in (0, 1)]
    for ax, side in zip(axes, sides, strict=True):
        g = last[side]
        elites = store.elites(g)
        b = np.stack([e.behaviour for e in elites]).astype(np.float64)
        fit = np.array([e.fitness for e in elites])
        cell = np.clip(((b - lo) / (hi - lo) * ARCHIVE_BINS).astype(int), 0, ARCHIVE_BINS - 1)
        grid = np.full((ARCHIVE_BINS, ARCHIVE_BINS), np.nan)
        count = np.zeros((ARCHIVE_BINS, ARCHIVE_BINS), dtype=int)
        for (i, j), f in zip(cell, fit, strict=True):
            count[j, i] += 1
            if not f <= grid[j, i]:  # NaN (empty) or better
                grid[j, i] = f
        rows += [[side, g, i, j, edges[0][i], edges[0][i + 1], edges[1][j], edges[1][j + 1],
                  count[j, i], grid[j, i]]
                 for j in range(ARCHIVE_BINS) for i in range(ARCHIVE_BINS)]
        im = ax.imshow(np.ma.masked_invalid(grid), origin="lower", aspect="auto",
                       extent=(lo[0], hi[0], lo[1], hi[1]),
                       cmap=cmap(side))
        fig.colorbar(im, ax=ax, label="best fitness in bin")
        filled = int(np.isfinite(grid).sum())
        xlabel, ylabel = plane_labels(descriptor, side)
        ax.set(xlabel=xlabel, ylabel=ylabel,
               title=f"generation {g} ({side}): {len(elites)} elites")
        texts.append(f"generation {esc(g)} ({side}): {len(elites)} elites of "
                     f"{len({e.task for e in elites})} tasks fill {filled} of "
                     f"{ARCHIVE_BINS * ARCHIVE_BINS} bins")
    name = save(fig, ctx.written, "archive.png")
    data = write_csv(ctx.written, "archive.csv", [
        "side", "generation", "column", "row", "x_from", "x_to", "y_from", "y_to", "elites",
        "best_fitness"], rows)
    return (figure_html(name, "archive heat map", data)
            + note("The final elites of the last generation of each side (all tasks' "
                   f"archives together), binned on a {ARCHIVE_BINS}&times;{ARCHIVE_BINS} grid "
                   "over the range of every elite of the run; colour is the best fitness in "
                   "each bin, white bins are empty. G" + "; ".join(texts)[1:] + "."))
