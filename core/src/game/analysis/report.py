"""``game report``: one self-contained HTML page of a run, with matplotlib plots and duel videos.

The page (default ``DIR/report/index.html``) and everything it shows sit in one folder and
are linked by file name only, so the folder can be copied, zipped or served anywhere; it
loads nothing from the network and runs no script. Every value read from the run store is
escaped (:func:`esc`, :func:`num`), so a crafted store cannot add markup. The folder's
``report-manifest.json`` lists the files the report wrote: the next report into the folder
removes those, and nothing a user put there. Sections, in order:

1. **Run**: settings, plugin versions, and a table per generation (``game show``'s numbers).
2. **Elo**: the mean Elo of each generation's tasks per side (intergenerational tournament).
3. **Coverage and QD-score** per generation and side on the analysis grid (2-D PCA of the
   tournament behaviours, or the raw 2-D descriptor).
4. **Open-endedness**: the share of new ranking vectors per generation; solution size (and
   behavioural complexity when the domain reports actions).
5. **Behaviour space**: the tournament's 2-D points coloured by each side's fitness.
6. **Archive** (2-D descriptors): the last generation of each side's elites, binned on the
   descriptor, coloured by the best fitness of each bin.
7. **Lineage**: the ancestry of the best final task (highest Elo) back to its random
   origins, and the genomes along its line of first parents.
8. **Duels**: GIFs of the last tournament's best duel for Red, best for Blue and most even
   duel, re-simulated by :mod:`.replay`, with stored and replayed fitness.
9. **Comparison** (with ``--compare``): the other runs' curves beside this one's, and a table.

The numbers come from :func:`game.analysis.analyze`; a run that has not been analysed yet is
analysed first (serially). Plots use matplotlib's Agg renderer through ``Figure`` objects,
never pyplot, so building a report changes no global matplotlib state.
"""

from __future__ import annotations

import html
import json
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._version import __version__
from ..components import frame_timesteps
from ..config import ConfigError
from ..errors import ReportError  # noqa: F401 (re-exported)
from ..model import BLUE, RED
from ..plugins import PluginError
from ..rows import DuelRow
from ..store import RunStore
from ..summary import summarise
from . import AnalysisError, analyze, stored, tournament_points
from .compare import compare
from .lineage import ancestry
from .replay import EXTRA_HINT, Replayer, ReplayError, upscale, write_video

SIDE_COLOURS = {RED: "#c62828", BLUE: "#1f4fb4"}
MAX_GIF_FRAMES = 120  # longer duels are sampled at this many evenly spaced steps
GIF_MIN_SIZE = 192  # small frames are enlarged (nearest pixel) to at least this many pixels
GIF_SECONDS = 3.0  # a duel's GIF lasts about this long
LINE_ROWS = 24  # rows of the lineage table before the middle is elided
ARCHIVE_BINS = 20
#: the manifest a report writes beside its page: the files it wrote, the only ones the next
#: report into the same folder removes
MANIFEST = "report-manifest.json"
OWN_SUFFIXES = (".html", ".htm", ".png", ".gif")
MAX_MANIFEST_BYTES = 1 << 20



def page_path(store: RunStore, out: str | Path | None) -> Path:
    """Where the page goes: ``out`` when it names an ``.html`` file, ``out/index.html`` when
    it names a folder, ``DIR/report/index.html`` when it is None."""
    if out is None:
        return store.path.parent / "report" / "index.html"
    out = Path(out)
    if out.suffix.lower() in (".html", ".htm"):
        return out
    if out.exists() and not out.is_dir():
        raise ReportError(f"--out {out} is a file that is not .html; give a folder or FILE.html")
    return out / "index.html"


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
        reporter: a :class:`game.coevolution.Reporter` for the progress of those duels.
        progress: called with a line of text before each slow step.

    Returns:
        The path of the page; its images (PNG) and videos (GIF) are beside it, and its
        manifest :data:`MANIFEST`, which lists every file the report wrote. The files an
        earlier report's manifest lists are removed first (plain files inside the folder,
        ending in .html, .htm, .png or .gif); nothing else in the folder is touched.

    Raises:
        ReportError: missing report extra, unusable output path.
        AnalysisError, ConfigError: a run that cannot be analysed here.
    """
    say = progress or (lambda message: None)
    try:
        from matplotlib.figure import Figure  # noqa: F401
    except ImportError:
        raise ReportError(f"game report needs matplotlib; {EXTRA_HINT}") from None
    page = page_path(store, out)
    folder = page.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ReportError(f"cannot create {folder}: {exc.strerror}") from None
    remove_listed(folder)  # what an earlier report wrote here (e.g. more videos), nothing else
    _WRITTEN[folder] = []
    try:
        _write_page(store, page, compare, videos, {"executor": executor, "workers": workers,
                                                   "reporter": reporter}, say)
    finally:
        _write_manifest(folder, _WRITTEN.pop(folder))
    return page


def _write_page(store: RunStore, page: Path, compare: Sequence[RunStore], videos: int,
                play: dict[str, Any], say: Callable[[str], None]) -> None:
    """Write the page and its images into ``page``'s folder (see :func:`build_report`)."""
    folder = page.parent
    runs = [store, *compare]
    analyses = [_analysis(s, say, play) for s in runs]
    names = _run_names(runs)
    sections: list[tuple[str, str, str]] = []  # (anchor, title, html)
    sections.append(("run", "Run", _run_section(store)))
    measures = (("elo", "Elo"), ("coverage", "Coverage and QD-score"),
                ("novelty", "Open-endedness and size"), ("pca", "Behaviour space"))
    if "error" in analyses[0]:
        why = _note("Not available: this run cannot be analysed here ("
                    f"{esc(analyses[0]['error'])}). A stored analysis is reused: run "
                    "<code>game analyze</code> with the options it needs, then the report.")
        sections.extend((anchor, title, why) for anchor, title in measures)
    else:
        say("report: plots")
        made = (_elo_section(folder, analyses, names),
                _coverage_section(folder, analyses, names),
                _novelty_section(folder, analyses, names),
                _pca_section(folder, store, analyses[0]))
        sections.extend((a, t, m) for (a, t), m in zip(measures, made, strict=True))
    sections.append(("archive", "Archive", _archive_section(folder, store)))
    say("report: lineage")
    sections.append(("lineage", "Lineage",
                     _lineage_section(folder, store, analyses[0])))
    say("report: replaying duels")
    sections.append(("duels", "Duels", _duels_section(folder, store, videos)))
    if compare:
        say("report: comparing runs (round-robin of their best solutions)")
        sections.append(("compare", "Comparison",
                         _compare_section(folder, runs, analyses, names, play)))
    _wrote(folder, page.name)
    _write_text(page, _page(store, sections))


