"""Section **Domain measures**: the domain's own measures of each generation's best pair
(``Evaluator.pair_measures``, e.g. OpenSpiel's exploitability of the joint policy of the best
Red and the best Blue task), one line per measure and run; absent for domains without any."""

from __future__ import annotations

from .context import ReportContext
from .page import Section, esc, figure_html, note, num, write_csv
from .plots import figure, save


def pairs_section(ctx: ReportContext) -> Section | None:
    """The plot and table of the pair measures; None when no analysis has any."""
    analyses = [(name, r.analysis) for name, r in zip(ctx.names, ctx.analyses, strict=True)
                if r.analysis is not None and r.analysis.pair_measures]
    if not analyses:
        return None
    measures = sorted({m for _, a in analyses for m in a.pair_measures})
    fig = figure(4.2 * len(measures), 3.2)
    axes = fig.subplots(1, len(measures), squeeze=False)[0]
    rows = []
    for ax, measure in zip(axes, measures, strict=True):
        for i, (run, analysis) in enumerate(analyses):
            series = analysis.pair_measures.get(measure, {})
            gens = sorted(series)
            if gens:
                ax.plot(gens, [series[g] for g in gens], "o-", color=f"C{i}", label=run)
            rows += [[run, measure, g, series[g]] for g in gens]
        ax.set(xlabel="generation", ylabel=measure, title=measure)
        ax.grid(alpha=0.3)
        ax.xaxis.get_major_locator().set_params(integer=True)
        if len(analyses) > 1:
            ax.legend(fontsize=7)
    name = save(fig, ctx.written, "pair-measures.png")
    data = write_csv(ctx.written, "pair-measures.csv", ["run", "measure", "generation", "value"],
                     rows)
    first = analyses[0][1].pair_measures
    head = "".join(f"<th>{esc(m)}</th>" for m in measures)
    body = "".join(
        f"<tr><td>{esc(g)}</td>"
        + "".join(f"<td>{num(first.get(m, {}).get(g), '{:.4f}')}</td>" for m in measures)
        + "</tr>"
        for g in sorted({g for m in measures for g in first.get(m, {})}))
    table = (f"<details><summary>numbers</summary><table><tr><th>generation</th>{head}</tr>"
             f"{body}</table></details>")
    text = ("The domain's own measures of each generation's best pair: the Red task and the "
            "Blue task with the highest Elo in the intergenerational tournament, measured "
            "together by the domain (for example the exploitability of their joint policy in "
            "a small poker game: lower is closer to a Nash equilibrium).")
    return Section("pair-measures", "Domain measures", (
        figure_html(name, "the domain's measures of the best pair per generation", data)
        + note(text) + table))
