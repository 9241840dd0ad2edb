"""Section **Comparison** (with ``--compare``): each run's own analysis side by side, and the
round-robin of their best solutions (:func:`game.analysis.compare.compare`): its Elo per run
(a box plot, its values as ``compare-elo.csv``) and the Mann-Whitney U tests between variants
with the paper's significance stars on the Bonferroni-corrected p
(:func:`game.studies.stats.stars`). The other runs' curves are in the measure sections' plots,
beside this one's (or their variants' bands)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...model import BLUE, RED
from ...studies.stats import stars
from ..compare import compare
from ..results import Analysis, Comparison
from ..tournament import AnalysisError
from .context import ReportContext
from .curves import Curve
from .page import Section, esc, figure_html, note, num, write_csv
from .plots import figure, save

#: the legend of the stars, as the paper's captions write it
STARS = ("Significance for Mann&ndash;Whitney U test (on the Bonferroni-corrected p): "
         "* = p &lt; 0.05, ** = p &lt; 0.01, *** = p &lt; 0.001, and ns = not significant.")

#: the final values of each run's own analysis in the table: (curve, format)
FINAL = (Curve("Elo", lambda a: a.elo), Curve("coverage", lambda a: a.coverage),
         Curve("QD-score", lambda a: a.qd_score))
FORMATS = ("{:.0f}", "{:.3f}", "{:.3f}")


def compare_section(ctx: ReportContext) -> Section | None:
    """The comparison with the other runs; None without ``--compare``."""
    if not ctx.compared:
        return None
    ctx.say("report: comparing runs (round-robin of their best solutions)")
    own = _own_analyses(ctx)
    try:
        result = compare(list(ctx.runs), list(ctx.names), **ctx.play)
    except AnalysisError as exc:
        return Section("compare", "Comparison",
                       own + note(f"No round-robin between the runs: {esc(exc)}."))
    return Section("compare", "Comparison", _round_robin(ctx, result) + own)


def _last(analysis: Analysis | None, curve: Curve, side: str) -> float | None:
    gens, values = curve.series(analysis, side)
    return values[-1] if gens else None


def _own_analyses(ctx: ReportContext) -> str:
    """Each run's own analysis: its last generation's Elo, coverage and QD-score."""
    base = ctx.store.meta("config")
    head = ("<tr><th>run</th><th>settings that differ from this run</th><th>generations</th>"
            "<th>final Elo red / blue</th><th>final coverage red / blue</th>"
            "<th>final QD-score red / blue</th></tr>")
    body = []
    for store, loaded, name in zip(ctx.runs, ctx.analyses, ctx.names, strict=True):
        analysis = loaded.analysis
        diff = "(this run)" if store is ctx.store else config_diff(base, store.meta("config"))
        cells = [" / ".join(num(_last(analysis, curve, s), fmt) for s in (RED, BLUE))
                 for curve, fmt in zip(FINAL, FORMATS, strict=True)]
        n = 0 if analysis is None else max(
            [0, *analysis.generations.red, *analysis.generations.blue])
        body.append(f"<tr><td>{esc(name)}</td><td>{esc(diff or 'none')}</td>"
                    f"<td>{n}</td><td>{cells[0]}</td><td>{cells[1]}</td><td>{cells[2]}</td></tr>")
    where = ("The curves of every variant are in the plots above (the median of its runs, "
             "shaded between their min and max)" if ctx.replicated else
             "The curves of every run are in the plots above, this run first (thicker line)")
    return ("<h3>Each run's own analysis</h3><table>" + head + "".join(body) + "</table>"
            + note(f"{where}. These numbers come from each run's own analysis: its Elo is "
                   "relative to its own tournament and its PCA is its own, so compare trends "
                   "here and the round-robin below for quality."))


def _round_robin(ctx: ReportContext, result: Comparison) -> str:
    """The round-robin's Elo per run (a box plot), its table and the tests between variants."""
    names = list(ctx.names)
    elo = result.elo
    fig = figure(max(5.0, 1.3 * len(names) + 2.0), 3.6)
    ax = fig.subplots()
    ax.boxplot([elo[n] for n in names], showfliers=False)
    rng = np.random.default_rng(0)
    for i, n in enumerate(names, start=1):
        ax.scatter(i + rng.uniform(-0.12, 0.12, len(elo[n])), elo[n], s=10, color=f"C{i - 1}",
                   zorder=3)
    ax.set_xticks(range(1, len(names) + 1), names, rotation=15)
    ax.set(ylabel="Elo in the round-robin", title=f"best {result.top} of each side per run")
    ax.grid(alpha=0.3, axis="y")
    name = save(fig, ctx.written, "compare-elo.png")
    one_variant = len(result.variants) == 1
    variant = {run: v.label for v in result.variants for run in v.runs}
    data = write_csv(ctx.written, "compare-elo.csv", ["run", "variant", "pick", "elo"],
                     [[n, variant.get(n), k, v] for n in names
                      for k, v in enumerate(elo[n], start=1)])
    rows = "".join(
        f"<tr><td>{esc(r.run)}</td>"
        f"<td>{'one variant' if one_variant else esc(r.variant)}</td>"
        f"<td>{r.elo_mean:.0f}</td><td>{r.elo_median:.0f}</td>"
        f"<td>{r.coverage.red:.3f} / {r.coverage.blue:.3f}</td>"
        f"<td>{r.qd_score.red:.3f} / {r.qd_score.blue:.3f}</td></tr>"
        for r in result.table)
    table = ("<table><tr><th>run</th><th>variant</th><th>Elo mean</th><th>Elo median</th>"
             "<th>coverage red / blue</th><th>QD-score red / blue</th></tr>" + rows + "</table>")
    tests = "".join(
        f"<tr><td>{esc(t.a)}</td><td>{esc(t.b)}</td><td>{t.u:.1f}</td>"
        f"<td>{t.p:.3g}</td><td>{t.p_bonferroni:.3g}</td>"
        f"<td>{esc(stars(t.p_bonferroni))}</td></tr>"
        for t in result.mann_whitney)
    tests = ("<table><tr><th>variant</th><th>against</th><th>U</th><th>p</th>"
             "<th>p (Bonferroni)</th><th>significance</th></tr>" + tests + "</table>"
             + note(STARS)) if tests else note(
        "All runs are one variant (they differ only in their seeds): no test between variants.")
    ratio = result.pca.ratio if result.pca is not None else ()
    pca = ", ".join(f"{100 * v:.0f}%" for v in ratio)
    return ("<h3>Round-robin of the best solutions</h3>"
            + figure_html(name, "round-robin Elo per run", data)
            + note(f"The {result.top} best solutions of each side of each run (by Elo in "
                   "their own run) in one round-robin, as the paper's quality measure; Elo over "
                   "that round-robin. Coverage and QD-score below are averaged over "
                   "generations on one PCA fitted over every run's tournament (explained "
                   f"variance {pca}), so they are comparable between runs.")
            + table + "<h3>Mann&ndash;Whitney U between variants</h3>" + tests)


def config_diff(base: dict[str, Any], other: dict[str, Any]) -> str:
    """The settings of ``other`` that differ from ``base``'s (nested keys dotted), as
    ``key=value`` pairs."""
    def flat(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
        out = {}
        for k, v in d.items():
            if isinstance(v, dict):
                out.update(flat(v, f"{prefix}{k}."))
            else:
                out[f"{prefix}{k}"] = v
        return out

    a, b = flat(base), flat(other)
    return ", ".join(f"{k}={b.get(k)!r}" for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k))
