"""Section **Run**: settings, plugin versions, and a table per generation (``game show``'s
numbers)."""

from __future__ import annotations

import json
from typing import Any

from ...summary import summarise
from .context import ReportContext
from .page import Section, esc, note, num

SHOWN = ("plugin", "n_gen", "n_task", "n_cell", "budget", "n_init", "fitness", "archive",
         "bootstrap", "sides", "seed", "eval_seed")


def run_section(ctx: ReportContext) -> Section:
    """The run's status, versions, generations and settings."""
    store = ctx.store
    summary = summarise(store)
    config = summary["config"]
    items = [(k, config.get(k)) for k in SHOWN if k in config]
    items += [(f"components.{k}", v) for k, v in (config.get("components") or {}).items()]
    items += [(f"domain.{k}", v) for k, v in (config.get("domain") or {}).items()]
    items += [(f"descriptor.{k}", v) for k, v in (config.get("descriptor") or {}).items()]
    pairs = [f"<th>{esc(k)}</th><td>{esc(json.dumps(v))}</td>" for k, v in items]
    settings = "".join(f"<tr>{''.join(pairs[i : i + 3])}</tr>" for i in range(0, len(pairs), 3))
    versions = ", ".join(f"{esc(k)} {esc(v)}"
                         for k, v in summary["versions"].items()) or "not recorded"

    def fit(v: Any) -> str:
        return num(v, "{:.3f}" if isinstance(v, float) else "{}")

    gens = "".join(
        f'<tr><td>{esc(g["generation"])}</td><td class="{esc(g["side"])}">{esc(g["side"])}</td>'
        f'<td>{esc(g["phase"])}</td><td>{len(g["tasks"])}</td><td>{fit(g["num_elites"])}</td>'
        f'<td>{fit(g["best_fitness"])}</td><td>{fit(g["mean_fitness"])}</td>'
        f'<td>{num(g["evaluations"])}</td><td>{num(g["invalid"])}</td>'
        f'<td>{num(g["tournament_duels"])}</td></tr>'
        for g in summary["generations"])
    return Section("run", "Run", (
        f'<p>Run <code>{esc(store.path.parent)}</code>: status '
        f'<b>{esc(summary["status"])}</b>; versions: {versions}.</p>'
        "<table><tr><th>gen</th><th>side</th><th>phase</th><th>tasks</th><th>elites</th>"
        "<th>best fitness</th><th>mean fitness</th><th>evaluations</th><th>invalid</th>"
        "<th>tournament duels</th></tr>" + gens + "</table>"
        + note("Per generation: the evolved side, its tasks, the final elites of all its "
               "tasks' archives and their fitness against their task, the new evaluations "
               "(bootstrap excluded) and the duels of its tournament (new tasks against "
               "the previous ones).")
        + "<h3>Settings</h3><table class=\"settings\">" + settings + "</table>"))
