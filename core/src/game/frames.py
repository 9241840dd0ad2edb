"""A run's rows as pandas DataFrames, for notebooks and scripts (the ``pandas`` extra:
``pip install 'game-core[pandas]'``).

Each function reads a run store (:func:`game.open_run`, or what :func:`game.run` returns)
through its typed reads (:mod:`game.rows`) and returns one table, one row per stored row:

- :func:`elites_frame`: the final elites of every generation's archives;
- :func:`tasks_frame`: every generation's tasks (generation 0: the random Blue tasks);
- :func:`duels_frame`: every generation's tournament duels (its new tasks against the
  previous ones);
- :func:`analysis_frame`: the analysis' per-generation measures as a long table.

Without pandas each raises one :class:`~game.errors.GameError` line naming the extra.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .analysis.pipeline import stored
from .analysis.results import Analysis
from .errors import AnalysisError, GameError
from .model import Side
from .store import RunStore

__all__ = ["MEASURES", "analysis_frame", "duels_frame", "elites_frame", "tasks_frame"]

#: the measures of :func:`analysis_frame`, in its row order: each an attribute of
#: :class:`~game.analysis.results.Analysis` (``complexity`` only where the domain reports
#: action counts)
MEASURES = ("elo", "coverage", "qd_score", "coverage_cumulative", "qd_score_cumulative",
            "novelty", "size", "complexity")

EXTRA_HINT = "install the pandas extra: pip install 'game-core[pandas]'"


def _pandas() -> Any:
    """The pandas module, or one line naming the extra."""
    try:
        import pandas
    except ImportError:
        raise GameError(f"DataFrames of a run need pandas; {EXTRA_HINT}") from None
    return pandas


def _generations(store: RunStore, generation: int | None) -> list[tuple[int, Side]]:
    """``(generation, side)`` of every stored generation, or of the one asked for."""
    rows = [(r.generation, r.side) for r in store.generation_rows()]
    if generation is None:
        return rows
    chosen = [(g, side) for g, side in rows if g == generation]
    if not chosen:
        raise AnalysisError(f"generation {generation} is not in the run; it holds "
                            f"{_span([g for g, _ in rows])}")
    return chosen


def _span(generations: list[int]) -> str:
    return (f"generations {generations[0]} to {generations[-1]}" if generations
            else "no generation yet")


def elites_frame(store: RunStore, generation: int | None = None) -> Any:
    """The final elites of the run's generations (or of one), one row per elite.

    Args:
        store: the run.
        generation: only this generation's elites (default: every generation's).

    Returns:
        A ``pandas.DataFrame`` with columns ``generation``, ``side`` (the side that evolved
        them), ``task`` (the task's index in the generation's opponents), ``cell``,
        ``solution_id``, ``fitness`` (against its task), ``size``, then the behaviour's
        coordinates ``b0`` .. ``b{dim-1}`` (float32, as stored), in store order (generation,
        task, cell). A generation holds at most ``n_task`` x ``n_cell`` elites; generation 0
        (random tasks, no search) holds none.
    """
    pd = _pandas()
    rows = []
    for g, side in _generations(store, generation):
        for e in store.elites(g):
            rows.append({"generation": g, "side": side, "task": e.task, "cell": e.cell,
                         "solution_id": e.solution_id, "fitness": e.fitness, "size": e.size,
                         **{f"b{i}": v for i, v in enumerate(e.behaviour)}})
    columns = ["generation", "side", "task", "cell", "solution_id", "fitness", "size"]
    frame = pd.DataFrame(rows, columns=columns + sorted(
        {k for r in rows for k in r if k not in columns}, key=lambda k: int(k[1:])))
    for column in frame.columns[len(columns):]:
        frame[column] = frame[column].astype(np.float32)
    return frame


def tasks_frame(store: RunStore, generation: int | None = None) -> Any:
    """The tasks each generation selected (the next generation's opponents), one row each.

    Args:
        store: the run.
        generation: only this generation's tasks (default: every generation's).

    Returns:
        A ``pandas.DataFrame`` with columns ``generation``, ``side`` (whose solutions they
        are), ``task`` (index), ``solution_id`` and ``size``, by generation and index: up to
        ``n_task`` rows per generation, generation 0's the random Blue tasks.
    """
    pd = _pandas()
    rows = []
    for g, side in _generations(store, generation):
        for idx, sid in enumerate(store.tasks(g)):
            solution = store.solution(sid)
            rows.append({"generation": g, "side": side, "task": idx, "solution_id": sid,
                         "size": float("nan") if solution is None else solution.size})
    return pd.DataFrame(rows, columns=["generation", "side", "task", "solution_id", "size"])


def duels_frame(store: RunStore, generation: int | None = None) -> Any:
    """The tournament duels of each generation (its new tasks against the previous
    generation's), one row per duel.

    Args:
        store: the run.
        generation: only this generation's tournament (default: every generation's).

    Returns:
        A ``pandas.DataFrame`` with columns ``generation``, ``red_id``, ``blue_id``,
        ``fitness_red``, ``fitness_blue``, ``valid`` (bool) and ``reason`` (why it is
        invalid, "" when valid), in play order: ``n_task`` x ``n_task`` duels per finished
        tournament.
    """
    pd = _pandas()
    rows = [{"generation": g, "red_id": d.red_id, "blue_id": d.blue_id,
             "fitness_red": d.fitness_red, "fitness_blue": d.fitness_blue, "valid": d.valid,
             "reason": d.reason}
            for g, _ in _generations(store, generation) for d in store.duels(g)]
    return pd.DataFrame(rows, columns=["generation", "red_id", "blue_id", "fitness_red",
                                       "fitness_blue", "valid", "reason"])


def analysis_frame(source: RunStore | Analysis) -> Any:
    """An analysis' per-generation measures as a long table.

    Args:
        source: a run whose analysis is stored (``game analyze DIR`` stores it; nothing is
            computed here), or an :class:`~game.analysis.results.Analysis` (what
            :func:`game.analyze` returns).

    Returns:
        A ``pandas.DataFrame`` with columns ``generation``, ``side``, ``measure`` (one of
        :data:`MEASURES`) and ``value`` (float, NaN for a generation without a value), one
        row per measure, side and generation, in that order.

    Raises:
        AnalysisError: the run has no stored analysis (one line).
    """
    pd = _pandas()
    if isinstance(source, Analysis):
        analysis = source
    else:
        found = stored(source)
        if found is None:
            raise AnalysisError(f"{source.path.parent} has no stored analysis: run `game "
                                f"analyze {source.path.parent}` first, or pass the result of "
                                "game.analyze(store)")
        analysis = found
    rows: list[dict[str, Any]] = []
    for measure in MEASURES:
        series = getattr(analysis, measure)
        if series is None:  # no action counts: no complexity
            continue
        for side, values in series.items():
            rows.extend({"generation": g, "side": side, "measure": measure, "value": float(v)}
                        for g, v in values.items())
    return pd.DataFrame(rows, columns=["generation", "side", "measure", "value"])
