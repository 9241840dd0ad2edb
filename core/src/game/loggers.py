"""Loggers of a run's progress: a row per batch and per generation, for a user to plot while
the run goes (``game run --log csv:PATH``, ``--log jsonl:PATH``, repeatable).

A logger is a component of the kind ``loggers``, registered through the ``register_loggers``
hook as ``register(name, factory, help="")``: ``factory(target)`` receives the text after
``NAME:`` (a path for the built-ins; an experiment name or a URI for a plugin's) and returns
an object with ``write(row)``, called with every :class:`ProgressRow`, and ``close()``, called
once when the run ends or stops. The factory is called before the run directory is created
and should do no I/O (a bad target raises :class:`~game.errors.ConfigError`, one line; open
at the first row), so that a run refused later leaves nothing behind. A logger whose
``write`` raises is dropped with one warning and the run goes on. The built-in ``csv`` and
``jsonl`` loggers append to their file, so a resumed run continues the log it started.
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Sequence
from pathlib import Path
from typing import IO, Any

import attrs

from .errors import ConfigError, GameError, one_line
from .plugins import registry

#: the values of :attr:`ProgressRow.event`
EVENTS = ("search", "tournament", "generation")


@attrs.frozen
class ProgressRow:
    """One row of a run's progress log.

    ``event`` says which figures it holds: ``search`` (after each batch of a generation's
    search: its evaluations, elites, coverage and invalid outcomes so far), ``tournament``
    (after each batch of its tournament: duels played of ``duels_total``) or ``generation``
    (the generation is complete: the last search figures and the tournament's). A figure the
    event does not hold is None; so are a generation row's search figures when this process
    resumed the generation after its search. ``coverage`` is ``elites / (n_task * n_cell)``.
    ``elapsed``: seconds since this ``game run`` started (a resumed run starts again at 0);
    ``time``: the wall clock, Unix seconds.
    """

    event: str
    generation: int
    side: str | None = None
    evaluations: int | None = None
    budget: int | None = None
    elites: int | None = None
    coverage: float | None = None
    invalid: int | None = None
    duels: int | None = None
    duels_total: int | None = None
    elapsed: float = 0.0
    time: float = 0.0


#: the columns of a CSV log, in order: :class:`ProgressRow`'s fields
FIELDS = tuple(f.name for f in attrs.fields(ProgressRow))


class Logger:
    """Receives a run's progress rows; the base class ignores them."""

    def write(self, row: ProgressRow) -> None:
        """One row (after a batch, or at a generation's end)."""

    def close(self) -> None:
        """The run ended or stopped: write out what is held."""


class _FileLogger(Logger):
    """A logger appending lines to a file, opened at its first row and flushed after each
    (a user reads the file while the run goes)."""

    name = ""

    def __init__(self, target: str):
        if not target:
            raise ConfigError(f"--log {self.name} needs a file: --log {self.name}:PATH")
        self.path = Path(target)
        if self.path.is_dir():
            raise ConfigError(f"--log {self.name}:{target} is a directory; give a file")
        parent = self.path.parent
        if not parent.is_dir():
            raise ConfigError(f"--log {self.name}:{target}: the directory {parent} does not "
                              "exist")
        if not os.access(parent, os.W_OK) or (self.path.exists()
                                               and not os.access(self.path, os.W_OK)):
            raise ConfigError(f"--log {self.name}:{target} is not writable")
        self.file: IO[str] | None = None

    def _open(self) -> IO[str]:
        if self.file is None:
            self.file = open(self.path, "a", encoding="utf-8", newline="")  # noqa: SIM115
            if self.file.tell() == 0:
                self._header(self.file)
        return self.file

    def _header(self, file: IO[str]) -> None:
        """Start a new file."""

    def close(self) -> None:
        """Close the file (nothing was created if no row came)."""
        if self.file is not None:
            self.file.close()
            self.file = None


class CsvLogger(_FileLogger):
    """``--log csv:PATH``: one CSV line per row, columns :data:`FIELDS` (a header line
    starts a new file; an empty cell is a figure the row does not hold)."""

    name = "csv"

    def __init__(self, target: str):
        super().__init__(target)
        if self.path.is_file() and self.path.stat().st_size:
            with open(self.path, encoding="utf-8", newline="") as f:
                first = f.readline().rstrip("\r\n")
            if first != ",".join(FIELDS):
                raise ConfigError(f"--log csv:{target}: {target} exists and is not a GAME "
                                  "progress log (its first line is not the header "
                                  f"{','.join(FIELDS)}); give a new file")

    def _header(self, file: IO[str]) -> None:
        csv.writer(file, lineterminator="\n").writerow(FIELDS)

    def write(self, row: ProgressRow) -> None:
        """Append the row as one CSV line."""
        file = self._open()
        cells = ["" if v is None else v for v in attrs.astuple(row)]
        csv.writer(file, lineterminator="\n").writerow(cells)
        file.flush()


class JsonlLogger(_FileLogger):
    """``--log jsonl:PATH``: one JSON object per line, keys :data:`FIELDS` (null: a figure
    the row does not hold)."""

    name = "jsonl"

    def write(self, row: ProgressRow) -> None:
        """Append the row as one line of JSON."""
        file = self._open()
        file.write(json.dumps(attrs.asdict(row), allow_nan=False) + "\n")
        file.flush()


@attrs.frozen
class Sink:
    """A chosen logger and how messages name it (``--log csv:runs/a.csv``)."""

    label: str
    logger: Any


def make_loggers(specs: Sequence[str]) -> list[Sink]:
    """The loggers ``--log NAME:TARGET`` options choose, made before anything is written.

    Raises :class:`~game.errors.UnknownComponent` (one line listing the loggers) for an
    unknown name and :class:`ConfigError` for a target the logger refuses.
    """
    sinks = []
    for spec in specs:
        name, _, target = spec.partition(":")
        component = registry().get("loggers", name)
        try:
            logger = component.factory(target)
        except GameError:
            raise
        except Exception as exc:  # a plugin's logger: its failure is the user's one line
            raise ConfigError(f"--log {spec}: {registry().label('loggers', name)} could not "
                              f"start ({type(exc).__name__}: {one_line(exc)})") from None
        sinks.append(Sink(f"--log {spec}", logger))
    return sinks
