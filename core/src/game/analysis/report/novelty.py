"""Section **Open-endedness and size**: the share of new ranking vectors per generation,
solution size, and behavioural complexity when the domain reports actions."""

from __future__ import annotations

from .context import ReportContext
from .curves import Curve, measure_figure, measure_table
from .page import Section, note

NOVELTY = Curve("new ranking vectors", lambda a: a.novelty, "{:.2f}", column="new rankings")
SIZE = Curve("solution size", lambda a: a.size, "{:.2f}", column="size")
COMPLEXITY = Curve("behavioural complexity", lambda a: a.complexity)


def novelty_section(ctx: ReportContext) -> Section:
    """The open-endedness, size (and complexity) plot and table."""
    analysis = ctx.analysis
    if analysis is None:
        return Section("novelty", "Open-endedness and size", ctx.missing())
    analyses = [r.analysis for r in ctx.analyses]
    curves = [NOVELTY, SIZE]
    if any(a is not None and a.complexity is not None for a in analyses):
        curves.append(COMPLEXITY)
    shown = measure_figure(ctx, "novelty", curves, "open-endedness and size per generation")
    if shown is None:
        return Section("novelty", "Open-endedness and size", note(
            "No open-endedness measures in the analysis."))
    text = ("Open-endedness: the share of a generation's tasks whose ranking of all opponents "
            "is new (not produced by any earlier generation of its side). Solution size is the "
            "domain's size of the tasks, averaged per generation.")
    if analysis.complexity is None:
        text += (" Behavioural complexity is not shown: the domain reports no action counts "
                 "(features <code>actions_red</code>, <code>actions_blue</code>).")
    return Section("novelty", "Open-endedness and size", (
        shown + note(text)
        + measure_table(analysis, [NOVELTY, SIZE])))
