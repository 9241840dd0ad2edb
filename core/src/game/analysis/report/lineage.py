"""Section **Lineage**: the ancestry of the best final task (highest Elo) back to its random
origins, and the genomes along its line of first parents; the chart's solutions as CSV
(``lineage.csv``: id, side, generation, parents, steps back from the best task)."""

from __future__ import annotations

import json

import numpy as np

from ...model import BLUE, RED
from ...store import RunStore
from ..lineage import ancestry
from ..results import Analysis
from .context import ReportContext
from .page import Section, esc, figure_html, note, num, write_csv
from .plots import SIDE_COLOURS, figure, save

LINE_ROWS = 24  # rows of the lineage table before the middle is elided


def best_final_task(store: RunStore, analysis: Analysis | None) -> tuple[int, str] | None:
    """The highest-rated task of the last generation that has tasks, and why it was chosen."""
    gens = [r.generation for r in store.generation_rows() if r.generation > 0
            and store.tasks(r.generation)]
    if not gens:
        return None
    g = max(gens)
    tasks = store.tasks(g)
    ratings = {} if analysis is None else analysis.ratings
    rated = [(elo, t) for elo, t in ((float(ratings.get(t, np.nan)), t) for t in tasks)
             if np.isfinite(elo)]
    if rated:
        elo, best = max(rated)
        return best, f"the highest Elo ({elo:.0f}) among generation {esc(g)}'s tasks"
    first = store.solution(tasks[0])
    side = "red" if first is not None and first.side == RED else "blue"
    means = []
    for t in tasks:
        row = store.conn.execute(
            f"SELECT AVG(fitness_{side}) FROM tournament WHERE generation = ? AND {side}_id = ?",
            (g, t)).fetchone()
        means.append((row[0] if row[0] is not None else -np.inf, t))
    fit, best = max(means)
    return best, f"the best mean fitness ({num(fit, '{:.3g}')}) in generation {esc(g)}'s " \
                 "tournament"


def lineage_section(ctx: ReportContext) -> Section:
    """The ancestry chart and the line of first parents of the best final task."""
    ctx.say("report: lineage")
    return Section("lineage", "Lineage", _content(ctx))


def _content(ctx: ReportContext) -> str:
    store = ctx.store
    chosen = best_final_task(store, ctx.analysis)
    if chosen is None:
        return note("No tasks beyond the random initial ones yet.")
    best, why = chosen
    nodes = ancestry(store, best)
    by_id = {n.id: n for n in nodes}
    depth = {best: 0}
    frontier = [best]
    while frontier:  # shortest number of steps of descent from the best task
        nxt = []
        for sid in frontier:
            for p in by_id[sid].parents:
                if p in by_id and p not in depth:
                    depth[p] = depth[sid] + 1
                    nxt.append(p)
        frontier = nxt
    origins = [n for n in nodes if not n.parents]
    gens = sorted({n.generation for n in nodes})

    from matplotlib.collections import LineCollection

    # one column per generation, equally wide; inside it solutions in creation (id) order
    pos = {}
    for k, g in enumerate(gens):
        ids = sorted(n.id for n in nodes if n.generation == g)
        for r, sid in enumerate(ids):
            pos[sid] = (k - 0.4 + 0.8 * (r + 0.5) / len(ids), depth.get(sid, 0))
    top = max(depth.values())
    fig = figure(10.0, min(6.0, 3.0 + 0.2 * top))
    ax = fig.subplots()
    segments = [(pos[p], pos[n.id]) for n in nodes for p in n.parents if p in pos]
    ax.add_collection(LineCollection(segments, colors="0.5", linewidths=0.6,
                                     alpha=0.6 if len(segments) < 500 else 0.25, zorder=1))
    for k in range(len(gens)):
        ax.axvspan(k - 0.47, k + 0.47, color="0.95", zorder=0)
    for side in (RED, BLUE):
        mine = [n for n in nodes if n.side == side and n.parents]
        if mine:
            ax.scatter([pos[n.id][0] for n in mine], [pos[n.id][1] for n in mine],
                       s=14, color=SIDE_COLOURS[side], zorder=2, label=f"{side} ancestor")
    ax.scatter([pos[n.id][0] for n in origins], [pos[n.id][1] for n in origins],
               s=80, marker="*", color="#f2b705", edgecolors="black", linewidths=0.6, zorder=3,
               label="random origin")
    ax.scatter([pos[best][0]], [0], s=120, marker="D", facecolors="none", edgecolors="black",
               linewidths=1.5, zorder=4, label=f"best final task #{best}")
    side_of = {n.generation: n.side for n in nodes}
    ax.set_xticks(range(len(gens)), [f"{g} ({side_of[g]})" for g in gens])
    ax.set_xlim(-0.5, len(gens) - 0.5)
    ax.set_ylim(top + 0.6, -0.6)
    ax.yaxis.get_major_locator().set_params(integer=True)
    ax.set(xlabel="generation (solutions in creation order)",
           ylabel="steps back from the best task")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    name = save(fig, ctx.written, "lineage.png")
    data = write_csv(ctx.written, "lineage.csv", ["id", "side", "generation", "parents",
                                                  "steps_back"],
                     [[n.id, n.side, n.generation, " ".join(map(str, n.parents)),
                       depth.get(n.id)] for n in sorted(nodes, key=lambda n: n.id)])

    line = [by_id[best]]
    while line[-1].parents and line[-1].parents[0] in by_id and len(line) <= len(nodes):
        line.append(by_id[line[-1].parents[0]])
    rows = line if len(line) <= LINE_ROWS else [*line[: LINE_ROWS // 2], None,
                                                *line[-LINE_ROWS // 2 :]]
    body = []
    for n in rows:
        if n is None:
            hidden = len(line) - LINE_ROWS
            body.append(f'<tr><td colspan="6">&hellip; {hidden} more &hellip;</td></tr>')
            continue
        genome = json.dumps(n.genome, separators=(",", ":"))
        if len(genome) > 160:
            genome = genome[:157] + "..."
        if isinstance(n.genome, list) and all(isinstance(x, float) for x in n.genome):
            genome = "[" + ", ".join(f"{x:.3f}" for x in n.genome) + "]"
        parents = ", ".join(map(str, n.parents)) or "random"
        body.append(
            f'<tr><td>{esc(n.id)}</td><td class="{esc(n.side)}">{esc(n.side)}</td>'
            f'<td>{esc(n.generation)}</td><td>{esc(parents)}</td>'
            f'<td><code>{esc(n.digest)}</code></td>'
            f"<td><code>{esc(genome)}</code></td></tr>")
    table = ("<table><tr><th>id</th><th>side</th><th>generation</th><th>parents</th>"
             "<th>digest</th><th>genome</th></tr>" + "".join(body) + "</table>")
    return (figure_html(name, "lineage chart", data)
            + note(f"Solution #{esc(best)} (created in generation "
                    f"{esc(by_id[best].generation)}), "
                    f"{why}, has {len(nodes) - 1} ancestors; its ancestry spans generations "
                    f"{esc(', '.join(map(str, gens)))} and descends from {len(origins)} random "
                    "solutions. Each line joins a parent to its child, one step back; bands "
                    "are generations. Below, its line of first parents back to a random origin "
                    f"({len(line)} solutions); `game lineage` prints the whole ancestry.")
            + table)
