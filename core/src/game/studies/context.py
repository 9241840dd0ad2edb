"""What every section of a study's report reads, and how it writes: :class:`StudyContext`.

A section is a function of the context that returns a
:class:`~game.analysis.report.page.Section` (anchor, title, HTML) or None. It draws with
:meth:`StudyContext.figure` (every figure as PNG **and** SVG), tables with
:meth:`StudyContext.table` (an HTML table and the same rows as CSV), and records the numbers
behind each of the paper's claims with :meth:`StudyContext.finding` (``findings.json``).
Anything a section computes that plays duels goes through :meth:`StudyContext.cached`, so a
second report reuses it.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from ..analysis.report.page import Written, esc, img, write_text
from ..analysis.results import Analysis
from ..model import digest
from ..store import RunStore
from .model import ONLY, Arm, RunSpec, Scale, Study, StudyMatchup


@attrs.define
class StudyRun:
    """One run of the study as the report sees it.

    Attributes:
        spec: the arm, match-up and seed.
        path: its run directory.
        store: its store, open read-only; None when it is missing or unreadable.
        analysis: its stored analysis; None without one.
        status: ``done``, ``running`` (interrupted: resume with ``game study run``),
            ``missing`` or ``failed``.
        error: why it is not usable (one line), or None.
    """

    spec: RunSpec
    path: Path
    store: RunStore | None
    analysis: Analysis | None
    status: str
    error: str | None = None

    @property
    def arm(self) -> Arm:
        return self.spec.arm

    @property
    def matchup(self) -> StudyMatchup:
        return self.spec.matchup

    @property
    def name(self) -> str:
        """Its folder name (distinct within the study)."""
        return self.spec.folder

    @property
    def reader(self) -> RunStore:
        """Its store (read-only), for a usable run (:attr:`usable`)."""
        if self.store is None:
            raise ValueError(f"run {self.name} has no store ({self.error})")
        return self.store

    @property
    def usable(self) -> bool:
        """Finished and analysed."""
        return self.store is not None and self.analysis is not None


@attrs.define
class StudyContext:
    """Everything a section of a study's report reads, and where it writes.

    Attributes:
        study: the study.
        scale: the scale's name; ``options`` holds its knobs.
        root: the study's directory (``game study run --out``).
        folder: the report's folder (``root/report``).
        runs: every run of the study at this scale, in :meth:`Study.runs` order.
        executor, workers, executor_options: how duels a section plays are evaluated.
        reporter: a :class:`game.evaluation.Reporter` for their progress, or None.
        say: called with a line of text before each slow step.
        written: the files written into the folder (for the manifest).
        findings: what :meth:`finding` recorded, by id.
    """

    study: Study
    scale: str
    root: Path
    folder: Path
    runs: list[StudyRun]
    executor: str = "serial"
    workers: int | None = None
    executor_options: dict[str, Any] = attrs.Factory(dict)
    reporter: Any = None
    say: Callable[[str], None] = lambda message: None
    written: Written = attrs.field(default=attrs.Factory(
        lambda self: Written(self.folder), takes_self=True))
    findings: dict[str, dict[str, Any]] = attrs.Factory(dict)

    # -- what the study holds -----------------------------------------------------------------

    @property
    def options(self) -> dict[str, Any]:
        """The scale's options (``top``, ``robustness_seed``, a section's own knobs)."""
        return dict(self.scale_spec.options)

    @property
    def scale_spec(self) -> Scale:
        return self.study.scales[self.scale]

    @property
    def problems(self) -> tuple[StudyMatchup, ...]:
        """The study's match-ups (one unnamed one when it has none)."""
        return self.study.problems

    def usable(self, matchup: StudyMatchup | None = None, arm: Arm | str | None = None
               ) -> list[StudyRun]:
        """The finished, analysed runs, of one match-up and one arm when given."""
        name = arm.name if isinstance(arm, Arm) else arm
        return [r for r in self.runs if r.usable
                and (matchup is None or r.matchup.name == matchup.name)
                and (name is None or r.arm.name == name)]

    def by_arm(self, matchup: StudyMatchup = ONLY) -> dict[str, list[StudyRun]]:
        """The usable runs of a match-up, by arm name, in the study's arm order (an arm
        without any is left out)."""
        out: dict[str, list[StudyRun]] = {}
        for arm in self.study.arms:
            runs = self.usable(matchup, arm)
            if runs:
                out[arm.name] = runs
        return out

    def title(self, matchup: StudyMatchup, text: str) -> str:
        """``text`` for a match-up: ``"text (Warrior vs Warlock)"``, or ``text`` alone."""
        return f"{text} ({matchup.title})" if matchup.name else text

    def slug(self, matchup: StudyMatchup, name: str) -> str:
        """A file stem for a match-up's figure: ``name`` or ``name--MATCHUP``."""
        return f"{name}--{matchup.name}" if matchup.name else name

    # -- writing ------------------------------------------------------------------------------

    def figure(self, fig: Any, name: str, alt: str) -> str:
        """Save a matplotlib figure as ``name.png`` and ``name.svg`` in the report's folder;
        the HTML that shows the PNG and links both."""
        for suffix in (".png", ".svg"):
            fig.savefig(self.folder / self.written.add(name + suffix), dpi=100)
        return (img(name + ".png", alt)
                + f'<p class="note">Figure: <a href="{esc(name)}.png">PNG</a> · '
                f'<a href="{esc(name)}.svg">SVG</a></p>')

    def csv(self, name: str, header: Sequence[str], rows: Sequence[Sequence[Any]]) -> str:
        """Write ``name.csv`` (header and rows); its file name."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(header)
        for row in rows:
            writer.writerow(["" if v is None else v for v in row])
        write_text(self.folder / self.written.add(name + ".csv"), buf.getvalue())
        return name + ".csv"

    def table(self, name: str, header: Sequence[str], rows: Sequence[Sequence[Any]],
              fmt: Callable[[Any], str] | None = None) -> str:
        """An HTML table of ``rows`` (every value escaped, numbers through ``fmt``, default
        3 significant digits) and the same rows in ``name.csv``, linked below it."""
        file = self.csv(name, header, rows)
        fmt = fmt or _fmt
        head = "".join(f"<th>{esc(h)}</th>" for h in header)
        body = "".join("<tr>" + "".join(f"<td>{fmt(v)}</td>" for v in row) + "</tr>"
                       for row in rows)
        return (f"<table><tr>{head}</tr>{body}</table>"
                f'<p class="note">Table: <a href="{esc(file)}">CSV</a></p>')

    def finding(self, id: str, *, paper: str, values: Any, section: str = "",
                claim: str = "") -> None:
        """Record the numbers behind one of the paper's comparisons in ``findings.json``.

        Args:
            id: a stable dotted name (``coverage.final``, ``elo.top10.mann_whitney``).
            paper: where the paper says it (figure, table or section, and its sentence).
            values: the numbers (JSON-serialisable: dicts, lists, numbers, strings).
            section: the report section (anchor) that shows them.
            claim: what the paper claims, in its words, when ``paper`` is only a reference.
        """
        self.findings[id] = {"section": section, "paper": paper, "claim": claim,
                             "values": _jsonable(values)}

    def cached(self, key: str, inputs: Any, compute: Callable[[], Any]) -> Any:
        """``compute()``'s JSON value, kept in ``root/cache/KEY.json`` with the digest of
        ``inputs``; a later report with the same inputs reads it instead of computing it
        again (a cache that does not parse, or of other inputs, is recomputed)."""
        folder = self.root / "cache"
        path = folder / f"{key}.json"
        stamp = digest(_jsonable(inputs))
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
            if isinstance(data, dict) and data.get("inputs") == stamp and "value" in data:
                return data["value"]
        except (OSError, ValueError):
            pass
        value = _jsonable(compute())
        folder.mkdir(parents=True, exist_ok=True)
        write_text(path, json.dumps({"inputs": stamp, "value": value}) + "\n")
        return value


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return esc(f"{value:.3g}") if abs(value) < 1e4 else esc(f"{value:.0f}")
    return esc(value)


def _jsonable(value: Any) -> Any:
    """``value`` with numpy scalars and arrays, tuples and non-string keys made JSON's."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if np.isfinite(v) else None
    return value
