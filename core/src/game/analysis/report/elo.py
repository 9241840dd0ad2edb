"""Section **Elo**: the mean Elo of each generation's tasks per side (intergenerational
tournament), every compared run's curves beside this one's."""

from __future__ import annotations

from .context import ReportContext
from .curves import Curve, measure_figure, measure_table
from .page import Section, note, num

CURVES = [Curve("mean Elo", lambda a: a.elo, "{:.0f}", column="Elo")]


def elo_section(ctx: ReportContext) -> Section:
    """The Elo plot and table."""
    a = ctx.analysis
    if a is None:
        return Section("elo", "Elo", ctx.missing())
    ctx.say("report: plots")
    shown = measure_figure(ctx, "elo", CURVES, "Elo per generation and side")
    if shown is None:
        return Section("elo", "Elo", note("No Elo ratings: the analysis has no generation of "
                                          "either side."))
    played = (f" ({num(a.duels, '{:,}')} duels, {num(a.invalid_duels, '{:,}')} "
              "invalid)")
    return Section("elo", "Elo", (
        shown
        + note("Mean Elo rating of each generation's tasks in the intergenerational "
               f"tournament{played}: every task of the analysed generations of one side "
               "against every task of the other's. A side that keeps improving rises; "
               "ratings are relative to this tournament, mean 1500.")
        + measure_table(a, CURVES)))
