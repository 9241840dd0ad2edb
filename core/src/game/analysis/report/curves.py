"""The per-generation curves the measure sections share (Elo, coverage and QD-score,
open-endedness and size): their plot, their numbers as CSV and their table.

One run: a panel per measure with both sides. With ``--compare``: a row per measure and a
column per side, with a line per run; or, when a variant (runs whose settings differ only in
the seed) has more than one run, per variant the median over its runs and the shaded band
between their min and max, as the paper draws replications ("the solid line is the median,
and the shaded area the min and max", :func:`game.studies.stats.band`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import attrs

from ...model import BLUE, RED
from ...studies.stats import band
from ..results import Analysis, Series, Sides
from .context import ReportContext, Variant
from .page import Written, esc, figure_html, note, num, write_csv
from .plots import SIDE_COLOURS, figure, save


@attrs.frozen
class Curve:
    """A per-generation measure of an analysis, plotted and tabled by side.

    Attributes:
        label: its name on the plot, in the CSV's head and the table's.
        read: the measure of an analysis (e.g. ``lambda a: a.coverage``); None: it has none.
        fmt: its format in the table (a :meth:`str.format` template).
        column: its heading in the table, when not ``label``.
    """

    label: str
    read: Callable[[Analysis], Sides[Series] | None]
    fmt: str = "{}"
    column: str | None = None

    def series(self, analysis: Analysis | None, side: str) -> tuple[list[int], list[float]]:
        """The measure of ``side`` in ``analysis`` as sorted (generations, values); empty
        when the analysis (or the measure) is missing."""
        measure = None if analysis is None else self.read(analysis)
        if measure is None:
            return [], []
        values = measure.of(side)
        gens = sorted(values)
        return gens, [float(values[g]) for g in gens]

    def values(self, analysis: Analysis | None, side: str) -> dict[int, float]:
        """:meth:`series` as ``{generation: value}``."""
        return dict(zip(*self.series(analysis, side), strict=True))


def shown(analyses: Sequence[Analysis | None], curves: Sequence[Curve]) -> list[Curve]:
    """The curves some analysis has values of."""
    return [c for c in curves if any(c.series(a, s)[0] for a in analyses for s in (RED, BLUE))]


def replicated(variants: Sequence[Variant]) -> bool:
    """True when some variant has more than one run (its runs are drawn as a band)."""
    return any(len(v.members) > 1 for v in variants)


def measure_plot(written: Written, name: str, analyses: Sequence[Analysis | None],
                 names: Sequence[str], curves: list[Curve],
                 variants: Sequence[Variant] = ()) -> str | None:
    """Plot per-generation ``curves`` as ``name`` (and its SVG): one panel per measure with
    both sides for one run; one row per measure and a column per side when comparing, with a
    line per run, or per variant the median and min-max band over its runs when one of
    ``variants`` has more than one run. None when no analysis has any."""
    curves = shown(analyses, curves)
    if not curves:
        return None
    if len(analyses) == 1:
        fig = figure(4.2 * len(curves), 3.2)
        axes = fig.subplots(1, len(curves), squeeze=False)[0]
        for ax, curve in zip(axes, curves, strict=True):
            for side in (RED, BLUE):
                gens, values = curve.series(analyses[0], side)
                if gens:
                    ax.plot(gens, values, "o-", color=SIDE_COLOURS[side], label=side.capitalize())
            ax.set(xlabel="generation", ylabel=curve.label, title=curve.label)
    else:
        fig = figure(9.0, 3.0 * len(curves))
        axes = fig.subplots(len(curves), 2, squeeze=False)
        bands = replicated(variants)
        for row, curve in enumerate(curves):
            for col, side in enumerate((RED, BLUE)):
                ax = axes[row, col]
                if bands:
                    for k, variant in enumerate(variants):
                        b = band([curve.values(analyses[m], side) for m in variant.members])
                        if len(b.generations) == 1:  # a band of one generation: a bar
                            shift = 0.04 * (k - (len(variants) - 1) / 2)  # side by side
                            ax.vlines([b.generations[0] + shift], b.low, b.high,
                                      color=f"C{k}", alpha=0.4, linewidth=5)
                        elif b.generations:
                            ax.fill_between(b.generations, b.low, b.high, color=f"C{k}",
                                            alpha=0.2, linewidth=0)
                        if b.generations:
                            ax.plot(b.generations, b.median, "o-", color=f"C{k}", markersize=3,
                                    label=f"{variant.label} (n={len(variant.members)})")
                else:
                    for i, (analysis, run) in enumerate(zip(analyses, names, strict=True)):
                        gens, values = curve.series(analysis, side)
                        if gens:
                            ax.plot(gens, values, "o-", color=f"C{i}", label=run,
                                    linewidth=2.2 if i == 0 else 1.4)
                ax.set(xlabel="generation", ylabel=curve.label,
                       title=f"{curve.label}: {side.capitalize()}")
    for ax in fig.axes:
        ax.grid(alpha=0.3)
        if ax.get_lines():
            ax.legend(fontsize=8 if len(analyses) == 1 else 7)
        ax.xaxis.get_major_locator().set_params(integer=True)
        ticks = {x for line in ax.get_lines() for x in line.get_xdata()}  # type: ignore[union-attr]
        if len(ticks) == 1:  # one generation: its tick alone, not fractions around it
            ax.set_xticks(sorted(ticks))
    return save(fig, written, name)


def measure_csv(written: Written, name: str, analyses: Sequence[Analysis | None],
                names: Sequence[str], curves: Sequence[Curve],
                variants: Sequence[Variant] = ()) -> str:
    """Write the curves' numbers as ``name``: one row per run, side and generation, a column
    per measure (and the run's variant when ``variants`` are given)."""
    label = {m: v.label for v in variants for m in v.members}
    head = ["run", *(["variant"] if variants else []), "side", "generation",
            *(c.label for c in curves)]
    rows = []
    for k, (analysis, run) in enumerate(zip(analyses, names, strict=True)):
        for side in (RED, BLUE):
            values = [c.values(analysis, side) for c in curves]
            for g in sorted({g for v in values for g in v}):
                rows.append([run, *([label.get(k)] if variants else []), side, g,
                             *(v.get(g) for v in values)])
    return write_csv(written, name, head, rows)


def band_csv(written: Written, name: str, analyses: Sequence[Analysis | None],
             curves: Sequence[Curve], variants: Sequence[Variant]) -> str:
    """Write the variants' bands as ``name``: per variant, side, generation and measure the
    median, min and max over its runs and how many runs have the generation."""
    head = ["variant", "side", "generation", "measure", "median", "min", "max", "runs"]
    rows = []
    for variant in variants:
        for side in (RED, BLUE):
            for curve in curves:
                b = band([curve.values(analyses[m], side) for m in variant.members])
                for i, g in enumerate(b.generations):
                    rows.append([variant.label, side, g, curve.label, b.median[i], b.low[i],
                                 b.high[i], b.n[i]])
    return write_csv(written, name, head, rows)


def measure_figure(ctx: ReportContext, stem: str, curves: list[Curve], alt: str) -> str | None:
    """The plot of ``curves`` for every run of the report (:func:`measure_plot`), saved as
    ``stem.png`` and ``stem.svg``, its numbers as ``stem.csv`` (and, drawn as bands,
    ``stem-variants.csv``): the HTML that shows it and links its files; None when no analysis
    has any of the curves."""
    analyses = [r.analysis for r in ctx.analyses]
    variants = ctx.variants if len(analyses) > 1 else ()
    name = measure_plot(ctx.written, f"{stem}.png", analyses, ctx.names, curves, variants)
    if name is None:
        return None
    curves = shown(analyses, curves)
    data = [measure_csv(ctx.written, f"{stem}.csv", analyses, ctx.names, curves, variants)]
    text = ""
    if replicated(variants):
        data.append(band_csv(ctx.written, f"{stem}-variants.csv", analyses, curves, variants))
        text = note("Runs whose settings differ only in their seed form a variant: the line is "
                    "the median of its runs at each generation, and the shaded area the min "
                    "and max (n: its runs).")
    return figure_html(name, alt, *data) + text


def measure_table(analysis: Analysis, curves: list[Curve]) -> str:
    """An HTML table: one row per (side, generation), one column per measure."""
    rows = []
    for side in (RED, BLUE):
        series = [c.values(analysis, side) for c in curves]
        gens = sorted({g for values in series for g in values})
        for g in gens:
            cells = [f"<td>{num(values.get(g), c.fmt)}</td>"
                     for values, c in zip(series, curves, strict=True)]
            row = f'<tr><td>{esc(g)}</td><td class="{side}">{side}</td>{"".join(cells)}</tr>'
            rows.append((g, row))
    if not rows:
        return ""
    head = "".join(f"<th>{esc(c.column or c.label)}</th>" for c in curves)
    body = "".join(r for _, r in sorted(rows, key=lambda x: x[0]))
    return (f'<details><summary>numbers</summary><table><tr><th>generation</th><th>side</th>'
            f"{head}</tr>{body}</table></details>")
