"""What every section of the report reads: :class:`ReportContext`, with the runs' variants
(:class:`Variant`, :func:`variants_of`)."""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import attrs

from ...config import ConfigError
from ...plugins import PluginError
from ...store import RunStore
from ..compare import variant_of
from ..pipeline import analyze, stored
from ..results import Analysis
from ..tournament import AnalysisError
from .page import Written, esc, note


@attrs.frozen
class RunAnalysis:
    """A run's analysis for the report, or why it has none.

    Attributes:
        analysis: the stored analysis, or a fresh one; None when the run cannot be analysed.
        error: why not (one line); None with an analysis.
    """

    analysis: Analysis | None
    error: str | None = None


def load_analysis(store: RunStore, say: Callable[[str], None], play: dict[str, Any]
                  ) -> RunAnalysis:
    """The stored analysis of a run, or a fresh one when it has none (or one this release
    cannot read); the error when the run cannot be analysed (e.g. a run of one generation
    without a tournament between generations of both sides), so that the rest of the report
    is still written."""

    found = stored(store)
    if found is not None:
        return RunAnalysis(found)
    say(f"report: analysing {store.path.parent} (the intergenerational tournament)")
    try:
        return RunAnalysis(analyze(store, **{k: v for k, v in play.items() if v is not None}))
    except (AnalysisError, ConfigError, PluginError) as exc:
        return RunAnalysis(None, str(exc))


def run_names(runs: Sequence[RunStore]) -> list[str]:
    """Short distinct labels: the run folders' names, or their paths when names repeat."""
    names = [s.path.parent.name for s in runs]
    if len(set(names)) < len(names):
        names = [str(s.path.parent) for s in runs]
    return names


@attrs.frozen
class Variant:
    """Runs of the report whose settings differ only in their seeds (the paper's replications,
    :func:`game.analysis.compare.variant_of`).

    Attributes:
        label: the settings that tell it from the other variants (``budget=60``), as
            ``game compare`` labels them; ``all runs`` when every run is of one variant.
        members: its runs' indices in :attr:`ReportContext.runs`, in order.
    """

    label: str
    members: tuple[int, ...]


def variants_of(stores: Sequence[RunStore]) -> tuple[Variant, ...]:
    """The variants of ``stores``, in the order of their first run."""
    configs: dict[str, dict[str, Any]] = {}
    members: dict[str, list[int]] = {}
    for k, store in enumerate(stores):
        key, config = variant_of(store.meta("config"))
        configs.setdefault(key, config)
        members.setdefault(key, []).append(k)
    keys = list(configs)
    if len(keys) == 1:
        return (Variant("all runs", tuple(members[keys[0]])),)
    differing = sorted({field for a, b in itertools.combinations(keys, 2)
                        for field in {*configs[a], *configs[b]}
                        if configs[a].get(field) != configs[b].get(field)})
    return tuple(Variant(", ".join(f"{f}={configs[key].get(f)}" for f in differing) or key,
                         tuple(members[key])) for key in keys)


@attrs.frozen
class ReportContext:
    """Everything a section of the report reads, and where it writes.

    Attributes:
        page: the page's path; its images and videos go beside it.
        store: the run reported.
        compared: the other runs (``--compare``), in order.
        analyses: every run's analysis, this run's first, then ``compared``'s.
        names: every run's short name, likewise.
        videos: how many duels of the last tournament to replay (0: none).
        executor: how duels are played (a missing analysis, the round-robin).
        workers: worker processes for ``executor``.
        reporter: a :class:`game.evaluation.Reporter` for those duels' progress, or None.
        say: called with a line of text before each slow step.
        written: the files written into the folder (for the manifest).
    """

    page: Path
    store: RunStore
    compared: tuple[RunStore, ...]
    analyses: tuple[RunAnalysis, ...]
    names: tuple[str, ...]
    videos: int = 3
    executor: str = "serial"
    workers: int | None = None
    reporter: Any = None
    say: Callable[[str], None] = lambda message: None
    written: Written = attrs.field(default=attrs.Factory(
        lambda self: Written(self.page.parent), takes_self=True))

    @staticmethod
    def build(store: RunStore, page: Path, compared: Sequence[RunStore] = (), *,
              videos: int = 3, executor: str = "serial", workers: int | None = None,
              reporter: Any = None, say: Callable[[str], None] | None = None,
              written: Written | None = None) -> ReportContext:
        """The context of a report of ``store`` (and ``compared``) into ``page``: each run's
        analysis is read, or made (see :func:`load_analysis`)."""
        say = say or (lambda message: None)
        runs = [store, *compared]
        play = {"executor": executor, "workers": workers, "reporter": reporter}
        return ReportContext(page, store, tuple(compared),
                             tuple(load_analysis(s, say, play) for s in runs),
                             tuple(run_names(runs)), videos, executor, workers, reporter, say,
                             written or Written(page.parent))

    @property
    def folder(self) -> Path:
        """The page's folder."""
        return self.page.parent

    @property
    def runs(self) -> tuple[RunStore, ...]:
        """Every run: this one, then the compared ones."""
        return (self.store, *self.compared)

    @property
    def variants(self) -> tuple[Variant, ...]:
        """The runs' variants (runs whose settings differ only in the seed), in the order of
        their first run."""
        return variants_of(self.runs)

    @property
    def replicated(self) -> bool:
        """True when runs are compared and some variant has more than one run: the measure
        plots then draw each variant's median and min-max band over its runs."""
        return len(self.runs) > 1 and any(len(v.members) > 1 for v in self.variants)

    @property
    def analysis(self) -> Analysis | None:
        """This run's analysis; None when it cannot be analysed here (see :meth:`missing`)."""
        return self.analyses[0].analysis

    @property
    def play(self) -> dict[str, Any]:
        """The options given of how duels are played (``executor``, ``workers``,
        ``reporter``), for :func:`~game.analysis.analyze` and
        :func:`~game.analysis.compare.compare`."""
        given = {"executor": self.executor, "workers": self.workers, "reporter": self.reporter}
        return {k: v for k, v in given.items() if v is not None}

    def missing(self) -> str:
        """The note a section of the analysis' measures shows when this run has no analysis:
        why, and what to do."""
        return note("Not available: this run cannot be analysed here ("
                    f"{esc(self.analyses[0].error)}). A stored analysis is reused: run "
                    "<code>game analyze</code> with the options it needs, then the report.")
