"""``game report``: one self-contained HTML page of a run, with matplotlib plots and duel videos.

The page (default ``DIR/report/index.html``) and everything it shows sit in one folder and
are linked by file name only, so the folder can be copied, zipped or served anywhere; it
loads nothing from the network and runs no script. Every value read from the run store is
escaped, and the folder's ``report-manifest.json`` lists the files the report wrote: the next
report into the folder removes those, and nothing a user put there (:mod:`.page` keeps these
rules).

The page is :data:`SECTIONS`, in order: each is a function of the :class:`ReportContext`
(the runs, their analyses, the options) that returns a :class:`Section` (anchor, title,
HTML), or None when it has nothing to show (the comparison without ``--compare``). Each
section's module says what it shows: :mod:`.run`, :mod:`.elo`, :mod:`.generations`,
:mod:`.coverage`, :mod:`.novelty`, :mod:`.pca`, :mod:`.archive`, :mod:`.lineage`,
:mod:`.duels`, :mod:`.compare`. Adding a section is one module and one line in
:data:`SECTIONS`.

Every figure is written as PNG (shown) and SVG, and the numbers it plots as CSV, all linked
under it: the per-generation curves one row per run, side and generation (:mod:`.curves`),
the scatter its points, the heat maps their cells. With ``--compare``, runs whose settings
differ only in the seed form a variant (:func:`game.analysis.compare.variant_of`); when a
variant has more than one run, the measure plots draw per variant the median over its runs
and the band between their min and max, as the paper draws replications.

A plugin adds sections with the ``register_report_sections`` hook:
``register(name, section, help="")``, where ``section`` is a function of the
:class:`ReportContext` returning a :class:`Section` or None (as the core's). They follow the
core's, in the order of their names (:func:`plugin_sections`); one that raises shows a note
naming it and its error in one line, and the rest of the report is still written.

The numbers come from :func:`game.analysis.analyze`; a run that has not been analysed yet is
analysed first (serially, unless told otherwise).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ...errors import ReportError, one_line
from ...plugins import registry
from ...store import RunStore
from ..replay import EXTRA_HINT
from .archive import archive_section
from .compare import compare_section
from .context import ReportContext
from .coverage import coverage_section
from .duels import duels_section
from .elo import elo_section
from .generations import generations_section
from .lineage import lineage_section
from .novelty import novelty_section
from .page import (
    MANIFEST,
    Section,
    Written,
    esc,
    listed_files,
    note,
    page,
    page_path,
    remove_listed,
    write_manifest,
    write_text,
)
from .pairs import pairs_section
from .pca import pca_section
from .run import run_section

__all__ = ["MANIFEST", "SECTIONS", "ReportContext", "ReportError", "Section", "build_report",
           "listed_files", "page_path", "plugin_sections", "remove_listed"]

#: the page's sections, in the order it shows them
SECTIONS: list[Callable[[ReportContext], Section | None]] = [
    run_section,
    elo_section,
    generations_section,
    coverage_section,
    novelty_section,
    pairs_section,
    pca_section,
    archive_section,
    lineage_section,
    duels_section,
    compare_section,
]


def plugin_sections(ctx: ReportContext) -> list[Section]:
    """The sections plugins registered (``register_report_sections``), in the order of their
    names, each made for ``ctx``; one that raises, or returns something else than a
    :class:`Section` or None, becomes a section with a note that names it and says why."""
    reg = registry()
    made = []
    for name in reg.names("report_sections"):
        label = reg.label("report_sections", name)
        try:
            section = reg.get("report_sections", name).factory(ctx)
            if section is not None and not isinstance(section, Section):
                raise TypeError(f"it returned {type(section).__name__}, not a Section or None")
        except Exception as exc:  # noqa: BLE001 - a plugin's bug must not cost the report
            made.append(Section(f"plugin-{name}", name, note(
                f"The {esc(label)} failed: {esc(type(exc).__name__)}: {esc(one_line(exc))}")))
            continue
        if section is not None:
            made.append(section)
    return made


def build_report(store: RunStore, out: str | Path | None = None,
                 compare: Sequence[RunStore] = (), *, videos: int = 3,
                 executor: str = "serial", workers: int | None = None,
                 reporter: Any = None, progress: Callable[[str], None] | None = None) -> Path:
    """Write the HTML report of a run and return the page's path.

    Args:
        store: the run.
        out: the page (``FILE.html``) or its folder; default ``DIR/report/index.html``.
        compare: stores of other runs to plot beside this one.
        videos: how many duels of the last tournament to replay as GIFs (0: none).
        executor, workers: how duels are played when a run must be analysed first, and
            for the round-robin between runs (``compare``).
        reporter: a :class:`game.evaluation.Reporter` for the progress of those duels.
        progress: called with a line of text before each slow step.

    Returns:
        The path of the page; its figures (PNG and SVG), their numbers (CSV) and videos (GIF)
        are beside it, and its manifest :data:`MANIFEST`, which lists every file the report
        wrote. The files an earlier report's manifest lists are removed first (plain files
        inside the folder, ending in .html, .htm, .png, .svg, .csv or .gif); nothing else in
        the folder is touched.

    Raises:
        ReportError: missing report extra, unusable output path.
        AnalysisError, ConfigError: a run that cannot be analysed here.
    """
    try:
        from matplotlib.figure import Figure  # noqa: F401
    except ImportError:
        raise ReportError(f"game report needs matplotlib; {EXTRA_HINT}") from None
    path = page_path(store, out)
    folder = path.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReportError(f"cannot create {folder}: {exc.strerror}") from None
    remove_listed(folder)  # what an earlier report wrote here (e.g. more videos), nothing else
    written = Written(folder)
    try:
        ctx = ReportContext.build(store, path, compare, videos=videos, executor=executor,
                                  workers=workers, reporter=reporter, say=progress,
                                  written=written)
        sections = [s for s in (section(ctx) for section in SECTIONS) if s is not None]
        sections += plugin_sections(ctx)
        written.add(path.name)
        write_text(path, page(store, sections))
    finally:
        write_manifest(folder, written.names)
    return path
