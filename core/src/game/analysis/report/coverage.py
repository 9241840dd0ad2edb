"""Section **Coverage and QD-score**: per generation and side, and cumulative, on the
analysis grid (2-D PCA of the tournament behaviours, or the 2-D descriptor's plane)."""

from __future__ import annotations

from .context import ReportContext
from .curves import Curve, measure_figure, measure_table
from .page import Section, note, num

CURVES = [Curve("coverage", lambda a: a.coverage, "{:.3f}"),
          Curve("QD-score", lambda a: a.qd_score, "{:.3f}"),
          Curve("cumulative coverage", lambda a: a.coverage_cumulative, "{:.3f}"),
          Curve("cumulative QD-score", lambda a: a.qd_score_cumulative, "{:.3f}")]


def coverage_section(ctx: ReportContext) -> Section:
    """The coverage and QD-score plot, what grid they are counted on, and their table."""
    analysis = ctx.analysis
    if analysis is None:
        return Section("coverage", "Coverage and QD-score", ctx.missing())
    shown = measure_figure(ctx, "coverage", CURVES, "coverage and QD-score per generation")
    if shown is None:
        return Section("coverage", "Coverage and QD-score", note(
            "No coverage: the tournament has no valid duel with a behaviour."))
    grid = analysis.grid
    if grid.bins is None:
        # an analysis without a plane is older than min-max binning: it binned raw values
        plane = ("2-D descriptor's raw values, each axis's declared bounds scaled to [0, 1]"
                 if grid.raw_units else "2-D descriptor's plane, min&ndash;max normalised")
        where = (f"square cells of side {num(grid.bin_size, '{:g}')} on the {plane} "
                 "(it is 2-D, so no PCA is needed)")
    else:
        bins = num(grid.bins)
        where = (f"a {bins}&times;{bins} grid over the 2-D PCA of all tournament behaviours, "
                 "min&ndash;max scaled")
    return Section("coverage", "Coverage and QD-score", (
        shown
        + note(f"Each generation's tournament duels placed on {where}; coverage is the "
               "share of cells holding a duel of the side's "
               "generation, QD-score the sum over cells of the side's best score there "
               "(the domain's score of a duel, in [0, 1]) divided by the number of cells; "
               "cumulative: over the side's generations up to each.")
        + measure_table(analysis, CURVES)))
