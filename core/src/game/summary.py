"""``game show``: a run's summary, as data and as a table.

Timings sit under their own key (``timings``), so two runs can be compared by everything
else: same seed and config give the same summary minus ``timings``.
"""

from __future__ import annotations

from typing import Any

from rich import box
from rich.console import Console
from rich.table import Table

from .store import RunStore


def summarise(store: RunStore) -> dict[str, Any]:
    """Per generation: side, phase, tasks (ids and genome digests), elite fitness, counts.

    A damaged store is refused first (:meth:`RunStore.check`: its references in SQL, its
    pages on a store small enough to read whole quickly), one line naming it."""
    store.check()
    config = store.meta("config")
    generations = []
    timings = {}
    for row in store.generation_rows():
        g = row.generation
        task_ids = store.tasks(g)
        digests = {}
        if task_ids:
            marks = ",".join("?" * len(task_ids))
            digests = dict(store.conn.execute(
                f"SELECT id, digest FROM solutions WHERE id IN ({marks})", task_ids))
        n_duels = store.tournament_count(g)
        summary = row.summary
        generations.append({
            "generation": g,
            "side": row.side,
            "phase": row.phase,
            "tasks": [{"id": t, "digest": digests.get(t)} for t in task_ids],
            "best_fitness": summary.get("best_fitness"),
            "mean_fitness": summary.get("mean_fitness"),
            "num_elites": summary.get("num_elites"),
            "evaluations": row.evaluations,
            "invalid": row.invalid,
            "invalid_reasons": summary.get("invalid_reasons", {}),
            "bootstrap_inserted": row.bootstrap,
            "tournament_duels": n_duels,
        })
        timings[str(g)] = row.timings
    return {
        "plugin": config["plugin"],
        "status": store.meta_or("status", "incomplete"),
        "config": config,
        "versions": store.meta_or("versions", {}),
        "generations": generations,
        "events": [{"generation": e.generation, "message": e.message} for e in store.events()],
        "timings": timings,
    }


def print_summary(summary: dict[str, Any]) -> None:
    """Print a summary as a Rich table."""

    table = Table(title=f"{summary['plugin']} run ({summary['status']})", box=box.SIMPLE_HEAD,
                  pad_edge=False, collapse_padding=True)
    for col in ("gen", "side", "phase", "tasks", "best", "mean", "elites", "evals", "inv",
                "duels", "s"):
        table.add_column(col, justify="right")

    def fmt(x: Any) -> str:
        return "-" if x is None else f"{x:.4g}"

    for g in summary["generations"]:
        t = summary["timings"].get(str(g["generation"]), {})
        seconds = t.get("search", 0.0) + t.get("tournament", 0.0)
        table.add_row(
            str(g["generation"]), g["side"], g["phase"], str(len(g["tasks"])),
            fmt(g["best_fitness"]), fmt(g["mean_fitness"]), fmt(g["num_elites"]),
            str(g["evaluations"]), str(g["invalid"]), str(g["tournament_duels"]), f"{seconds:.1f}",
        )
    console = Console()
    console.print(table)
    for e in summary["events"]:
        console.print(f"generation {e['generation']}: {e['message']}")