# -- what a report wrote: its manifest -------------------------------------------------------

_WRITTEN: dict[Path, list[str]] = {}  # folder -> names written by the report being built there


def _wrote(folder: Path, name: str) -> str:
    """Note that the report being built in ``folder`` writes ``name`` there; ``name``. A link
    of that name is removed first, so that the file is written in the folder, never through
    the link to its target."""
    names = _WRITTEN.get(folder)
    if names is not None and name not in names:
        names.append(name)
    if (folder / name).is_symlink():
        (folder / name).unlink()
    return name


def _write_text(path: Path, text: str) -> None:
    """Write ``path`` through a temporary file renamed over it: a link found at ``path`` is
    replaced, never written through (its target is left as it was)."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.unlink(missing_ok=True)
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)


def _write_manifest(folder: Path, names: list[str]) -> None:
    try:
        _write_text(folder / MANIFEST, json.dumps(
            {"written_by": f"game report (game-core {__version__})", "files": names},
            indent=1) + "\n")
    except OSError:
        pass  # the page could not be written either: that error is the one to show


def _own_name(name: Any) -> bool:
    """True for a name a report may have written: a plain file name (no folder, no ``..``,
    not absolute) ending in one of :data:`OWN_SUFFIXES`."""
    return (isinstance(name, str) and name not in ("", ".", "..", MANIFEST)
            and not any(c in name for c in "/\\\0") and Path(name).name == name
            and not Path(name).is_absolute() and Path(name).suffix.lower() in OWN_SUFFIXES)


def listed_files(folder: Path) -> list[str]:
    """The names an earlier report listed in ``folder``'s manifest that it may have written
    (see :func:`_own_name`); none when there is no readable manifest."""
    path = folder / MANIFEST
    try:
        if path.is_symlink() or not path.is_file() or path.stat().st_size > MAX_MANIFEST_BYTES:
            return []
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return []
    files = data.get("files") if isinstance(data, dict) else None
    return [f for f in files if _own_name(f)] if isinstance(files, list) else []


def remove_listed(folder: Path) -> list[str]:
    """Remove the files an earlier report wrote into ``folder`` (its manifest lists them):
    only plain files directly inside ``folder``, never a link, a folder or anything else a
    user put there. Returns the names removed."""
    removed = []
    for name in listed_files(folder):
        path = folder / name
        if path.is_symlink() or not path.is_file() or path.parent.resolve() != folder.resolve():
            continue
        try:
            path.unlink()
        except OSError:
            continue  # it is overwritten below, or left as it was
        removed.append(name)
    return removed


# -- data ------------------------------------------------------------------------------------


def _analysis(store: RunStore, say: Callable[[str], None], play: dict[str, Any]
              ) -> dict[str, Any]:
    """The stored analysis of a run, or a fresh one when it has none; ``{"error": why}`` when
    the run cannot be analysed (e.g. a run of one generation has no tournament between
    generations of both sides), so that the rest of the report is still written."""

    found = stored(store)
    if isinstance(found, dict):
        return found
    say(f"report: analysing {store.path.parent} (the intergenerational tournament)")
    try:
        return analyze(store, **{k: v for k, v in play.items() if v is not None})
    except (AnalysisError, ConfigError, PluginError) as exc:
        return {"error": str(exc)}


def _run_names(runs: Sequence[RunStore]) -> list[str]:
    """Short distinct labels: the run folders' names, or their paths when names repeat."""
    names = [s.path.parent.name for s in runs]
    if len(set(names)) < len(names):
        names = [str(s.path.parent) for s in runs]
    return names


def _series(analysis: dict[str, Any], key: str, side: str) -> tuple[list[int], list[float]]:
    """A per-generation measure of one side as sorted (generations, values); what a crafted
    store holds instead of generations and numbers is left out, or NaN."""
    block = analysis.get(key)
    values = block.get(side) if isinstance(block, dict) else None
    if not isinstance(values, dict):
        return [], []
    by_gen = {g: v for g, v in ((_int(k), v) for k, v in values.items()) if g is not None}
    gens = sorted(by_gen)
    return gens, [_float(by_gen[g]) for g in gens]


def _int(value: Any) -> int | None:
    try:
        return int(value)
    except (TypeError, ValueError, OverflowError):
        return None


