"""``game study report DIR``: a study's page, figures, tables and findings.

Writes into ``DIR/report/``: ``index.html`` (self-contained: relative links only, no script,
nothing from the network), every figure as PNG and SVG, every plotted table as CSV, and
``findings.json``: for each comparison the paper makes, the numbers behind it, named so that
a reader finds the paper's sentence it answers (:data:`FINDINGS_SCHEMA`). The sections are
the study's own list; a section that fails shows its one-line error on the page (and in
``findings.json``'s ``errors``), and the others are still written. Runs that are missing,
unfinished or failed are listed, and the sections use the finished, analysed ones.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from .._version import __version__
from ..analysis.pipeline import stored
from ..analysis.replay import EXTRA_HINT
from ..analysis.report.page import (
    Section,
    Written,
    document,
    esc,
    note,
    remove_listed,
    write_manifest,
    write_text,
)
from ..errors import GameError, ReportError, StoreError, one_line
from ..store import FILENAME, RunStore
from .context import StudyContext, StudyRun, _jsonable
from .model import Study
from .runner import load_study, read_study_file

#: what ``findings.json`` holds (checked by the tests): top-level keys, and each finding's
FINDINGS_SCHEMA = {
    "top": ("study", "scale", "plugin", "written_by", "created", "paper", "notes", "runs",
            "findings", "errors"),
    "run": ("folder", "arm", "matchup", "seed", "status", "error"),
    "finding": ("section", "paper", "claim", "values"),
}


def open_runs(study: Study, scale: str, seeds: int, root: Path) -> list[StudyRun]:
    """Every run of the study at ``scale`` as the report sees it (read-only stores)."""
    runs = []
    for spec in study.runs(scale, seeds):
        path = root / "runs" / spec.folder
        if not (path / FILENAME).exists():
            runs.append(StudyRun(spec, path, None, None, "missing",
                                 "not run yet: run `game study run` again"))
            continue
        try:
            store = RunStore.open(path, mode="read")
        except GameError as exc:
            runs.append(StudyRun(spec, path, None, None, "failed", one_line(exc)))
            continue
        finished = store.meta_or("status", None) == "done"
        analysis = stored(store) if finished else None
        if not finished:
            runs.append(StudyRun(spec, path, store, None, "running",
                                 "unfinished: `game study run` continues it"))
        elif analysis is None:
            runs.append(StudyRun(spec, path, store, None, "running",
                                 "not analysed: `game study run` analyses it"))
        else:
            runs.append(StudyRun(spec, path, store, analysis, "done"))
    return runs


def build_study_report(root: str | Path, *, executor: str = "serial",
                       workers: int | None = None,
                       executor_options: dict[str, Any] | None = None, reporter: Any = None,
                       say: Callable[[str], None] | None = None) -> Path:
    """Write the report of the study in ``root`` and return its page's path.

    Raises:
        ReportError, StoreError: no study in ``root``, missing report extra, an unusable
            folder (one line; nothing written).
        ConfigError: the study it names is not installed.
    """
    try:
        from matplotlib.figure import Figure  # noqa: F401
    except ImportError:
        raise ReportError(f"game study report needs matplotlib; {EXTRA_HINT}") from None
    root = Path(root)
    found = read_study_file(root)
    if found is None:
        raise StoreError(f"{root} holds no study (no study.json): make one with "
                         "`game study run NAME --out DIR`")
    study = load_study(found["study"])
    scale = found["scale"]
    study.scale(scale)
    say = say or (lambda line: None)
    folder = root / "report"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReportError(f"cannot create {folder}: {exc.strerror}") from None
    remove_listed(folder)
    written = Written(folder)
    runs = open_runs(study, scale, int(found["seeds"]), root)
    ctx = StudyContext(study, scale, root, folder, runs, executor, workers,
                       dict(executor_options or {}), reporter, say, written)
    errors: dict[str, str] = {}
    try:
        sections = []
        for section in study.sections:
            name = getattr(section, "__name__", repr(section))
            say(f"study report: {name}")
            try:
                made = section(ctx)
            except (KeyboardInterrupt, SystemExit):
                raise
            except Exception as exc:  # one section's failure: the rest of the report is kept
                line = f"{type(exc).__name__}: {one_line(exc)}"
                errors[name] = line
                made = Section(name.replace("_", "-"), name.replace("_", " "),
                               note(f'<span class="warn">This section failed:</span> '
                                    f"{esc(line)}"))
            if made is not None:
                sections.append(made)
        path = folder / written.add("index.html")
        write_text(path, study_page(study, scale, sections))
        write_text(folder / written.add("findings.json"),
                   json.dumps(findings(ctx, errors), indent=1) + "\n")
    finally:
        write_manifest(folder, written.names)
        for r in runs:
            if r.store is not None:
                r.store.close()
    return path


def findings(ctx: StudyContext, errors: dict[str, str]) -> dict[str, Any]:
    """``findings.json``'s content (:data:`FINDINGS_SCHEMA`)."""
    study = ctx.study
    return _jsonable({
        "study": study.name, "scale": ctx.scale, "plugin": study.plugin,
        "written_by": f"game study report (game-core {__version__})",
        "created": time.strftime("%Y-%m-%dT%H:%M:%S"), "paper": study.paper,
        "notes": list(study.notes),
        "runs": [{"folder": r.name, "arm": r.arm.name, "matchup": r.matchup.name,
                  "seed": r.spec.seed, "status": r.status, "error": r.error}
                 for r in ctx.runs],
        "findings": ctx.findings,
        "errors": errors,
    })


def study_page(study: Study, scale: str, sections: Sequence[Section]) -> str:
    """The whole page: a header with the title and a link to each section, the sections in
    order, a footer."""
    return document(f"GAME study: {study.name} (scale {scale})", sections,
                    "from the study's run stores; the numbers are in findings.json")
