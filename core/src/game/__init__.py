"""GAME: Generational Adversarial MAP-Elites.

The public API is :data:`__all__`: everything a plugin (a domain, a component, a command) or a
script may import from ``game`` and rely on between releases. Plugins import only ``game``
and ``game.testing`` (the conformance suites); a test holds the first-party plugins to it.
Names load lazily, on first use (as ``pluggy`` and ``llm`` do), so ``import game`` stays cheap
for a plugin module that only needs :func:`hookimpl` at import.

- Plugin mechanics: :data:`hookimpl`, :class:`Option` (an option's default and bounds).
- Component contracts: :class:`SearchSpace`, :class:`Variation`, :class:`Evaluator`,
  :class:`Renderer`, :class:`Descriptor`, the generic :class:`FeaturesDescriptor` and
  :class:`PixelsDescriptor`, :func:`frame_timesteps`; for archives :class:`Archive`,
  :class:`Elites`, :class:`ArchiveStats`.
- Values: :class:`Matchup`, :class:`Outcome`, :data:`Side`, :data:`RED`, :data:`BLUE`,
  :data:`SIDES`, :func:`other`.
- Errors (one line each for the user): :class:`GameError` and its kinds.
- Runs: :func:`open_run` (a read-only :class:`RunStore` whose reads return the typed rows
  :class:`SolutionRow`, :class:`GenerationRow`, :class:`EliteRow`, :class:`InsertRow`,
  :class:`EvaluationRow`, :class:`DuelRow`, :class:`EventRow`), :class:`Replayer`
  (a run's components, to replay or re-score its solutions), :func:`executor_for` (an
  executor that plays matchups with an evaluator).
- From Python: :func:`run` (a run, as ``game run``), :func:`analyze` (as ``game analyze``),
  pandas tables :func:`elites_frame`, :func:`tasks_frame`, :func:`duels_frame`,
  :func:`analysis_frame`, and :func:`plot_archive` (a heat map on a matplotlib ``Axes``).
- Commands: :class:`CommandGroup` (a plugin's click group: errors as one line),
  :data:`SOLUTION_ID`, :func:`json_text` (strict JSON output).
"""

from __future__ import annotations

import importlib
from typing import Any

from ._version import __version__
from .hookspecs import hookimpl
from .options import Option

#: every lazily loaded public name and the module that defines it
_LAZY: dict[str, str] = {
    **dict.fromkeys(("SearchSpace", "Variation", "Evaluator", "Renderer", "Descriptor",
                     "frame_timesteps"), "game.components"),
    **dict.fromkeys(("FeaturesDescriptor", "PixelsDescriptor"), "game.descriptors"),
    **dict.fromkeys(("Archive", "Elites", "ArchiveStats"), "game.archives.base"),
    **dict.fromkeys(("Matchup", "Outcome", "Side", "RED", "BLUE", "SIDES", "other"),
                    "game.model"),
    **dict.fromkeys(("GameError", "ConfigError", "PluginError", "UnknownComponent",
                     "IncompatibleComponents", "StoreError", "RunError", "EvaluatorError",
                     "ExecutorLost", "AnalysisError", "ReplayError", "ReportError"),
                    "game.errors"),
    **dict.fromkeys(("RunStore", "open_run"), "game.store"),
    **dict.fromkeys(("SolutionRow", "GenerationRow", "EliteRow", "InsertRow", "EvaluationRow",
                     "DuelRow", "EventRow"), "game.rows"),
    "Replayer": "game.analysis.replay",
    "executor_for": "game.evaluation",
    "run": "game.api",
    "analyze": "game.analysis.pipeline",
    **dict.fromkeys(("elites_frame", "tasks_frame", "duels_frame", "analysis_frame"),
                    "game.frames"),
    "plot_archive": "game.plots",
    **dict.fromkeys(("CommandGroup", "SOLUTION_ID", "json_text"), "game.cliutil"),
}

__all__ = ["__version__", "hookimpl", "Option", *sorted(_LAZY)]


def __getattr__(name: str) -> Any:
    """Load a public name on first use (PEP 562)."""
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'game' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *__all__})