def _float(value: Any) -> float:
    """``value`` as a float; NaN for None or anything that is not a number."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        return np.nan
    return float(value)


def _dict(value: Any) -> dict[str, Any]:
    return value if isinstance(value, dict) else {}


def _last(analysis: dict[str, Any], key: str, side: str) -> float | None:
    gens, values = _series(analysis, key, side)
    return values[-1] if gens else None


# -- plots -----------------------------------------------------------------------------------


def _figure(width: float, height: float):
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=100, layout="constrained")


def _save(fig, folder: Path, name: str) -> str:
    fig.savefig(folder / _wrote(folder, name), dpi=100)
    return name


def _cmap(side: str):
    """The side's sequential colour map without its near-white end, so that the lowest values
    still show on a white background."""
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap

    base = colormaps["Reds" if side == RED else "Blues"]
    return ListedColormap(base(np.linspace(0.25, 1.0, 256)))


def _img(name: str, alt: str) -> str:
    return f'<img class="plot" src="{esc(name)}" alt="{esc(alt)}">'


def _note(text: str) -> str:
    return f'<p class="note">{text}</p>'


def esc(value: Any) -> str:
    """``value`` as HTML text (quotes too, so also inside an attribute). Every value a
    section reads from a run store goes into the page through here or :func:`num`."""
    return html.escape(str(value), quote=True)


def num(value: Any, fmt: str = "{}", missing: str = "&ndash;") -> str:
    """A number as HTML text, formatted with ``fmt`` (a :meth:`str.format` template);
    ``missing`` for None and NaN, and anything else (a crafted store's text) escaped."""
    if value is None:
        return missing
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        return esc(value)
    if not np.isfinite(value):
        return missing
    return esc(fmt.format(value))


def _measure_plot(folder: Path, name: str, analyses: list[dict[str, Any]], names: list[str],
                  keys: list[tuple[str, str]]) -> str | None:
    """Plot per-generation measures ``keys`` ((key, label), ...): one panel per measure with
    both sides for one run; one row per measure and a column per side when comparing."""
    keys = [(k, label) for k, label in keys
            if any(_series(a, k, s)[0] for a in analyses for s in (RED, BLUE))]
    if not keys:
        return None
    if len(analyses) == 1:
        fig = _figure(4.2 * len(keys), 3.2)
        axes = np.atleast_1d(fig.subplots(1, len(keys)))
        for ax, (key, label) in zip(axes, keys, strict=True):
            for side in (RED, BLUE):
                gens, values = _series(analyses[0], key, side)
                if gens:
                    ax.plot(gens, values, "o-", color=SIDE_COLOURS[side], label=side.capitalize())
            ax.set(xlabel="generation", ylabel=label, title=label)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
    else:
        fig = _figure(9.0, 3.0 * len(keys))
        axes = np.atleast_2d(fig.subplots(len(keys), 2, squeeze=False))
        for row, (key, label) in enumerate(keys):
            for col, side in enumerate((RED, BLUE)):
                ax = axes[row, col]
                for i, (analysis, run) in enumerate(zip(analyses, names, strict=True)):
                    gens, values = _series(analysis, key, side)
                    if gens:
                        ax.plot(gens, values, "o-", color=f"C{i}", label=run,
                                linewidth=2.2 if i == 0 else 1.4)
                ax.set(xlabel="generation", ylabel=label, title=f"{label}: {side.capitalize()}")
                ax.grid(alpha=0.3)
                ax.legend(fontsize=7)
    for ax in fig.axes:
        ax.xaxis.get_major_locator().set_params(integer=True)
    return _save(fig, folder, name)


def _elo_section(folder: Path, analyses: list[dict[str, Any]], names: list[str]) -> str:
    name = _measure_plot(folder, "elo.png", analyses, names, [("elo", "mean Elo")])
    if name is None:
        return _note("No Elo ratings: the analysis has no generation of either side.")
    a = analyses[0]
    played = ""
    if a.get("duels") is not None:
        played = f" ({num(a['duels'], '{:,}')} duels, {num(a.get('invalid_duels', 0), '{:,}')} " \
                 "invalid)"
    return (_img(name, "Elo per generation and side")
            + _note("Mean Elo rating of each generation's tasks in the intergenerational "
                    f"tournament{played}: every task of the analysed generations of one side "
                    "against every task of the other's. A side that keeps improving rises; "
                    "ratings are relative to this tournament, mean 1500.")
            + _measure_table(analyses[0], [("elo", "Elo", "{:.0f}")]))


def _coverage_section(folder: Path, analyses: list[dict[str, Any]], names: list[str]) -> str:
    name = _measure_plot(folder, "coverage.png", analyses, names,
                         [("coverage", "coverage"), ("qd_score", "QD-score"),
                          ("coverage_cumulative", "cumulative coverage"),
                          ("qd_score_cumulative", "cumulative QD-score")])
    if name is None:
        return _note("No coverage: the tournament has no valid duel with a behaviour.")
    grid = _dict(analyses[0].get("grid"))
    if "bin_size" in grid:
        # an analysis without "plane" is older than min-max binning: it binned raw values
        plane = ("raw 2-D descriptor" if grid.get("plane", "raw") == "raw" else
                 "2-D descriptor's plane, min&ndash;max normalised")
        where = (f"square cells of side {num(grid['bin_size'], '{:g}')} on the {plane} "
                 "(it is 2-D, so no PCA is needed)")
    else:
        bins = num(grid.get("bins", 100))
        where = (f"a {bins}&times;{bins} grid over the 2-D PCA of all tournament behaviours, "
                 "min&ndash;max scaled")
    return (_img(name, "coverage and QD-score per generation")
            + _note(f"Each generation's tournament duels placed on {where}; coverage is the "
                    "share of cells holding a duel of the side's "
                    "generation, QD-score the sum over cells of the side's best score there "
                    "(the domain's score of a duel, in [0, 1]) divided by the number of cells; "
                    "cumulative: over the side's generations up to each.")
            + _measure_table(analyses[0], [("coverage", "coverage", "{:.3f}"),
                                           ("qd_score", "QD-score", "{:.3f}"),
                                           ("coverage_cumulative", "cumulative coverage",
                                            "{:.3f}"),
                                           ("qd_score_cumulative", "cumulative QD-score",
                                            "{:.3f}")]))


def _novelty_section(folder: Path, analyses: list[dict[str, Any]], names: list[str]) -> str:
    keys = [("novelty", "new ranking vectors"), ("size", "solution size")]
    if any(a.get("complexity") for a in analyses):
        keys.append(("complexity", "behavioural complexity"))
    name = _measure_plot(folder, "novelty.png", analyses, names, keys)
    if name is None:
        return _note("No open-endedness measures in the analysis.")
    text = ("Open-endedness: the share of a generation's tasks whose ranking of all opponents "
            "is new (not produced by any earlier generation of its side). Solution size is the "
            "domain's size of the tasks, averaged per generation.")
    if not analyses[0].get("complexity"):
        text += (" Behavioural complexity is not shown: the domain reports no action counts "
                 "(features <code>actions_red</code>, <code>actions_blue</code>).")
    return (_img(name, "open-endedness and size per generation") + _note(text)
            + _measure_table(analyses[0], [("novelty", "new rankings", "{:.2f}"),
                                           ("size", "size", "{:.2f}")]))


def _measure_table(analysis: dict[str, Any], cols: list[tuple[str, str, str]]) -> str:
    """An HTML table: one row per (side, generation), one column per measure."""
    rows = []
    for side in (RED, BLUE):
        series = {key: dict(zip(*_series(analysis, key, side), strict=True))
                  for key, _, _ in cols}
        gens = sorted({g for values in series.values() for g in values})
        for g in gens:
            cells = [f"<td>{num(series[key].get(g), fmt)}</td>" for key, _, fmt in cols]
            row = f'<tr><td>{esc(g)}</td><td class="{side}">{side}</td>{"".join(cells)}</tr>'
            rows.append((g, row))
    if not rows:
        return ""
    head = "".join(f"<th>{esc(label)}</th>" for _, label, _ in cols)
    body = "".join(r for _, r in sorted(rows, key=lambda x: x[0]))
    return (f'<details><summary>numbers</summary><table><tr><th>generation</th><th>side</th>'
            f"{head}</tr>{body}</table></details>")


def _pca_section(folder: Path, store: RunStore, analysis: dict[str, Any]) -> str:

    try:
        # one point per duel, or each side's own (a per-side descriptor)
        side_points = {side: tournament_points(store, side) for side in (RED, BLUE)}
    except AnalysisError as exc:
        return _note(f"No points: {esc(exc)}.")
    xy = side_points[RED]["xy"]
    if not len(xy):
        return _note("No valid duel with a behaviour in the tournament.")
    pca = analysis.get("pca")
    if pca:
        ratio = _dict(pca).get("explained_variance_ratio")
        ratio = [_float(v) for v in (ratio if isinstance(ratio, list) else [])] + [np.nan] * 2
        labels = [f"PC{i + 1} ({100 * ratio[i]:.0f}% of variance)" for i in range(2)]
        what = ("the 2-D PCA of the behaviours of every duel of the intergenerational "
                f"tournament (the two components explain {100 * ratio[0]:.0f}% and "
                f"{100 * ratio[1]:.0f}% of the variance), min&ndash;max scaled to [0, 1]")
    else:
        labels = ["descriptor 1", "descriptor 2"]
        raw = _dict(analysis.get("grid")).get("plane", "raw") == "raw"
        what = (("the raw 2-D descriptor" if raw else "the 2-D descriptor, min&ndash;max "
                 "normalised to [0, 1],") + " of every duel of the intergenerational tournament")
    per_side = bool(analysis.get("per_side"))
    if per_side:
        what += (", each side on its own half of the behaviour (a per-side descriptor"
                 + ("; one PCA per side, the shares of variance are Red's)" if pca else ")"))
    fig = _figure(10.0, 4.4)
    axes = fig.subplots(1, 2, sharex=not per_side, sharey=not per_side)
    size = float(np.clip(4000 / len(xy), 1.0, 25.0))
    for ax, side in zip(axes, (RED, BLUE), strict=True):
        points = side_points[side]
        xy = points["xy"]
        fitness = points[f"fitness_{side}"]
        order = np.argsort(fitness, kind="stable")  # best on top
        sc = ax.scatter(xy[order, 0], xy[order, 1], c=fitness[order], s=size, cmap=_cmap(side),
                        edgecolors="none", alpha=0.85)
        fig.colorbar(sc, ax=ax, label=f"{side.capitalize()}'s fitness")
        ax.set(xlabel=labels[0], ylabel=labels[1],
               title=f"coloured by {side.capitalize()}'s fitness")
        ax.set_aspect("equal" if pca else "auto")
    name = _save(fig, folder, "pca.png")
    return (_img(name, "tournament behaviours, coloured by fitness")
            + _note(f"{len(xy):,} duels on {what}. Dense regions are behaviours many duels "
                    "share; colour shows where each side does well."))


def _archive_section(folder: Path, store: RunStore) -> str:
    first = store.conn.execute("SELECT behaviour FROM elites LIMIT 1").fetchone()
    if first is None:
        return _note("No elites stored yet.")
    dim = len(store._unblob(first[0]))
    if dim != 2:
        return _note(f"The run's descriptor is {dim}-dimensional; the archive is drawn as a "
                     "heat map only for 2-D descriptors (its behaviour space is shown in "
                     "<a href=\"#pca\">Behaviour space</a>).")
    rows = store.generation_rows()
    last = {}
    for row in rows:
        if row.generation > 0 and store.elites(row.generation):
            last[row.side] = row.generation
    vecs = [store._unblob(b) for (b,) in store.conn.execute("SELECT behaviour FROM elites")]
    if len({len(v) for v in vecs}) > 1:
        raise store._damaged("elite behaviours have different lengths")
    every = np.stack(vecs).astype(np.float64)
    lo, hi = np.nanmin(every, axis=0), np.nanmax(every, axis=0)
    hi = np.where(hi > lo, hi, lo + 1.0)
    sides = [s for s in (RED, BLUE) if s in last]
    fig = _figure(4.8 * len(sides), 4.2)
    axes = np.atleast_1d(fig.subplots(1, len(sides)))
    texts = []
    for ax, side in zip(axes, sides, strict=True):
        g = last[side]
        elites = store.elites(g)
        b = np.stack([e.behaviour for e in elites]).astype(np.float64)
        fit = np.array([e.fitness for e in elites])
        cell = np.clip(((b - lo) / (hi - lo) * ARCHIVE_BINS).astype(int), 0, ARCHIVE_BINS - 1)
        grid = np.full((ARCHIVE_BINS, ARCHIVE_BINS), np.nan)
        for (i, j), f in zip(cell, fit, strict=True):
            if not f <= grid[j, i]:  # NaN (empty) or better
                grid[j, i] = f
        im = ax.imshow(np.ma.masked_invalid(grid), origin="lower", aspect="auto",
                       extent=(lo[0], hi[0], lo[1], hi[1]),
                       cmap=_cmap(side))
        fig.colorbar(im, ax=ax, label="best fitness in bin")
        filled = int(np.isfinite(grid).sum())
        ax.set(xlabel="descriptor 1", ylabel="descriptor 2",
               title=f"generation {g} ({side}): {len(elites)} elites")
        texts.append(f"generation {esc(g)} ({side}): {len(elites)} elites of "
                     f"{len({e.task for e in elites})} tasks fill {filled} of "
                     f"{ARCHIVE_BINS * ARCHIVE_BINS} bins")
    name = _save(fig, folder, "archive.png")
    return (_img(name, "archive heat map")
            + _note("The final elites of the last generation of each side (all tasks' "
                    f"archives together), binned on a {ARCHIVE_BINS}&times;{ARCHIVE_BINS} grid "
                    "over the range of every elite of the run; colour is the best fitness in "
                    "each bin, white bins are empty. G" + "; ".join(texts)[1:] + "."))


def _best_final_task(store: RunStore, analysis: dict[str, Any]) -> tuple[int, str] | None:
    """The highest-rated task of the last generation that has tasks, and why it was chosen."""
    gens = [r.generation for r in store.generation_rows() if r.generation > 0
            and store.tasks(r.generation)]
    if not gens:
        return None
    g = max(gens)
    tasks = store.tasks(g)
    ratings = _dict(analysis.get("ratings"))
    rated = [(elo, t) for elo, t in ((_float(ratings.get(str(t))), t) for t in tasks)
             if np.isfinite(elo)]
    if rated:
        elo, best = max(rated)
        return best, f"the highest Elo ({elo:.0f}) among generation {esc(g)}'s tasks"
    side = "red" if store.solution(tasks[0]).side == RED else "blue"
    means = []
    for t in tasks:
        row = store.conn.execute(
            f"SELECT AVG(fitness_{side}) FROM tournament WHERE generation = ? AND {side}_id = ?",
            (g, t)).fetchone()
        means.append((row[0] if row[0] is not None else -np.inf, t))
    fit, best = max(means)
    return best, f"the best mean fitness ({num(fit, '{:.3g}')}) in generation {esc(g)}'s " \
                 "tournament"


def _lineage_section(folder: Path, store: RunStore, analysis: dict[str, Any]) -> str:

    chosen = _best_final_task(store, analysis)
    if chosen is None:
        return _note("No tasks beyond the random initial ones yet.")
    best, why = chosen
    nodes = ancestry(store, best)
    by_id = {n.id: n for n in nodes}
    depth = {best: 0}
    frontier = [best]
    while frontier:  # shortest number of steps of descent from the best task
        nxt = []
        for sid in frontier:
            for p in by_id[sid].parents:
                if p in by_id and p not in depth:
                    depth[p] = depth[sid] + 1
                    nxt.append(p)
        frontier = nxt
    origins = [n for n in nodes if not n.parents]
    gens = sorted({n.generation for n in nodes})

    from matplotlib.collections import LineCollection

    # one column per generation, equally wide; inside it solutions in creation (id) order
    pos = {}
    for k, g in enumerate(gens):
        ids = sorted(n.id for n in nodes if n.generation == g)
        for r, sid in enumerate(ids):
            pos[sid] = (k - 0.4 + 0.8 * (r + 0.5) / len(ids), depth.get(sid, 0))
    top = max(depth.values())
    fig = _figure(10.0, min(6.0, 3.0 + 0.2 * top))
    ax = fig.subplots()
    segments = [(pos[p], pos[n.id]) for n in nodes for p in n.parents if p in pos]
    ax.add_collection(LineCollection(segments, colors="0.5", linewidths=0.6,
                                     alpha=0.6 if len(segments) < 500 else 0.25, zorder=1))
    for k in range(len(gens)):
        ax.axvspan(k - 0.47, k + 0.47, color="0.95", zorder=0)
    for side in (RED, BLUE):
        mine = [n for n in nodes if n.side == side and n.parents]
        if mine:
            ax.scatter([pos[n.id][0] for n in mine], [pos[n.id][1] for n in mine],
                       s=14, color=SIDE_COLOURS[side], zorder=2, label=f"{side} ancestor")
    ax.scatter([pos[n.id][0] for n in origins], [pos[n.id][1] for n in origins],
               s=80, marker="*", color="#f2b705", edgecolors="black", linewidths=0.6, zorder=3,
               label="random origin")
    ax.scatter([pos[best][0]], [0], s=120, marker="D", facecolors="none", edgecolors="black",
               linewidths=1.5, zorder=4, label=f"best final task #{best}")
    side_of = {n.generation: n.side for n in nodes}
    ax.set_xticks(range(len(gens)), [f"{g} ({side_of[g]})" for g in gens])
    ax.set_xlim(-0.5, len(gens) - 0.5)
    ax.set_ylim(top + 0.6, -0.6)
    ax.yaxis.get_major_locator().set_params(integer=True)
    ax.set(xlabel="generation (solutions in creation order)",
           ylabel="steps back from the best task")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    name = _save(fig, folder, "lineage.png")

    line = [by_id[best]]
    while line[-1].parents and line[-1].parents[0] in by_id and len(line) <= len(nodes):
        line.append(by_id[line[-1].parents[0]])
    rows = line if len(line) <= LINE_ROWS else [*line[: LINE_ROWS // 2], None,
                                                *line[-LINE_ROWS // 2 :]]
    body = []
    for n in rows:
        if n is None:
            hidden = len(line) - LINE_ROWS
            body.append(f'<tr><td colspan="6">&hellip; {hidden} more &hellip;</td></tr>')
            continue
        genome = json.dumps(n.genome, separators=(",", ":"))
        if len(genome) > 160:
            genome = genome[:157] + "..."
        if isinstance(n.genome, list) and all(isinstance(x, float) for x in n.genome):
            genome = "[" + ", ".join(f"{x:.3f}" for x in n.genome) + "]"
        parents = ", ".join(map(str, n.parents)) or "random"
        body.append(
            f'<tr><td>{esc(n.id)}</td><td class="{esc(n.side)}">{esc(n.side)}</td>'
            f'<td>{esc(n.generation)}</td><td>{esc(parents)}</td>'
            f'<td><code>{esc(n.digest)}</code></td>'
            f"<td><code>{esc(genome)}</code></td></tr>")
    table = ("<table><tr><th>id</th><th>side</th><th>generation</th><th>parents</th>"
             "<th>digest</th><th>genome</th></tr>" + "".join(body) + "</table>")
    return (_img(name, "lineage chart")
            + _note(f"Solution #{esc(best)} (created in generation "
                    f"{esc(by_id[best].generation)}), "
                    f"{why}, has {len(nodes) - 1} ancestors; its ancestry spans generations "
                    f"{esc(', '.join(map(str, gens)))} and descends from {len(origins)} random "
                    "solutions. Each line joins a parent to its child, one step back; bands "
                    "are generations. Below, its line of first parents back to a random origin "
                    f"({len(line)} solutions); `game lineage` prints the whole ancestry.")
            + table)


def _pick_duels(duels: list[DuelRow], n: int) -> list[tuple[str, DuelRow]]:
    """Up to ``n`` distinct duels: best for Red, best for Blue, most even, then the next of each."""
    valid = [d for d in duels if d.valid]
    if not valid or n <= 0:
        return []
    kinds = [
        ("Best duel for Red", sorted(valid, key=lambda d: d.fitness_blue - d.fitness_red)),
        ("Best duel for Blue", sorted(valid, key=lambda d: d.fitness_red - d.fitness_blue)),
        ("Most even duel", sorted(valid, key=lambda d: abs(d.fitness_red - d.fitness_blue))),
    ]
    out, seen = [], set()
    for rank in range(len(valid)):
        for title, ordered in kinds:
            d = ordered[rank]
            if (d.red_id, d.blue_id) in seen:
                continue
            seen.add((d.red_id, d.blue_id))
            out.append((title if rank == 0 else f"{title} (#{rank + 1})", d))
            if len(out) == n:
                return out
    return out


def _write_png(frame: np.ndarray, path: Path) -> None:
    from PIL import Image

    Image.fromarray(frame).save(path)


def _duels_section(folder: Path, store: RunStore, n_videos: int) -> str:
    row = store.conn.execute("SELECT MAX(generation) FROM tournament").fetchone()
    if row[0] is None:
        return _note("No tournament has been played yet.")
    g = int(row[0])
    if n_videos <= 0:
        return _note("No videos asked for (<code>--videos 0</code>).")
    try:
        replayer = Replayer.from_store(store)
    except ValueError as exc:
        return _note(f"Duels cannot be replayed here: {esc(exc)}.")
    if replayer.renderer is None:
        return _note(f"The domain <code>{esc(replayer.config.plugin)}</code> has no "
                     "renderer, so its duels have no video.")
    n_steps = int(replayer.evaluator.n_steps)
    steps = frame_timesteps(n_steps, min(n_steps, MAX_GIF_FRAMES))
    fps = float(np.clip(len(steps) / GIF_SECONDS, 2.0, 30.0))
    generation = dict(store.conn.execute(
        "SELECT id, generation FROM solutions WHERE id IN (SELECT red_id FROM tournament"
        " WHERE generation = ? UNION SELECT blue_id FROM tournament WHERE generation = ?)",
        (g, g)))

    def gen_of(sid: int) -> str:
        return esc(generation.get(sid, "?"))

    cards = []
    for k, (title, d) in enumerate(_pick_duels(store.duels(g), n_videos), start=1):
        red, blue = d.red_id, d.blue_id
        shown = {"red": esc(red), "blue": esc(blue)}
        try:
            outcome, frames = replayer.render(red, blue, steps)
        except ReplayError as exc:
            cards.append(f'<figure class="duel"><figcaption><b>{title}</b>: '
                         f"{esc(exc)}</figcaption></figure>")
            continue
        name, still = _wrote(folder, f"duel-{k}.gif"), _wrote(folder, f"duel-{k}-end.png")
        big = upscale(frames, GIF_MIN_SIZE)
        write_video(big, folder / name, fps=fps)
        _write_png(big[-1], folder / still)
        same = np.isclose(outcome.fitness_red, d.fitness_red) and \
            np.isclose(outcome.fitness_blue, d.fitness_blue)
        check = ("replayed: the same" if same else
                 f'<span class="warn">replayed: red {outcome.fitness_red:.3f}, blue '
                 f"{outcome.fitness_blue:.3f}, not the stored result (is the domain "
                 "deterministic, and its plugin the version of the run?)</span>")
        cards.append(
            f'<figure class="duel"><div class="pair"><img src="{name}" alt="{esc(title)}">'
            f'<img src="{still}" alt="last step of the duel"></div>'
            f"<figcaption><b>{title}</b><br>"
            f'<span class="red">red #{shown["red"]}</span> (generation {gen_of(red)}) vs '
            f'<span class="blue">blue #{shown["blue"]}</span> (generation {gen_of(blue)})<br>'
            f"fitness red {num(d.fitness_red, '{:.3f}')}, blue "
            f"{num(d.fitness_blue, '{:.3f}')}; {check}<br>"
            f"<code>game replay DIR --red {shown['red']} --blue {shown['blue']} "
            "--out duel.mp4</code>"
            "</figcaption></figure>")
    if not cards:
        return _note(f"Generation {esc(g)}'s tournament has no valid duel to replay.")
    return (_note(f"Duels of the last tournament (generation {esc(g)}: its new tasks against the "
                  f"previous ones), re-simulated from the run store with the run's duel seed "
                  f"and rendered at {len(steps)} of {n_steps} steps, {fps:.1f} frames per "
                  "second; beside each animation, its last step.")
            + '<div class="duels">' + "".join(cards) + "</div>")


def _compare_section(folder: Path, runs: Sequence[RunStore], analyses: list[dict[str, Any]],
                     names: list[str], play: dict[str, Any]) -> str:

    base = runs[0].meta("config")
    head = ("<tr><th>run</th><th>settings that differ from this run</th><th>generations</th>"
            "<th>final Elo red / blue</th><th>final coverage red / blue</th>"
            "<th>final QD-score red / blue</th></tr>")
    body = []
    for store, analysis, name in zip(runs, analyses, names, strict=True):
        diff = "(this run)" if store is runs[0] else _config_diff(base, store.meta("config"))
        cells = []
        for key, fmt in (("elo", "{:.0f}"), ("coverage", "{:.3f}"), ("qd_score", "{:.3f}")):
            vals = [_last(analysis, key, s) for s in (RED, BLUE)]
            cells.append(" / ".join(num(v, fmt) for v in vals))
        gens = _dict(analysis.get("generations"))
        listed = [g for side in ("red", "blue") for g in
                  (gens.get(side) if isinstance(gens.get(side), list) else [])]
        n = max([0, *(g for g in map(_int, listed) if g is not None)])
        body.append(f"<tr><td>{esc(name)}</td><td>{esc(diff or 'none')}</td>"
                    f"<td>{n}</td><td>{cells[0]}</td><td>{cells[1]}</td><td>{cells[2]}</td></tr>")
    own = ("<h3>Each run's own analysis</h3><table>" + head + "".join(body) + "</table>"
           + _note("The curves of every run are in the plots above, this run first (thicker "
                   "line). These numbers come from each run's own analysis: its Elo is relative "
                   "to its own tournament and its PCA is its own, so compare trends here and "
                   "the round-robin below for quality."))
    try:
        result = compare(list(runs), names, **{k: v for k, v in play.items() if v is not None})
    except AnalysisError as exc:
        return own + _note(f"No round-robin between the runs: {esc(exc)}.")
    elo = result["elo"]
    fig = _figure(max(5.0, 1.3 * len(names) + 2.0), 3.6)
    ax = fig.subplots()
    ax.boxplot([elo[n] for n in names], showfliers=False)
    rng = np.random.default_rng(0)
    for i, n in enumerate(names, start=1):
        ax.scatter(i + rng.uniform(-0.12, 0.12, len(elo[n])), elo[n], s=10, color=f"C{i - 1}",
                   zorder=3)
    ax.set_xticks(range(1, len(names) + 1), names, rotation=15)
    ax.set(ylabel="Elo in the round-robin", title=f"best {result['top']} of each side per run")
    ax.grid(alpha=0.3, axis="y")
    name = _save(fig, folder, "compare-elo.png")
    one_variant = len(result["variants"]) == 1
    rows = "".join(
        f"<tr><td>{esc(r['run'])}</td>"
        f"<td>{'one variant' if one_variant else esc(r['variant'])}</td>"
        f"<td>{r['elo_mean']:.0f}</td><td>{r['elo_median']:.0f}</td>"
        f"<td>{r['coverage_red']:.3f} / {r['coverage_blue']:.3f}</td>"
        f"<td>{r['qd_score_red']:.3f} / {r['qd_score_blue']:.3f}</td></tr>"
        for r in result["table"])
    table = ("<table><tr><th>run</th><th>variant</th><th>Elo mean</th><th>Elo median</th>"
             "<th>coverage red / blue</th><th>QD-score red / blue</th></tr>" + rows + "</table>")
    tests = "".join(
        f"<tr><td>{esc(t['a'])}</td><td>{esc(t['b'])}</td><td>{t['u']:.1f}</td>"
        f"<td>{t['p']:.3g}</td><td>{t['p_bonferroni']:.3g}</td></tr>"
        for t in result["mann_whitney"])
    tests = ("<table><tr><th>variant</th><th>against</th><th>U</th><th>p</th>"
             "<th>p (Bonferroni)</th></tr>" + tests + "</table>") if tests else _note(
        "All runs are one variant (they differ only in their seeds): no test between variants.")
    ratio = (result.get("pca") or {}).get("explained_variance_ratio") or []
    pca = ", ".join(f"{100 * v:.0f}%" for v in ratio)
    return ("<h3>Round-robin of the best solutions</h3>" + _img(name, "round-robin Elo per run")
            + _note(f"The {result['top']} best solutions of each side of each run (by Elo in "
                    "their own run) in one round-robin, as the paper's quality measure; Elo over "
                    "that round-robin. Coverage and QD-score below are averaged over "
                    "generations on one PCA fitted over every run's tournament (explained "
                    f"variance {pca}), so they are comparable between runs.")
            + table + "<h3>Mann&ndash;Whitney U between variants</h3>" + tests + own)


def _config_diff(base: dict[str, Any], other: dict[str, Any]) -> str:
    def flat(d: dict[str, Any], prefix: str = "") -> dict[str, Any]:
        out = {}
        for k, v in d.items():
            if isinstance(v, dict):
                out.update(flat(v, f"{prefix}{k}."))
            else:
                out[f"{prefix}{k}"] = v
        return out

    a, b = flat(base), flat(other)
    return ", ".join(f"{k}={b.get(k)!r}" for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k))


# -- page ------------------------------------------------------------------------------------


def _run_section(store: RunStore) -> str:

    summary = summarise(store)
    config = summary["config"]
    shown = ["plugin", "n_gen", "n_task", "n_cell", "budget", "n_init", "fitness", "archive",
             "bootstrap", "sides", "seed", "eval_seed"]
    items = [(k, config.get(k)) for k in shown if k in config]
    items += [(f"components.{k}", v) for k, v in (config.get("components") or {}).items()]
    items += [(f"domain.{k}", v) for k, v in (config.get("domain") or {}).items()]
    items += [(f"descriptor.{k}", v) for k, v in (config.get("descriptor") or {}).items()]
    pairs = [f"<th>{esc(k)}</th><td>{esc(json.dumps(v))}</td>" for k, v in items]
    settings = "".join(f"<tr>{''.join(pairs[i : i + 3])}</tr>" for i in range(0, len(pairs), 3))
    versions = ", ".join(f"{esc(k)} {esc(v)}"
                         for k, v in summary["versions"].items()) or "not recorded"

    def fit(v: Any) -> str:
        return num(v, "{:.3f}" if isinstance(v, float) else "{}")

    gens = "".join(
        f'<tr><td>{esc(g["generation"])}</td><td class="{esc(g["side"])}">{esc(g["side"])}</td>'
        f'<td>{esc(g["phase"])}</td><td>{len(g["tasks"])}</td><td>{fit(g["num_elites"])}</td>'
        f'<td>{fit(g["best_fitness"])}</td><td>{fit(g["mean_fitness"])}</td>'
        f'<td>{num(g["evaluations"])}</td><td>{num(g["invalid"])}</td>'
        f'<td>{num(g["tournament_duels"])}</td></tr>'
        for g in summary["generations"])
    return (f'<p>Run <code>{esc(store.path.parent)}</code>: status '
            f'<b>{esc(summary["status"])}</b>; versions: {versions}.</p>'
            "<table><tr><th>gen</th><th>side</th><th>phase</th><th>tasks</th><th>elites</th>"
            "<th>best fitness</th><th>mean fitness</th><th>evaluations</th><th>invalid</th>"
            "<th>tournament duels</th></tr>" + gens + "</table>"
            + _note("Per generation: the evolved side, its tasks, the final elites of all its "
                    "tasks' archives and their fitness against their task, the new evaluations "
                    "(bootstrap excluded) and the duels of its tournament (new tasks against "
                    "the previous ones).")
            + "<h3>Settings</h3><table class=\"settings\">" + settings + "</table>")


CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 0 auto;
       max-width: 1100px; padding: 0 1.2em 3em; color: #1d1d1f; line-height: 1.45; }
header { border-bottom: 2px solid #ddd; margin-bottom: 1em; }
nav a { margin-right: 0.9em; font-size: 0.92em; }
h1 { margin: 0.6em 0 0.2em; font-size: 1.6em; }
h2 { margin-top: 1.8em; border-bottom: 1px solid #e3e3e3; padding-bottom: 0.15em; }
img.plot { max-width: 100%; height: auto; display: block; }
.note { color: #444; font-size: 0.93em; max-width: 60em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.6em 0; }
th, td { border: 1px solid #ddd; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }
th { background: #f4f4f6; }
td code { font-size: 0.95em; word-break: break-all; }
.red { color: #c62828; font-weight: 600; }
.blue { color: #1f4fb4; font-weight: 600; }
.warn { color: #b00020; font-weight: 600; }
.duels { display: flex; flex-wrap: wrap; gap: 1.2em; }
figure.duel { margin: 0; max-width: 500px; }
figure.duel .pair { display: flex; gap: 6px; }
figure.duel img { width: 240px; height: auto; image-rendering: pixelated; border: 1px solid #ccc; }
figcaption { font-size: 0.85em; }
footer { margin-top: 3em; color: #777; font-size: 0.85em; }
"""


def _page(store: RunStore, sections: list[tuple[str, str, str]]) -> str:
    config = store.meta("config")
    title = f"GAME report: {store.path.parent.name} ({config.get('plugin', '?')})"
    nav = "".join(f'<a href="#{a}">{esc(t)}</a>' for a, t, _ in sections)
    body = "".join(f'<section id="{a}"><h2>{esc(t)}</h2>{content}</section>'
                   for a, t, content in sections)
    return (
        "<!DOCTYPE html>\n"
        f'<html lang="en"><head><meta charset="utf-8"><title>{esc(title)}</title>'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<style>{CSS}</style></head><body>"
        f"<header><h1>{esc(title)}</h1><nav>{nav}</nav></header>"
        f"{body}"
        f"<footer>Written by game-core {esc(__version__)} on "
        f"{time.strftime('%Y-%m-%d %H:%M')} from the run store alone.</footer>"
        "</body></html>\n"
    )
