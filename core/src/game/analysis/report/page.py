"""The report's page shell and files: where the page goes, the HTML helpers every section
uses, and the manifest of the files a report wrote.

Safety rules of the folder (kept exactly):

- every value read from a run store goes into the page through :func:`esc` or :func:`num`,
  so a crafted store cannot add markup;
- a file is written through a temporary file renamed over it (:func:`write_text`), and a
  link named like a file the report writes is removed first (:meth:`Written.add`): a link is
  replaced, never written through;
- the folder's :data:`MANIFEST` lists the files the report wrote; the next report into the
  folder removes those (:func:`remove_listed`) and nothing else: only plain files directly
  inside the folder, ending in one of :data:`OWN_SUFFIXES`, never through a link; a crafted
  or damaged manifest deletes nothing outside those rules.
"""

from __future__ import annotations

import csv
import html
import io
import json
import math
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from ..._version import __version__
from ...errors import ReportError
from ...store import RunStore

#: the manifest a report writes beside its page: the files it wrote, the only ones the next
#: report into the same folder removes
MANIFEST = "report-manifest.json"
#: what a report writes: its page, its figures (PNG and SVG), their numbers (CSV) and videos
OWN_SUFFIXES = (".html", ".htm", ".png", ".svg", ".csv", ".gif")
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


# -- what a report wrote: its manifest -------------------------------------------------------

@attrs.define
class Written:
    """The files the report being built in ``folder`` wrote there, for its manifest.

    Attributes:
        folder: the page's folder.
        names: the file names written, in order.
    """

    folder: Path
    names: list[str] = attrs.Factory(list)

    def add(self, name: str) -> str:
        """Note that the report writes ``name`` in the folder; ``name``. A link of that name
        is removed first, so that the file is written in the folder, never through the link
        to its target."""
        if name not in self.names:
            self.names.append(name)
        if (self.folder / name).is_symlink():
            (self.folder / name).unlink()
        return name


def write_text(path: Path, text: str) -> None:
    """Write ``path`` through a temporary file renamed over it: a link found at ``path`` is
    replaced, never written through (its target is left as it was)."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.unlink(missing_ok=True)
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)


def write_csv(written: Written, name: str, header: Sequence[str],
              rows: Sequence[Sequence[Any]]) -> str:
    """Write ``name`` (a ``.csv`` file: ``header``, then ``rows``) into the report's folder,
    noted for the manifest; ``name``. None and NaN are written as empty fields, numbers in
    full precision."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([_csv_value(v) for v in row])
    written.folder.mkdir(parents=True, exist_ok=True)
    write_text(written.folder / written.add(name), buf.getvalue())
    return name


def _csv_value(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, (float, np.floating)):
        return repr(float(value)) if math.isfinite(value) else ""
    if isinstance(value, np.integer):
        return int(value)
    return value


def write_manifest(folder: Path, names: list[str]) -> None:
    """Write the folder's :data:`MANIFEST` listing ``names`` (silently not, when it cannot be
    written: the page could not be written either, and that error is the one to show)."""
    try:
        write_text(folder / MANIFEST, json.dumps(
            {"written_by": f"game report (game-core {__version__})", "files": names},
            indent=1) + "\n")
    except OSError:
        pass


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


# -- HTML ------------------------------------------------------------------------------------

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


def img(name: str, alt: str) -> str:
    """A plot of the folder, by file name."""
    return f'<img class="plot" src="{esc(name)}" alt="{esc(alt)}">'


def files(name: str, *data: str) -> str:
    """The links under a figure: its PNG ``name``, the SVG beside it (same stem), and the
    CSV files ``data`` of the numbers it plots."""
    stem = name.rsplit(".", 1)[0]
    links = [f'<a href="{esc(name)}">PNG</a>', f'<a href="{esc(stem)}.svg">SVG</a>']
    links += [f'<a href="{esc(d)}">{"CSV" if len(data) == 1 else esc(d)}</a>' for d in data]
    return f'<p class="files">Files: {" &middot; ".join(links)}</p>'


def figure_html(name: str, alt: str, *data: str) -> str:
    """A plot of the folder (:func:`img`) and the links to its files (:func:`files`)."""
    return img(name, alt) + files(name, *data)


def note(text: str) -> str:
    """A paragraph of explanation (``text`` is HTML: escape what it quotes)."""
    return f'<p class="note">{text}</p>'


@attrs.frozen
class Section:
    """One section of the page.

    Attributes:
        anchor: its ``id`` (the navigation links to ``#anchor``).
        title: its heading (plain text, escaped on the page).
        html: its content.
    """

    anchor: str
    title: str
    html: str


CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 0 auto;
       max-width: 1100px; padding: 0 1.2em 3em; color: #1d1d1f; line-height: 1.45; }
header { border-bottom: 2px solid #ddd; margin-bottom: 1em; }
nav a { margin-right: 0.9em; font-size: 0.92em; }
h1 { margin: 0.6em 0 0.2em; font-size: 1.6em; }
h2 { margin-top: 1.8em; border-bottom: 1px solid #e3e3e3; padding-bottom: 0.15em; }
img.plot { max-width: 100%; height: auto; display: block; }
.note { color: #444; font-size: 0.93em; max-width: 60em; }
.files { font-size: 0.8em; margin: 0.2em 0 0.6em; color: #666; }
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


def page(store: RunStore, sections: Sequence[Section]) -> str:
    """The whole page of a run's report (:func:`document`)."""
    config = store.meta("config")
    return document(f"GAME report: {store.path.parent.name} ({config.get('plugin', '?')})",
                    sections, "from the run store alone")


def document(title: str, sections: Sequence[Section], source: str) -> str:
    """A whole page: a header with ``title`` and a link to each section, the sections in
    order, a footer saying what wrote it, when, and from what (``source``)."""
    nav = "".join(f'<a href="#{s.anchor}">{esc(s.title)}</a>' for s in sections)
    body = "".join(f'<section id="{s.anchor}"><h2>{esc(s.title)}</h2>{s.html}</section>'
                   for s in sections)
    return (
        "<!DOCTYPE html>\n"
        f'<html lang="en"><head><meta charset="utf-8"><title>{esc(title)}</title>'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<style>{CSS}</style></head><body>"
        f"<header><h1>{esc(title)}</h1><nav>{nav}</nav></header>"
        f"{body}"
        f"<footer>Written by game-core {esc(__version__)} on "
        f"{time.strftime('%Y-%m-%d %H:%M')} {esc(source)}.</footer>"
        "</body></html>\n"
    )
