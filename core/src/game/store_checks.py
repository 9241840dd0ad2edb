"""The checks of what a run store holds, run before it is used (:meth:`game.store.RunStore.check`).

A store is data that people exchange, so nothing trusts it: each check ends in one
:func:`~game.store_sqlite.damaged` line naming the store and the first problem found, never a
traceback, and nothing is written into a store that fails one.

- :func:`check_config` (every open, after the schema version and tables are checked): the
  stored config is a run's settings, its core settings have their types (``n_gen = "ten"`` is
  refused) and its tables are tables. Only types: a config that a newer GAME wrote may hold
  keys and bounds this one lacks.
- :func:`check_content` (``game show`` and every writer, before anything is written): in SQL,
  cheaply, tasks, elites and tournament duels name stored solutions and stored generations,
  and behaviours are float32 blobs of one length per generation. With ``pages``, SQLite's
  ``PRAGMA quick_check`` first finds page-level damage; it reads the whole file (measured on a
  128 MB store: 0.13 s from the page cache, 2.0 s from a cold disk, about 1.6 s per 100 MB), so
  writers always run it and readers only on stores up to :data:`QUICK_CHECK_READ_BYTES`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .config import CORE_OPTIONS, ConfigError, _typed
from .store_sqlite import Connection, damaged

#: the largest store that readers (``game show``) check page by page (``PRAGMA quick_check``,
#: about 1.6 s per 100 MB from a cold disk); writers check every store
QUICK_CHECK_READ_BYTES = 48 * 2**20


def check_config(config: Any, where: Any) -> None:
    """Refuse (:func:`damaged`) a stored config that is not a run's settings, or whose core
    settings or tables have the wrong types."""
    if not isinstance(config, dict) or not isinstance(config.get("plugin"), str):
        raise damaged(where, "the config in meta is not a run's settings")
    for key, option in CORE_OPTIONS.items():
        if key in config:
            try:
                _typed(key, config[key], option.default)
            except ConfigError:
                raise damaged(where, f"the config in meta has {key} = {config[key]!r}, not "
                                     f"a {type(option.default).__name__}") from None
    for key in ("components", "domain", "descriptor"):
        if not isinstance(config.get(key, {}), dict):
            raise damaged(where, f"the config in meta has {key} = {config[key]!r}, not a "
                                 "table")


def check_content(conn: Connection, path: Path, pages: bool | None = None) -> None:
    """Refuse (:func:`damaged`) a store ``path`` whose tasks, elites or tournament duels name
    a solution or a generation it does not hold, or whose behaviours are not float32 blobs of
    one length per generation. ``pages``: first run ``PRAGMA quick_check`` (reads the whole
    file; ``None``: only on stores up to :data:`QUICK_CHECK_READ_BYTES`)."""
    if pages is None:
        try:
            pages = path.stat().st_size <= QUICK_CHECK_READ_BYTES
        except OSError:
            pages = False
    if pages:
        problems = [r[0] for r in conn.execute("PRAGMA quick_check(1)")]
        if problems != ["ok"]:
            first = " ".join(str(problems[0] if problems else "no answer").split())[:200]
            raise damaged(path, f"SQLite's quick_check fails: {first}")
    for table, what, column in (("tasks", "task", "idx"), ("elites", "elite", "cell"),
                                ("tournament", "duel", "idx")):
        for ref in (("red_id", "blue_id") if table == "tournament" else ("solution_id",)):
            row = conn.execute(
                f"SELECT generation, {column}, {ref} FROM {table} WHERE NOT EXISTS"
                f" (SELECT 1 FROM solutions WHERE id = {table}.{ref}) LIMIT 1").fetchone()
            if row is not None:
                raise damaged(path, f"{what} {row[1]} of generation {row[0]} names solution "
                                    f"{row[2]}, which is not in the solutions table")
        row = conn.execute(
            f"SELECT generation FROM {table} WHERE NOT EXISTS (SELECT 1 FROM generations"
            f" WHERE generation = {table}.generation) LIMIT 1").fetchone()
        if row is not None:
            raise damaged(path, f"generation {row[0]} has {table} but no row in the "
                                "generations table")
    for table, what in (("elites", "elite"), ("tournament", "duel")):
        row = conn.execute(
            f"SELECT generation, typeof(behaviour), length(behaviour) FROM {table}"
            " WHERE behaviour IS NOT NULL AND (typeof(behaviour) != 'blob'"
            " OR length(behaviour) % 4 != 0) LIMIT 1").fetchone()
        if row is not None:
            raise damaged(path, f"a{'n' if what[0] == 'e' else ''} {what} behaviour of "
                                f"generation {row[0]} is a {row[1]} of {row[2]} bytes, not "
                                "float32 values")
        row = conn.execute(
            f"SELECT generation FROM {table} WHERE behaviour IS NOT NULL GROUP BY generation"
            " HAVING COUNT(DISTINCT length(behaviour)) > 1 LIMIT 1").fetchone()
        if row is not None:
            raise damaged(path, f"the {what} behaviours of generation {row[0]} have "
                                "different lengths")
