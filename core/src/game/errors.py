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
