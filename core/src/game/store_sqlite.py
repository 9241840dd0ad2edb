"""SQLite access for the run store: every error is one line naming the file.

:class:`Connection` wraps a ``sqlite3.Connection`` so that every SQLite error met while
executing, fetching or committing becomes one :class:`~game.errors.StoreError` naming the store
and saying what to do (:func:`translate`: "the disk is full", "it is read-only here", "locked by
another process", "the store is damaged", ...), never a traceback. ``with conn:`` is one
transaction; a commit that fails (a full disk) is rolled back before the error is raised, so
nothing is ever half-written and the store stays resumable. :func:`damaged` is the one message
for a store whose content is wrong, used by every check and read of :mod:`game.store`.
"""

from __future__ import annotations

import contextlib
import sqlite3
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

from .errors import StoreError


def damaged(where: Any, what: str) -> StoreError:
    """The one-line error for a damaged store at ``where``: ``what`` is wrong with it."""
    return StoreError(f"{where}: the store is damaged ({what}); restore it from a copy or run the "
                      "experiment again")


def translate(path: Path, exc: sqlite3.Error) -> StoreError:
    """The one-line :class:`StoreError` for SQLite's error ``exc`` on the store ``path``:
    what went wrong in words (disk full or failing, read-only, locked, a conflicting write, a
    file that cannot be opened) and what to do; anything else is :func:`damaged`."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    low = text.lower()
    run = path.parent
    again = f"run the command again (a run continues with `game run --resume {run}`)"
    if "full" in low:
        why = (f"{path} could not be written ({text}): the disk is full; the last write was "
               f"rolled back and the store is intact: free space, then {again}")
    elif "disk i/o" in low:
        why = (f"{path} could not be read or written ({text}): the disk is full or failing, or "
               "the file is damaged; a failed write is rolled back and leaves the store intact: "
               f"free space or check the disk, then {again}")
    elif "readonly" in low or "read-only" in low:
        why = (f"{path} cannot be written ({text}): it is read-only here; read it with game "
               "show/analyze, or copy the run directory somewhere writable")
    elif "locked" in low or "busy" in low:
        why = f"{path} is locked by another process ({text}); wait for it and try again"
    elif isinstance(exc, sqlite3.IntegrityError):
        why = (f"{path}: a write conflicts with what the store holds ({text}): another process "
               "wrote this run meanwhile, or the store is damaged")
    elif "unable to open" in low:
        why = f"{path} cannot be read or written ({text}); check the file and its directory"
    else:
        return damaged(path, text)
    return StoreError(why)


@contextlib.contextmanager
def guard(path: Path) -> Iterator[None]:
    """Run the block with SQLite's errors raised as :func:`translate`'s one line."""
    try:
        yield
    except sqlite3.Error as exc:
        raise translate(path, exc) from None


class Cursor:
    """A cursor whose rows are fetched under the store's error translation."""

    def __init__(self, cursor: sqlite3.Cursor, path: Path):
        self._cursor, self._path = cursor, path

    def __iter__(self) -> Iterator[Any]:
        with guard(self._path):
            yield from self._cursor

    def fetchone(self) -> Any:
        """The next row, or None."""
        with guard(self._path):
            return self._cursor.fetchone()

    def fetchall(self) -> list[Any]:
        """The remaining rows."""
        with guard(self._path):
            return self._cursor.fetchall()

    def fetchmany(self, size: int = 1) -> list[Any]:
        """Up to ``size`` more rows."""
        with guard(self._path):
            return self._cursor.fetchmany(size)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._cursor, name)


class Connection:
    """A ``sqlite3.Connection`` whose every error is a one-line :class:`StoreError` naming
    the store (damaged, disk full, read-only, ...); ``with conn:`` is one transaction."""

    def __init__(self, conn: sqlite3.Connection, path: Path):
        self.raw, self.path = conn, path

    def execute(self, sql: str, params: Any = ()) -> Cursor:
        """``sqlite3.Connection.execute``, errors translated."""
        with guard(self.path):
            return Cursor(self.raw.execute(sql, params), self.path)

    def executemany(self, sql: str, rows: Iterable[Any]) -> Cursor:
        """``sqlite3.Connection.executemany``, errors translated."""
        with guard(self.path):
            return Cursor(self.raw.executemany(sql, rows), self.path)

    def executescript(self, script: str) -> Cursor:
        """``sqlite3.Connection.executescript``, errors translated."""
        with guard(self.path):
            return Cursor(self.raw.executescript(script), self.path)

    def commit(self) -> None:
        """Commit, errors translated."""
        with guard(self.path):
            self.raw.commit()

    def __enter__(self) -> Connection:
        self.raw.__enter__()
        return self

    def __exit__(self, *exc: Any) -> Any:
        try:
            return self.raw.__exit__(*exc)
        except sqlite3.Error as error:  # the commit failed (a full disk): nothing half-done
            with contextlib.suppress(sqlite3.Error):
                self.raw.rollback()
            raise translate(self.path, error) from None

    def close(self) -> None:
        """Close the connection."""
        self.raw.close()

    def __getattr__(self, name: str) -> Any:
        return getattr(self.raw, name)
