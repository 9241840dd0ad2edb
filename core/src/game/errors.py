"""The errors a user can cause, displayed as one ``Error: ...`` line (a leaf module).

Every error a user can cause (a bad setting, an unknown plugin, a store that cannot be read,
an output path that cannot be written) is a :class:`GameError`; the ``game`` command group
turns one into a single ``Error:`` line and an exit status (2 by default, see
:attr:`GameError.exit_code`), never a traceback. This module imports nothing of ``game``, so
any layer can raise these without importing the command line.

The kinds keep their historical homes as names too (``game.store.StoreError`` is
``game.errors.StoreError``), so ``except`` clauses written against either work.
"""

from __future__ import annotations


class GameError(Exception):
    """An error displayed to the user as one line; :attr:`exit_code` is the CLI's status."""

    exit_code = 2


class ConfigError(GameError, ValueError):
    """A configuration problem the user can fix; the message is one line."""


class PluginError(GameError):
    """A plugin or component problem the user can fix; the message is one line."""


class UnknownComponent(PluginError):
    """A component name that no loaded plugin registered."""


class IncompatibleComponents(GameError, ValueError):
    """The chosen components of a run do not fit together."""


class StoreError(GameError):
    """A run directory or store that cannot be used as asked; the message is one line."""


class RunError(GameError, RuntimeError):
    """A run that cannot go on (e.g. a generation without elites); the message is one line."""

    exit_code = 1


class EvaluatorError(RunError):
    """A plugin's evaluator or renderer broke the evaluation contract (raised, ended its
    process, returned the wrong number of outcomes, a non-numeric fitness, a declared feature
    missing); the message names the component and its distribution. Raised where the duels are
    played (on a worker too, and pickled back: one string argument, no custom ``__init__``)."""


class ExecutorLost(RunError):
    """The executor lost its engine (a worker process killed, a cluster's scheduler gone);
    the run is saved up to its last checkpoint and can be resumed."""


class AnalysisError(GameError, ValueError):
    """An analysis that cannot be made as asked; the message is one line."""


class ReplayError(GameError, ValueError):
    """A duel that cannot be replayed as asked; the message is one line."""


class ReportError(GameError, ValueError):
    """A report that cannot be written as asked; the message is one line."""


def one_line(exc: BaseException) -> str:
    """An exception's message on one line (newlines folded), for ``Error:`` output."""
    text = str(exc) or type(exc).__name__
    return " ".join(text.split())
