"""Section **Elo**: the mean Elo of each generation's tasks per side (intergenerational
tournament), every compared run's curves beside this one's."""

from __future__ import annotations

from .context import ReportContext
from .page import Section, img, note, num
from .plots import Curve, measure_plot, measure_table

CURVES = [Curve("mean Elo", lambda a: a.elo, "{:.0f}", column="Elo")]


def elo_section(ctx: ReportContext) -> Section:
    """The Elo plot and table."""
    a = ctx.analysis
    if a is None:
        return Section("elo", "Elo", ctx.missing())
    ctx.say("report: plots")
    name = measure_plot(ctx.written, "elo.png", [r.analysis for r in ctx.analyses], ctx.names,
                        CURVES)
    if name is None:
        return Section("elo", "Elo", note("No Elo ratings: the analysis has no generation of "
                                          "either side."))
    played = (f" ({num(a.duels, '{:,}')} duels, {num(a.invalid_duels, '{:,}')} "
              "invalid)")
    return Section("elo", "Elo", (
        img(name, "Elo per generation and side")
        + note("Mean Elo rating of each generation's tasks in the intergenerational "
               f"tournament{played}: every task of the analysed generations of one side "
               "against every task of the other's. A side that keeps improving rises; "
               "ratings are relative to this tournament, mean 1500.")
        + measure_table(a, CURVES)))
