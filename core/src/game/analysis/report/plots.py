"""The report's plots: matplotlib's Agg renderer through ``Figure`` objects, never pyplot, so
that building a report changes no global matplotlib state; and the per-generation curves and
tables the measure sections share."""

from __future__ import annotations

from collections.abc import Callable, Sequence

import attrs
import numpy as np

from ...model import BLUE, RED
from ..results import Analysis, Series, Sides
from .page import Written, esc, num

SIDE_COLOURS = {RED: "#c62828", BLUE: "#1f4fb4"}


def figure(width: float, height: float):
    """A matplotlib figure of ``width`` x ``height`` inches at 100 dpi."""
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=100, layout="constrained")


def save(fig, written: Written, name: str) -> str:
    """Save ``fig`` as ``name`` in the report's folder (noted for the manifest); ``name``."""
    fig.savefig(written.folder / written.add(name), dpi=100)
    return name


def cmap(side: str):
    """The side's sequential colour map without its near-white end, so that the lowest values
    still show on a white background."""
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap

    base = colormaps["Reds" if side == RED else "Blues"]
    return ListedColormap(base(np.linspace(0.25, 1.0, 256)))


@attrs.frozen
class Curve:
    """A per-generation measure of an analysis, plotted and tabled by side.

    Attributes:
        label: its name on the plot and in the table's head.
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


def measure_plot(written: Written, name: str, analyses: Sequence[Analysis | None],
                 names: Sequence[str], curves: list[Curve]) -> str | None:
    """Plot per-generation ``curves``: one panel per measure with both sides for one run; one
    row per measure and a column per side when comparing. None when no analysis has any."""
    curves = [c for c in curves if any(c.series(a, s)[0] for a in analyses for s in (RED, BLUE))]
    if not curves:
        return None
    if len(analyses) == 1:
        fig = figure(4.2 * len(curves), 3.2)
        axes = np.atleast_1d(fig.subplots(1, len(curves)))
        for ax, curve in zip(axes, curves, strict=True):
            for side in (RED, BLUE):
                gens, values = curve.series(analyses[0], side)
                if gens:
                    ax.plot(gens, values, "o-", color=SIDE_COLOURS[side], label=side.capitalize())
            ax.set(xlabel="generation", ylabel=curve.label, title=curve.label)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
    else:
        fig = figure(9.0, 3.0 * len(curves))
        axes = np.atleast_2d(fig.subplots(len(curves), 2, squeeze=False))
        for row, curve in enumerate(curves):
            for col, side in enumerate((RED, BLUE)):
                ax = axes[row, col]
                for i, (analysis, run) in enumerate(zip(analyses, names, strict=True)):
                    gens, values = curve.series(analysis, side)
                    if gens:
                        ax.plot(gens, values, "o-", color=f"C{i}", label=run,
                                linewidth=2.2 if i == 0 else 1.4)
                ax.set(xlabel="generation", ylabel=curve.label,
                       title=f"{curve.label}: {side.capitalize()}")
                ax.grid(alpha=0.3)
                ax.legend(fontsize=7)
    for ax in fig.axes:
        ax.xaxis.get_major_locator().set_params(integer=True)
    return save(fig, written, name)


def measure_table(analysis: Analysis, curves: list[Curve]) -> str:
    """An HTML table: one row per (side, generation), one column per measure."""
    rows = []
    for side in (RED, BLUE):
        series = [dict(zip(*c.series(analysis, side), strict=True)) for c in curves]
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
