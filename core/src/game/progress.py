"""How a command shows its progress on stderr, chosen in one place (:func:`reporter`).

On a terminal (or in Jupyter) a live Rich progress bar (:class:`RichReporter`): generation,
evaluations, archive fill, invalid count. Anywhere else (a batch job's log file, a pipe) plain
lines (:class:`LineReporter`), one per line, no escape codes: at most one every
:data:`LINE_EVERY` seconds, and one at the end of each phase (a generation's search, a
tournament). ``game run --log NAME:TARGET`` adds loggers (:mod:`game.loggers`): a
:class:`FanOut` forwards every event to the display and, as rows, to each logger.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from typing import IO, Any

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
)

from .errors import one_line
from .evaluation import Reporter
from .loggers import ProgressRow, Sink

#: the least number of seconds between two progress lines of :class:`LineReporter` inside a
#: phase (the line at a phase's end is always printed)
LINE_EVERY = 10.0


def reporter(n_gen: int | None, *, quiet: bool = False,
             loggers: Sequence[Sink] = ()) -> Display:
    """The progress display of a command, a context manager: live bars when stderr is a
    terminal (Rich's test: ``FORCE_COLOR`` and ``TTY_COMPATIBLE`` are honoured) or Jupyter,
    else plain lines; nothing with ``quiet``. With ``loggers``, a :class:`FanOut` that also
    gives each of them its rows.

    ``n_gen``: the run's last generation (None: no generations bar, e.g. an analysis).
    """
    display: Display
    console = Console(stderr=True)
    if quiet:
        display = Display()
    elif console.is_terminal or console.is_jupyter:
        display = RichReporter(n_gen)
    else:
        display = LineReporter(n_gen)
    return FanOut(display, loggers) if loggers else display


class Display(Reporter):
    """A reporter that is a context manager and has a ``console`` to print lines to (the base
    class shows nothing: ``--quiet``)."""

    def __init__(self) -> None:
        self.console = Console(stderr=True, quiet=True)

    def __enter__(self) -> Display:
        return self

    def __exit__(self, *exc: object) -> None:
        pass

    def warn(self, message: str) -> None:
        """A warning line, shown even with ``--quiet``."""
        sys.stderr.write(message + "\n")
        sys.stderr.flush()


class RichReporter(Display):
    """Shows the run's progress on stderr as live bars (a terminal); use as a context
    manager."""

    def __init__(self, n_gen: int | None):
        """``n_gen``: the generations bar's length (None: no generations bar)."""
        self.console = Console(stderr=True)
        self.progress = Progress(
            TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
            TextColumn("{task.fields[info]}"), TimeElapsedColumn(), console=self.console,
        )
        self.gen_task = (None if n_gen is None else
                         self.progress.add_task("generations", total=n_gen, info=""))
        self.work: TaskID | None = None
        self.capacity = 1

    def __enter__(self) -> RichReporter:
        self.progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.progress.stop()

    def _reset(self, description: str, total: int, done: int, info: str) -> None:
        if self.work is not None:
            self.progress.remove_task(self.work)
        self.work = self.progress.add_task(description, total=total, completed=done, info=info)

    def start_search(self, generation, side, budget, capacity, done):
        """A generation's search starts."""
        self._generation(generation - 1, info=f"gen {generation} ({side})")
        self.capacity = max(1, capacity)
        self._reset(f"gen {generation} {side} evaluations", budget, done, "")

    def update_search(self, evaluations, elites, invalid):
        """After each batch."""
        fill = 100.0 * elites / self.capacity
        self.progress.update(self.work, completed=evaluations,
                             info=f"archive {fill:5.1f}% full, {invalid} invalid")

    def start_tournament(self, generation, total, done):
        """A tournament starts."""
        self.generation, self.total = generation, total
        self._generation(generation - 1)
        label = f"gen {generation} tournament" if generation else "tournament"
        self._reset(label, total, done, "")

    def update_tournament(self, done):
        """After each tournament batch; the generation is complete with its tournament."""
        self.progress.update(self.work, completed=done)
        if done >= self.total:
            self._generation(self.generation)

    def _generation(self, completed: int, **fields) -> None:
        if self.gen_task is not None:
            self.progress.update(self.gen_task, completed=completed, **fields)

    def log(self, message):
        """Print a line above the bars."""
        self.progress.console.print(message)

    def warn(self, message):
        """A warning line, above the bars."""
        self.log(message)


class LineReporter(Display):
    """Progress as plain lines on a stream that is not a terminal, e.g.
    ``generation 3 of 10 (red): 4096/20000 evaluations, 812 elites, 3 invalid, 41 s`` and
    ``tournament of generation 3: 2500/2500 duels, 12 s`` (seconds since the phase started):
    at most one every ``every`` seconds inside a phase, and one at each phase's end."""

    def __init__(self, n_gen: int | None = None, *, every: float | None = None,
                 stream: IO[str] | None = None, clock: Callable[[], float] = time.monotonic):
        """``n_gen``: the run's last generation (None: not shown); ``every``: seconds between
        lines (default :data:`LINE_EVERY`); ``stream``: where the lines go (default: stderr);
        ``clock``: seconds (tests)."""
        self.n_gen, self.clock = n_gen, clock
        self.every = LINE_EVERY if every is None else every
        self.stream = stream if stream is not None else sys.stderr
        # for callers that print through a console (game report): plain text, never wrapped
        self.console = Console(file=self.stream, color_system=None, soft_wrap=True,
                               highlight=False, markup=False, emoji=False)
        self.last = clock()  # when the last progress line was printed
        self.started = self.last  # when the phase started
        self.label, self.total = "", 0

    def _line(self, text: str, end: bool) -> None:
        now = self.clock()
        if end or now - self.last >= self.every:
            self.last = now
            self.log(f"{text}, {int(now - self.started)} s")

    def start_search(self, generation, side, budget, capacity, done):
        """A generation's search starts: no line (its resumption is logged by the search)."""
        of = "" if self.n_gen is None else f" of {self.n_gen}"
        self.label, self.total = f"generation {generation}{of} ({side})", budget
        self.started = self.clock()

    def update_search(self, evaluations, elites, invalid):
        """After each batch: a line when ``every`` seconds passed, or the search is done."""
        self._line(f"{self.label}: {evaluations}/{self.total} evaluations, {elites} elites, "
                   f"{invalid} invalid", evaluations >= self.total)

    def start_tournament(self, generation, total, done):
        """A tournament starts; a line if it has nothing left to play."""
        self.label = f"tournament of generation {generation}" if generation else "tournament"
        self.total, self.started = total, self.clock()
        if done >= total:
            self.update_tournament(done)

    def update_tournament(self, done):
        """After each batch: a line when ``every`` seconds passed, or the tournament is done."""
        self._line(f"{self.label}: {done}/{self.total} duels", done >= self.total)

    def log(self, message):
        """Print one line, flushed (a batch job's log is read while it grows)."""
        self.stream.write(message + "\n")
        self.stream.flush()

    def warn(self, message):
        """A warning line, among the progress lines."""
        self.log(message)


class FanOut(Display):
    """Forwards every event to a display and, as :class:`~game.loggers.ProgressRow`, to each
    logger: a ``search`` row per batch, a ``tournament`` row per batch, a ``generation`` row
    when its tournament is complete. A logger that raises is dropped with one warning line and
    the run goes on (a log is not worth a run); every logger is closed on exit."""

    def __init__(self, display: Display, loggers: Sequence[Sink],
                 clock: Callable[[], float] = time.time):
        self.display, self.sinks, self.clock = display, list(loggers), clock
        self.console = display.console
        self.started = clock()
        self.generation = -1
        self.side: str | None = None
        self.search: dict[str, Any] = {}  # the generation's last search figures
        self.capacity, self.total = 1, 0

    def __enter__(self) -> FanOut:
        self.display.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        try:
            self.display.__exit__(*exc)
        finally:
            for sink in self.sinks:
                try:
                    sink.logger.close()
                except Exception as error:  # the run's own outcome matters more than its log
                    self._warn(sink, error)

    def _warn(self, sink: Sink, error: Exception) -> None:
        self.display.warn(f"Warning: {sink.label} failed ({type(error).__name__}: "
                         f"{one_line(error)}); the run goes on without it")

    def _write(self, event: str, **figures: Any) -> None:
        now = self.clock()
        row = ProgressRow(event, self.generation, self.side, **figures,
                          elapsed=round(now - self.started, 3), time=round(now, 3))
        for sink in list(self.sinks):
            try:
                sink.logger.write(row)
            except Exception as error:  # a log is not worth a run
                self.sinks.remove(sink)
                self._warn(sink, error)

    def start_search(self, generation, side, budget, capacity, done):
        """A generation's search starts."""
        self.display.start_search(generation, side, budget, capacity, done)
        self.generation, self.side, self.capacity = generation, side, max(1, capacity)
        self.search = {"budget": budget}

    def update_search(self, evaluations, elites, invalid):
        """After each batch of the search: a ``search`` row."""
        self.display.update_search(evaluations, elites, invalid)
        self.search.update(evaluations=evaluations, elites=elites, invalid=invalid,
                           coverage=elites / self.capacity)
        self._write("search", **self.search)

    def start_tournament(self, generation, total, done):
        """A tournament starts (a ``generation`` row if it has nothing left to play)."""
        self.display.start_tournament(generation, total, done)
        if generation != self.generation:  # resumed after the search: its figures are gone
            self.generation, self.side, self.search = generation, None, {}
        self.total = total
        if done >= total:
            self._write("generation", **self.search, duels=done, duels_total=total)

    def update_tournament(self, done):
        """After each batch of the tournament: a ``tournament`` row, and a ``generation`` row
        when it is complete."""
        self.display.update_tournament(done)
        self._write("tournament", duels=done, duels_total=self.total)
        if done >= self.total:
            self._write("generation", **self.search, duels=done, duels_total=self.total)

    def log(self, message):
        """A line for the user: the display's."""
        self.display.log(message)
