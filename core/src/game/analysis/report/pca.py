"""Section **Behaviour space**: the tournament's 2-D points (as the analysis stored them)
coloured by each side's fitness; the points as CSV (``pca.csv``: one row per duel, in the
plot's units; a per-side descriptor's two sides each have their own points)."""

from __future__ import annotations

import numpy as np

from ...model import BLUE, RED
from ..points import (
    by_side,
    plane_bounds,
    plane_labels,
    run_descriptor,
    side_parts,
    tournament_points,
)
from ..results import Analysis
from ..tournament import AnalysisError
from .context import ReportContext
from .page import Section, esc, figure_html, note, write_csv
from .plots import cmap, figure, save

#: a scatter of more points is drawn as an image inside the SVG (its axes stay vector), so
#: that a paper-scale tournament (a million duels) gives an SVG of a few megabytes
RASTER_POINTS = 20_000


def pca_section(ctx: ReportContext) -> Section:
    """Both sides' scatter of the duels on the analysis' plane."""
    if ctx.analysis is None:
        return Section("pca", "Behaviour space", ctx.missing())
    return Section("pca", "Behaviour space", _content(ctx, ctx.analysis))


def _content(ctx: ReportContext, analysis: Analysis) -> str:
    try:
        # one point per duel, or each side's own (a per-side descriptor)
        side_points = {side: tournament_points(ctx.store, side) for side in (RED, BLUE)}
    except AnalysisError as exc:
        return note(f"No points: {esc(exc)}.")
    xy = side_points[RED].xy
    if not len(xy):
        return note("No valid duel with a behaviour in the tournament.")
    pca = analysis.pca
    # each side's axis names, and (a plane within the descriptor's bounds) the bounds its
    # points are drawn back in
    labels: dict[str, tuple[str, str]] = {}
    bounds: dict[str, np.ndarray] = {}
    if pca is not None:
        ratio = [*pca.ratio, np.nan, np.nan]
        names = [f"PC{i + 1} ({100 * ratio[i]:.0f}% of variance)" for i in range(2)]
        labels = {RED: (names[0], names[1]), BLUE: (names[0], names[1])}
        what = ("the 2-D PCA of the behaviours of every duel of the intergenerational "
                f"tournament (the two components explain {100 * ratio[0]:.0f}% and "
                f"{100 * ratio[1]:.0f}% of the variance), min&ndash;max scaled to [0, 1]")
    else:
        descriptor = run_descriptor(ctx.store)
        labels = {side: plane_labels(descriptor, side) for side in (RED, BLUE)}
        if analysis.grid.plane == "raw" and descriptor is not None:
            try:
                parts = by_side(side_parts(descriptor))
                bounds = {side: plane_bounds(descriptor, parts.of(side)) for side in (RED, BLUE)}
            except AnalysisError:  # the descriptor no longer declares bounds: as stored
                bounds = {}
        if analysis.grid.plane == "raw":
            what = ("the 2-D descriptor within its declared bounds"
                    + ("" if bounds else ", scaled to [0, 1],"))
        elif analysis.grid.raw_units:  # an analysis older than min-max planes: raw values
            what = "the raw 2-D descriptor"
        else:
            what = "the 2-D descriptor, min&ndash;max normalised to [0, 1],"
        what += " of every duel of the intergenerational tournament"
    per_side = analysis.per_side
    if per_side:
        what += (", each side on its own half of the behaviour (a per-side descriptor"
                 + ("; one PCA per side, the shares of variance are Red's)" if pca else ")"))
    fig = figure(10.0, 4.4)
    axes = fig.subplots(1, 2, sharex=not per_side, sharey=not per_side)
    size = float(np.clip(4000 / len(xy), 1.0, 25.0))
    rows = []
    for ax, side in zip(axes, (RED, BLUE), strict=True):
        points = side_points[side]
        xy = points.xy
        if side in bounds:  # drawn in the descriptor's own units
            lo, hi = bounds[side][:, 0], bounds[side][:, 1]
            xy = lo + xy * (hi - lo)
        fitness = points.fitness(side)
        if per_side or side == RED:  # one point per duel, or each side's own
            rows += [[side if per_side else "both", int(r), int(b), x, y, fr, fb]
                     for r, b, (x, y), fr, fb in zip(points.red_id, points.blue_id, xy,
                                                     points.fitness_red, points.fitness_blue,
                                                     strict=True)]
        order = np.argsort(fitness, kind="stable")  # best on top
        sc = ax.scatter(xy[order, 0], xy[order, 1], c=fitness[order], s=size, cmap=cmap(side),
                        edgecolors="none", alpha=0.85, rasterized=len(xy) > RASTER_POINTS)
        fig.colorbar(sc, ax=ax, label=f"{side.capitalize()}'s fitness")
        ax.set(xlabel=labels[side][0], ylabel=labels[side][1],
               title=f"coloured by {side.capitalize()}'s fitness")
        ax.set_aspect("equal" if pca else "auto")
    name = save(fig, ctx.written, "pca.png")
    data = write_csv(ctx.written, "pca.csv", ["points", "red_id", "blue_id", "x", "y",
                                              "fitness_red", "fitness_blue"], rows)
    return (figure_html(name, "tournament behaviours, coloured by fitness", data)
            + note(f"{len(xy):,} duels on {what}. Dense regions are behaviours many duels "
                   "share; colour shows where each side does well."))
