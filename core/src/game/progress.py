"""Rich progress bars for ``game run``: generation, evaluations, archive fill, invalid count."""

from __future__ import annotations

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TaskID,
    TextColumn,
    TimeElapsedColumn,
)

from .evaluation import Reporter


class RichReporter(Reporter):
    """Shows the run's progress on stderr; use as a context manager."""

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
