"""Section **Generations**: the mean Red score of every Red generation against every Blue
generation of the intergenerational tournament, as a heat map with the numbers in its cells, a
table and ``generations.csv``.

A duel's Red score is the domain's ``score`` mapping of its fitness, in [0, 1] (win 1, draw
1/2, loss 0 by default), as Elo and QD-score read it; a cell is the mean over the valid duels
between the two generations' tasks (invalid duels are left out; a cell without any is
empty). Above 1/2 Red's generation beats Blue's on average: a side that keeps improving makes
the map change colour along its axis.
"""

from __future__ import annotations

import attrs
import numpy as np

from ...errors import GameError, one_line
from ...plugins import registry
from ...store import RunStore
from ..results import Analysis
from ..tournament import load, run_config, scores, sides
from .context import ReportContext
from .page import Section, esc, figure_html, note, num, write_csv
from .plots import figure, save

#: a map of more generations on an axis than this shows its numbers in the table only
MAX_NUMBERED = 25


@attrs.frozen
class GenerationScores:
    """The mean Red score of each Red generation against each Blue generation.

    Attributes:
        red: the Red generations (rows), sorted.
        blue: the Blue generations (columns), sorted.
        mean: ``(len(red), len(blue))`` the mean Red score of the valid duels between the
            two generations' tasks; NaN where there is none.
        valid: ``(len(red), len(blue))`` how many of those duels are valid.
        duels: ``(len(red), len(blue))`` how many duels there are.
    """

    red: tuple[int, ...]
    blue: tuple[int, ...]
    mean: np.ndarray
    valid: np.ndarray
    duels: np.ndarray


def generation_scores(store: RunStore, analysis: Analysis) -> GenerationScores:
    """The analysed intergenerational tournament (tag ``main``, the analysis' generations)
    as mean Red scores per pair of generations.

    Raises:
        GameError: the tournament is not stored (:class:`~game.errors.AnalysisError`), or its
            domain is not installed here (:class:`~game.errors.PluginError`).
    """
    red, blue = sides(store, sorted({*analysis.generations.red, *analysis.generations.blue}))
    tournament = load(store, "main", red, blue)
    domain = registry().get("domains", run_config(store).plugin)
    s = scores(tournament, domain)
    r_gens, b_gens = sorted(tournament.red_gens), sorted(tournament.blue_gens)
    mean = np.full((len(r_gens), len(b_gens)), np.nan)
    valid = np.zeros(mean.shape, dtype=int)
    duels = np.zeros(mean.shape, dtype=int)
    for i, g in enumerate(r_gens):
        for j, h in enumerate(b_gens):
            block = s[np.ix_(tournament.red_gens[g], tournament.blue_gens[h])]
            ok = np.isfinite(block)
            duels[i, j], valid[i, j] = block.size, int(ok.sum())
            if ok.any():
                mean[i, j] = float(block[ok].mean())
    return GenerationScores(tuple(r_gens), tuple(b_gens), mean, valid, duels)


def generations_section(ctx: ReportContext) -> Section:
    """The heat map, its table and CSV."""
    title = "Red against Blue generations"
    if ctx.analysis is None:
        return Section("generations", title, ctx.missing())
    try:
        result = generation_scores(ctx.store, ctx.analysis)
    except GameError as exc:
        return Section("generations", title,
                       note(f"No scores between generations: {esc(one_line(exc))}."))
    return Section("generations", title, _content(ctx, result))


def _content(ctx: ReportContext, result: GenerationScores) -> str:
    from matplotlib import colormaps

    n_r, n_b = len(result.red), len(result.blue)
    fig = figure(float(np.clip(2.4 + 0.55 * n_b, 4.8, 12.0)),
                 float(np.clip(1.6 + 0.45 * n_r, 3.4, 10.0)))
    ax = fig.subplots()
    im = ax.imshow(np.ma.masked_invalid(result.mean), origin="lower", aspect="auto",
                   cmap=colormaps["RdBu_r"], vmin=0.0, vmax=1.0)
    fig.colorbar(im, ax=ax, label="mean Red score")
    if max(n_r, n_b) <= MAX_NUMBERED:
        for i in range(n_r):
            for j in range(n_b):
                value = result.mean[i, j]
                if np.isfinite(value):
                    ax.text(j, i, f"{value:.2f}", ha="center", va="center", fontsize=7,
                            color="white" if abs(value - 0.5) > 0.3 else "black")
    ax.set_xticks(range(n_b), [str(g) for g in result.blue])
    ax.set_yticks(range(n_r), [str(g) for g in result.red])
    ax.set(xlabel="Blue generation", ylabel="Red generation",
           title="Red generation against Blue generation")
    name = save(fig, ctx.written, "generations.png")
    data = write_csv(ctx.written, "generations.csv", [
        "red_generation", "blue_generation", "mean_red_score", "valid_duels", "duels"],
        [[g, h, result.mean[i, j], result.valid[i, j], result.duels[i, j]]
         for i, g in enumerate(result.red) for j, h in enumerate(result.blue)])
    head = "".join(f"<th>{esc(h)}</th>" for h in result.blue)
    body = "".join(
        f"<tr><th>{esc(g)}</th>"
        + "".join(f"<td>{num(result.mean[i, j], '{:.3f}')}</td>" for j in range(n_b))
        + "</tr>" for i, g in enumerate(result.red))
    table = ("<details><summary>numbers</summary><table><tr><th>Red \\ Blue</th>" + head
             + "</tr>" + body + "</table></details>")
    invalid = int((result.duels - result.valid).sum())
    return (figure_html(name, "mean Red score per Red and Blue generation", data)
            + note("Each cell is the mean Red score (the domain's score of a duel, in [0, 1]: "
                   "1 a Red win) over the duels of the intergenerational tournament between "
                   "that Red generation's tasks and that Blue generation's"
                   + (f" ({invalid:,} invalid duel{'s' * (invalid != 1)} left out)"
                      if invalid else "")
                   + ". Red (above 1/2): the Red generation wins on average; blue: the Blue "
                   "one. Later generations of a side that keeps improving beat the other "
                   "side's earlier ones.")
            + table)
