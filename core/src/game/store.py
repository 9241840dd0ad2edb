"""The run store: one SQLite file per run (``DIR/run.sqlite``, WAL journal).

It holds the config and code versions (table ``meta``), every solution that entered an
archive or became a task, with its parents (``solutions``: the lineage; ancestors of elites are
always stored, since parents are drawn from archives), per-generation summaries
(``generations``), tasks (``tasks``), final elites (``elites``), tournament duels
(``tournament``), log lines (``events``), and the checkpoint of the generation in progress
(``checkpoints``: random state and counters; ``inserts``: the archive inserts accepted so
far, replayed on resume, see :mod:`game.search`). Behaviours are float32 blobs
(``numpy.frombuffer(blob, numpy.float32)``); genomes, parents, features and timings are JSON
text. Frames are never stored: duels are deterministic, so they are re-rendered. Rows cross
this module's boundary as the frozen classes of :mod:`game.rows` (``SolutionRow``,
``EliteRow``, ``DuelRow``...), JSON and blobs decoded once, never as tuples or dicts; a writer
given anything else raises a one-line :class:`TypeError`.

Crash safety: every write is one SQLite transaction, and the search writes its solutions only
in the same transaction as the checkpoint that accounts for them, so a process killed at any
moment (SIGKILL included) leaves a readable store whose last checkpoint is consistent; resuming
from it reproduces the uninterrupted run exactly.

Departure from DESIGN.md section 5: candidates that entered no archive are not stored unless
``store_all`` is set, because they cannot be ancestors of anything and would dominate the file
(100,000 per generation at paper scale). Their ids are still allocated, so ids stay identical.

Safety (a store is data that people exchange, and runs are long). Each rule lives in one module:

- :mod:`game.store_codec`: no pickle. Checkpoints are JSON (:func:`dump_state`, exact for the
  generator's big integers, arrays and tuples), checked before use
  (:func:`~game.store_codec.state_problem`); behaviours are float32 blobs (:func:`blob`,
  :func:`unblob`). A pickled checkpoint is refused, never unpickled.
- This module: the schema (:data:`SCHEMA`, :data:`SCHEMA_VERSION`). The version is checked on
  every open; a newer or unknown one is refused; a schema-1 store (pickled checkpoints) can be
  read (shown, analysed without caching) but not resumed or written. Genomes are decoded and
  validated by the domain (:meth:`RunStore.decode_genomes`) before anything plays them.
  ``next_id`` never decreases and a checkpoint older than the stored one is refused, so even a
  writer that bypassed the lock cannot move a run back.
- :mod:`game.store_lock`: one writer per run directory. A writer (``game run``, ``game
  analyze``) holds an exclusive ``flock`` on ``DIR/run.lock`` (its PID and command written in
  it) for its lifetime; a second writer is refused naming that PID (a writer waits up to
  :data:`READER_WAIT_S` for readers that hold the shared lock, then is refused).
- This module, :meth:`RunStore.open`: readers (``mode="read"``) open with ``mode=ro`` (or
  ``immutable=1`` when no writer is active and the store has no ``-wal`` file, holding a shared
  lock so that no writer starts meanwhile): they never write, never set the journal mode and
  never create files beside the store.
- :mod:`game.store_sqlite`: every SQLite, JSON or blob error met while reading or writing
  becomes one :class:`StoreError` naming the file ("the store is damaged", "the disk is full",
  ...); a failed write is rolled back, so the store stays resumable.
- :mod:`game.store_checks`: what a store holds is checked before it is used
  (:meth:`RunStore.check`): every open checks the schema and the config's types; ``game show``
  and every writer (``game run --resume``, ``game analyze``, ``game report``, before anything
  is written: nothing is ever written into a damaged store) check in SQL that tasks, elites and
  duels name stored solutions and stored generations, and that behaviours are float32 blobs of
  one length per generation. Page-level damage is found by SQLite's ``PRAGMA quick_check``,
  which reads the whole file: measured on a 128 MB store, 0.13 s when the file is in the page
  cache and 2.0 s when it is not (about 1.6 s per 100 MB, over the 1 s per 100 MB a summary may
  cost), so writers and ``game analyze`` always run it, and ``game show`` only on stores up to
  :data:`QUICK_CHECK_READ_BYTES` (under a second even from a cold disk); a larger store shown
  with damaged pages nobody reads shows.

The names of those modules that callers use are importable from here too (``from game.store
import RunStore, StoreError, damaged, blob, unblob, dump_state, load_state``...).
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import sqlite3
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any
from urllib.parse import quote

import numpy as np

from .errors import StoreError
from .model import canonical_json
from .rows import (
    DuelRow,
    EliteRow,
    EvaluationRow,
    EventRow,
    GenerationRow,
    InsertRow,
    SolutionRow,
)
from .store_checks import QUICK_CHECK_READ_BYTES, check_config, check_content
from .store_codec import (
    BIT_GENERATORS,
    blob,
    decode_json,
    dump_state,
    load_state,
    state_problem,
    unblob,
)
from .store_lock import LOCKNAME, READER_WAIT_S, RunLock
from .store_sqlite import Connection, damaged, guard

__all__ = [
    # defined here
    "SCHEMA_VERSION", "READABLE_SCHEMAS", "FILENAME", "SCHEMA", "TABLES", "RunStore",
    "open_run", "typed_rows", "solution_values", "duel_values",
    # re-exported from the modules of the store's concerns
    "StoreError", "QUICK_CHECK_READ_BYTES", "BIT_GENERATORS", "blob", "unblob", "dump_state",
    "load_state", "LOCKNAME", "READER_WAIT_S", "Connection", "damaged",
]

#: 2: checkpoints are JSON (1: pickled, refused since it could run code)
SCHEMA_VERSION = 2
#: schemas that can still be read (never resumed nor written)
READABLE_SCHEMAS = (1, 2)
FILENAME = "run.sqlite"

SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS solutions (
    id INTEGER PRIMARY KEY, side TEXT NOT NULL, generation INTEGER NOT NULL,
    genome TEXT NOT NULL, parents TEXT NOT NULL, size REAL NOT NULL, digest TEXT NOT NULL);
CREATE INDEX IF NOT EXISTS solutions_generation ON solutions (generation);
CREATE TABLE IF NOT EXISTS generations (
    generation INTEGER PRIMARY KEY, side TEXT NOT NULL, phase TEXT NOT NULL,
    evaluations INTEGER NOT NULL DEFAULT 0, invalid INTEGER NOT NULL DEFAULT 0,
    bootstrap INTEGER NOT NULL DEFAULT 0, summary TEXT NOT NULL DEFAULT '{}',
    timings TEXT NOT NULL DEFAULT '{}');
CREATE TABLE IF NOT EXISTS tasks (
    generation INTEGER NOT NULL, idx INTEGER NOT NULL, solution_id INTEGER NOT NULL,
    PRIMARY KEY (generation, idx));
CREATE TABLE IF NOT EXISTS elites (
    generation INTEGER NOT NULL, task INTEGER NOT NULL, cell INTEGER NOT NULL,
    solution_id INTEGER NOT NULL, fitness REAL NOT NULL, size REAL NOT NULL,
    behaviour BLOB NOT NULL, PRIMARY KEY (generation, task, cell));
CREATE TABLE IF NOT EXISTS tournament (
    generation INTEGER NOT NULL, idx INTEGER NOT NULL,
    red_id INTEGER NOT NULL, blue_id INTEGER NOT NULL,
    fitness_red REAL NOT NULL, fitness_blue REAL NOT NULL,
    valid INTEGER NOT NULL, reason TEXT NOT NULL, features TEXT NOT NULL,
    behaviour BLOB, PRIMARY KEY (generation, idx));
CREATE TABLE IF NOT EXISTS evaluations (
    generation INTEGER NOT NULL, solution_id INTEGER NOT NULL, task INTEGER NOT NULL,
    fitness REAL NOT NULL, valid INTEGER NOT NULL, reason TEXT NOT NULL, status INTEGER NOT NULL,
    PRIMARY KEY (generation, solution_id));
CREATE TABLE IF NOT EXISTS inserts (
    generation INTEGER NOT NULL, seq INTEGER NOT NULL, task INTEGER NOT NULL,
    solution_id INTEGER NOT NULL, fitness REAL NOT NULL, size REAL NOT NULL,
    behaviour BLOB NOT NULL, PRIMARY KEY (generation, seq));
CREATE TABLE IF NOT EXISTS checkpoints (
    generation INTEGER PRIMARY KEY, evaluations INTEGER NOT NULL, state BLOB NOT NULL);
CREATE TABLE IF NOT EXISTS events (
    id INTEGER PRIMARY KEY AUTOINCREMENT, generation INTEGER, message TEXT NOT NULL);
"""


class _OldSchema(Exception):
    """A store of an older schema, which can be read but not written."""


TABLES = tuple(re.findall(r"CREATE TABLE IF NOT EXISTS (\w+)", SCHEMA))


def typed_rows(rows: Iterable[Any], cls: type, call: str) -> list[Any]:
    """``rows`` as a list, refusing (:class:`TypeError`, one line) any that is not a ``cls``
    of :mod:`game.rows`, e.g. a tuple built the way stores were written before."""
    rows = list(rows)
    for row in rows:
        if not isinstance(row, cls):
            raise TypeError(f"RunStore.{call} takes {cls.__name__} rows (game.rows), not "
                            f"{type(row).__name__}")
    return rows


def solution_values(row: SolutionRow) -> tuple[Any, ...]:
    """A :class:`SolutionRow` as the ``solutions`` table's values (genome and parents as
    JSON text)."""
    return (row.id, row.side, row.generation, canonical_json(row.genome),
            json.dumps([int(p) for p in row.parents]), float(row.size), row.digest)


def duel_values(row: DuelRow) -> tuple[Any, ...]:
    """A :class:`DuelRow` as the values of the columns ``red_id`` to ``behaviour`` that the
    ``tournament`` and ``analysis_duels`` tables share (features as JSON text, the behaviour
    as a float32 blob or NULL)."""
    return (row.red_id, row.blue_id, float(row.fitness_red), float(row.fitness_blue),
            int(row.valid), row.reason, json.dumps(row.features, sort_keys=True),
            None if row.behaviour is None else blob(row.behaviour))


class RunStore:
    """One run's SQLite store. Use :meth:`create` for a new run, :meth:`open` to read or resume.

    ``writable``: False for a store opened to read (``mode="read"``, or ``mode="cache"`` on a
    store that cannot be written); ``read_only_reason`` then says why, in words.
    """

    def __init__(self, path: Path, conn: sqlite3.Connection | Connection, *,
                 lock: RunLock | None = None, writable: bool = True, read_only_reason: str = ""):
        self.path = path
        self.conn = conn if isinstance(conn, Connection) else Connection(conn, path)
        self._lock = lock
        self.writable = writable
        self.read_only_reason = read_only_reason

    # -- opening ---------------------------------------------------------------------------

    @classmethod
    def create(cls, directory: str | os.PathLike[str], meta: dict[str, Any], *,
               command: str = "game run") -> RunStore:
        """A new store in ``directory`` (created); refuses a directory that holds a run."""
        directory = Path(directory)
        path = directory / FILENAME
        if path.exists() or path.is_symlink():
            raise StoreError(
                f"{directory} already holds a run; use --resume {directory} or another --out"
            )
        try:
            directory.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise StoreError(f"cannot create the run directory {directory}: {exc.strerror}; "
                             "choose another --out") from None
        lock = RunLock.writer(directory, command)
        try:
            if path.exists():
                raise StoreError(f"{directory} already holds a run; use --resume {directory} "
                                 "or another --out")
            # built under a temporary name and renamed, so a run.sqlite that exists is complete
            partial = directory / (FILENAME + ".partial")
            try:
                partial.unlink(missing_ok=True)
                conn = sqlite3.connect(partial)
                try:
                    with conn:
                        conn.executescript(SCHEMA)
                        conn.executemany(
                            "INSERT INTO meta (key, value) VALUES (?, ?)",
                            [(k, json.dumps(v))
                             for k, v in {**meta, "schema": SCHEMA_VERSION}.items()],
                        )
                finally:
                    conn.close()
                os.replace(partial, path)
            except (sqlite3.Error, OSError) as exc:
                text = " ".join(str(exc).split())
                raise StoreError(f"cannot create the run store {path} ({text}): the disk is "
                                 "full, failing or read-only; nothing was kept: free space or "
                                 "choose another --out") from None
            return cls(path, cls._connect(path), lock=lock)
        except BaseException:
            with contextlib.suppress(OSError):
                (directory / (FILENAME + ".partial")).unlink(missing_ok=True)
            lock.release()
            raise

    @classmethod
    def open(cls, directory: str | os.PathLike[str], *, mode: str = "write",
             command: str = "game run") -> RunStore:
        """The store of an existing run directory (or a path to its ``run.sqlite``).

        ``mode``: ``"write"`` (resume a run: takes the directory's lock, refuses an old
        schema), ``"read"`` (read-only: changes nothing, creates no file), or ``"cache"``
        (a writer, e.g. ``game analyze`` storing what it computed, when the store can be
        written; else read-only with :attr:`read_only_reason`). ``command`` names the writer
        in the lock file, for the message a second writer gets.
        """
        if mode not in ("write", "read", "cache"):
            raise ValueError(f"mode must be write, read or cache, not {mode!r}")
        path = Path(directory)
        if path.is_dir() and not path.name == FILENAME:
            path = path / FILENAME
        if path.is_dir():
            raise StoreError(f"{path} is a directory, not a run store; give the run directory "
                             "that holds run.sqlite")
        if not path.is_file():
            raise StoreError(f"no run found at {directory} (expected {path})")
        try:
            size = path.stat().st_size
        except OSError as exc:
            raise StoreError(f"cannot read {path}: {exc.strerror}") from None
        if size == 0:
            raise StoreError(f"{path} is empty (0 bytes), not a run store; restore it from a "
                             "copy or run the experiment again")
        if not os.access(path, os.R_OK):
            raise StoreError(f"cannot read {path}: permission denied")
        if mode == "cache":
            reason = cls._unwritable(path)
            if reason is None:
                try:
                    return cls._open_writer(path, command)
                except _OldSchema as exc:
                    reason = f"{path} {exc}"
            store = cls._open_reader(path)
            store.read_only_reason = reason
            return store
        if mode == "read":
            return cls._open_reader(path)
        reason = cls._unwritable(path)
        if reason is not None:
            raise StoreError(f"{path} cannot be written: {reason}; copy the run directory "
                             "somewhere writable to continue it")
        try:
            return cls._open_writer(path, command)
        except _OldSchema as exc:
            raise StoreError(f"{path} {exc}") from None

    @staticmethod
    def _unwritable(path: Path) -> str | None:
        """Why a store cannot be written here (None: it can)."""
        if not os.access(path, os.W_OK):
            return f"{path} is read-only"
        if not os.access(path.parent, os.W_OK | os.X_OK):
            return f"its directory {path.parent} is read-only"
        return None

    @classmethod
    def _open_reader(cls, path: Path) -> RunStore:
        lock, writer_active = RunLock.reader(path.parent)
        wal = path.with_name(path.name + "-wal")
        # immutable: no lock, no -wal/-shm created; only while no writer can change the file
        how = "mode=ro" if writer_active or wal.exists() else "mode=ro&immutable=1"
        try:
            with guard(path):
                conn = sqlite3.connect(f"file:{quote(os.path.abspath(path))}?{how}", uri=True,
                                       isolation_level="DEFERRED")
            store = cls(path, conn, lock=lock, writable=False,
                        read_only_reason="opened to read")
            store.conn.execute("PRAGMA busy_timeout=10000")
            store._check_schema()
        except BaseException:
            if lock is not None:
                lock.release()
            raise
        return store

    @classmethod
    def _open_writer(cls, path: Path, command: str) -> RunStore:
        lock = RunLock.writer(path.parent, command)
        raw = None
        try:
            with guard(path):
                raw = sqlite3.connect(path, isolation_level="DEFERRED")
            store = cls(path, raw, lock=lock)
            # the schema is read before anything is written (journal_mode writes the header)
            version = store._check_schema()
            if version != SCHEMA_VERSION:
                raise _OldSchema(
                    f"holds an older store format (schema {version}: checkpoints in the old "
                    "pickled format, which GAME no longer loads since it could run code); it "
                    "can be read (game show, analyze without caching) but not written")
            store.check(pages=True)  # nothing is written into a damaged store
            with guard(path):
                raw.execute("PRAGMA busy_timeout=10000")
                raw.execute("PRAGMA journal_mode=WAL")
                raw.execute("PRAGMA synchronous=NORMAL")
        except BaseException:
            if raw is not None:
                raw.close()
            lock.release()
            raise
        return store

    def _check_schema(self) -> int:
        """The store's schema version; :class:`StoreError` for no store, a newer or unknown
        schema, missing tables, or a stored config that fails
        :func:`~game.store_checks.check_config`."""
        tables = {r[0] for r in self.conn.execute(
            "SELECT name FROM sqlite_master WHERE type = 'table'")}
        if "meta" not in tables:
            raise StoreError(f"{self.path} is not a GAME run store (it has no meta table)")
        try:
            version = self.meta("schema")
        except KeyError:
            raise StoreError(f"{self.path} is not a GAME run store (no schema version)") from None
        if not isinstance(version, int) or isinstance(version, bool) or version < 1:
            raise StoreError(f"{self.path}: the store is damaged (schema version {version!r}); "
                             "restore it from a copy")
        if version not in READABLE_SCHEMAS:
            raise StoreError(
                f"{self.path} was written by a newer GAME (store schema {version}; this GAME "
                f"reads schemas {READABLE_SCHEMAS[0]} to {SCHEMA_VERSION}): upgrade GAME")
        missing = [t for t in TABLES if t not in tables]
        if missing:
            raise self._damaged(f"table {missing[0]} is missing")
        try:
            config = self.meta("config")
        except KeyError:
            raise self._damaged("meta holds no config") from None
        check_config(config, self.path)
        return version

    def check(self, pages: bool | None = None) -> None:
        """Refuse a damaged store with one :class:`StoreError` naming it ("the store is
        damaged (...)"), cheaply, in SQL: tasks, elites and tournament duels that name a
        solution or a generation the store does not hold, and behaviours that are not float32
        blobs of one length per generation. ``pages``: also run SQLite's ``PRAGMA
        quick_check`` (reads the whole file; ``None``: only on stores up to
        :data:`QUICK_CHECK_READ_BYTES`). See :mod:`game.store_checks`."""
        check_content(self.conn, self.path, pages)

    @staticmethod
    def _connect(path: Path) -> sqlite3.Connection:
        conn = sqlite3.connect(path, isolation_level="DEFERRED")
        conn.execute("PRAGMA journal_mode=WAL")
        conn.execute("PRAGMA synchronous=NORMAL")
        conn.execute("PRAGMA busy_timeout=10000")
        return conn

    def _json(self, text: Any, what: str) -> Any:
        """JSON text of this store decoded (:func:`~game.store_codec.decode_json`)."""
        return decode_json(text, self.path, what)

    def _damaged(self, what: str) -> StoreError:
        """:func:`damaged` for this store."""
        return damaged(self.path, what)

    def _unblob(self, data: Any) -> np.ndarray:
        """:func:`unblob` for this store."""
        return unblob(data, self.path)

    def __enter__(self) -> RunStore:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def close(self) -> None:
        """Close the connection and release the directory's lock."""
        self.conn.close()
        lock, self._lock = self._lock, None
        if lock is not None:
            lock.release()

    # -- meta and events -------------------------------------------------------------------

    def meta(self, key: str) -> Any:
        """A meta value (JSON-decoded); KeyError when absent."""
        row = self.conn.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        if row is None:
            raise KeyError(key)
        return self._json(row[0], f"meta value {key!r}")

    def meta_or(self, key: str, default: Any) -> Any:
        """A meta value, or ``default`` when absent."""
        try:
            return self.meta(key)
        except KeyError:
            return default

    def set_meta(self, key: str, value: Any) -> None:
        """Set a meta value."""
        with self.conn:
            self._set_meta(key, value)

    def _set_meta(self, key: str, value: Any) -> None:
        if key == "next_id":
            row = self.conn.execute("SELECT value FROM meta WHERE key = 'next_id'").fetchone()
            stored = None if row is None else self._json(row[0], "meta value 'next_id'")
            if isinstance(stored, int) and value < stored:
                raise StoreError(
                    f"{self.path}: refusing to move next_id back from {stored} to {value}: "
                    "another process wrote this run meanwhile; nothing was written")
        self.conn.execute(
            "INSERT INTO meta (key, value) VALUES (?, ?) ON CONFLICT(key) DO UPDATE SET value = ?",
            (key, json.dumps(value), json.dumps(value)),
        )

    def log(self, generation: int | None, message: str) -> None:
        """Append a log line."""
        with self.conn:
            self.conn.execute(
                "INSERT INTO events (generation, message) VALUES (?, ?)", (generation, message)
            )

    def events(self) -> list[EventRow]:
        """All log lines in order."""
        rows = list(self.conn.execute("SELECT generation, message FROM events ORDER BY id"))
        for g, m in rows:
            if not (g is None or isinstance(g, int)) or not isinstance(m, str):
                raise self._damaged("an event row holds the wrong types")
        return [EventRow(g, m) for g, m in rows]

    # -- solutions -------------------------------------------------------------------------

    def _insert_solutions(self, rows: Sequence[SolutionRow]) -> None:
        self.conn.executemany(
            "INSERT OR IGNORE INTO solutions (id, side, generation, genome, parents, size, digest)"
            " VALUES (?, ?, ?, ?, ?, ?, ?)",
            [solution_values(row) for row in rows],
        )

    def genomes(self, ids: Iterable[int]) -> dict[int, Any]:
        """Serialised genomes (JSON data) by solution id."""
        ids = list(ids)
        out: dict[int, Any] = {}
        for start in range(0, len(ids), 500):
            chunk = ids[start : start + 500]
            marks = ",".join("?" * len(chunk))
            for sid, genome in self.conn.execute(
                f"SELECT id, genome FROM solutions WHERE id IN ({marks})", chunk
            ):
                out[sid] = self._json(genome, f"the genome of solution {sid}")
        return out

    def require_genomes(self, ids: Iterable[int], what: str = "the run") -> dict[int, Any]:
        """:meth:`genomes`, refusing ids that the store does not hold (a damaged store)."""
        ids = list(ids)
        out = self.genomes(ids)
        missing = [i for i in ids if i not in out]
        if missing:
            raise self._damaged(f"solution {missing[0]}, used by {what}, is not in the "
                                "solutions table")
        return out

    def decode_genomes(self, space: Any, ids: Iterable[int] | None = None, *,
                       generation: int | None = None, what: str = "the run") -> dict[int, Any]:
        """Genomes decoded by the search space ``space`` and checked with its ``validate``:
        those of ``ids`` (each must be stored: a missing one is a damaged store), or of the
        solutions created in ``generation``. A genome that does not decode or is not valid for
        its side is a :class:`StoreError` naming the store (its data came from elsewhere)."""
        if ids is not None:
            ids = [int(i) for i in ids]
            rows = []
            for start in range(0, len(ids), 500):
                chunk = ids[start : start + 500]
                marks = ",".join("?" * len(chunk))
                rows += self.conn.execute(
                    f"SELECT id, side, genome FROM solutions WHERE id IN ({marks})", chunk
                ).fetchall()
            missing = sorted(set(ids) - {r[0] for r in rows})
            if missing:
                raise self._damaged(f"solution {missing[0]}, used by {what}, is not in the "
                                    "solutions table")
        else:
            rows = self.conn.execute("SELECT id, side, genome FROM solutions WHERE generation = ?",
                                     (generation,)).fetchall()
        out: dict[int, Any] = {}
        for sid, side, text in rows:
            data = self._json(text, f"the genome of solution {sid}")
            if side not in ("red", "blue"):
                raise self._damaged(f"solution {sid} has side {side!r}, neither red nor blue")
            try:
                genome = space.from_json(data)
                reason = space.validate(genome, side)
            except Exception as exc:  # noqa: BLE001 - the domain's decoder met foreign data
                reason = f"{type(exc).__name__}: {' '.join(str(exc).split())}"
            if reason is not None:
                raise self._damaged(f"the genome of solution {sid} is not a valid {side} "
                                    f"genome of the run's domain: {reason}")
            out[sid] = genome
        return out

    def generation_genomes(self, generation: int) -> dict[int, Any]:
        """Serialised genomes of the solutions created in ``generation``."""
        return {
            sid: self._json(g, f"the genome of solution {sid}")
            for sid, g in self.conn.execute(
                "SELECT id, genome FROM solutions WHERE generation = ?", (generation,)
            )
        }

    def solution(self, sid: int) -> SolutionRow | None:
        """One solution (genome and parents decoded), or None."""
        row = self.conn.execute(
            "SELECT id, side, generation, genome, parents, size, digest FROM solutions"
            " WHERE id = ?",
            (sid,),
        ).fetchone()
        if row is None:
            return None
        id_, side, generation, genome, parents, size, digest = row
        genome = self._json(genome, f"the genome of solution {sid}")
        parents = self._json(parents, f"the parents of solution {sid}")
        if not isinstance(parents, list) or not all(isinstance(p, int) for p in parents):
            raise self._damaged(f"the parents of solution {sid} are not a list of ids")
        return SolutionRow(id_, side, generation, genome, tuple(parents), size, digest)

    # -- generations -----------------------------------------------------------------------

    def begin_generation(self, generation: int, side: str, state: dict[str, Any],
                         inserts: Sequence[InsertRow]) -> None:
        """Record a generation's start and its first checkpoint (the bootstrap), atomically."""
        inserts = self._typed_for(generation, inserts, InsertRow, "begin_generation")
        with self.conn:
            if self.conn.execute("SELECT 1 FROM generations WHERE generation = ?",
                                 (generation,)).fetchone():
                raise StoreError(f"{self.path}: generation {generation} was already started by "
                                 "another process; nothing was written")
            self.conn.execute(
                "INSERT INTO generations (generation, side, phase) VALUES (?, ?, 'search')",
                (generation, side),
            )
            self._checkpoint(generation, state, [], [], inserts)

    def generation_rows(self) -> list[GenerationRow]:
        """Every generation's row, in order, with JSON fields decoded."""
        rows = []
        for row in self.conn.execute(
                "SELECT generation, side, phase, evaluations, invalid, bootstrap, summary,"
                " timings FROM generations ORDER BY 1"):
            g, side, phase, evaluations, invalid, bootstrap = row[:6]
            decoded = []
            for key, text in zip(("summary", "timings"), row[6:], strict=True):
                value = self._json(text, f"the {key} of generation {g}")
                if not isinstance(value, dict):
                    raise self._damaged(f"the {key} of generation {g} is not a JSON object")
                decoded.append(value)
            if not isinstance(g, int) or side not in ("red", "blue") or phase not in (
                    "search", "tournament", "done") or not all(
                    isinstance(n, int) for n in (evaluations, invalid, bootstrap)):
                raise self._damaged(f"generation row {g!r} holds wrong values")
            rows.append(GenerationRow(g, side, phase, evaluations, invalid, bootstrap, *decoded))
        return rows

    def _typed_for(self, generation: int, rows: Iterable[Any], cls: type,
                   call: str) -> list[Any]:
        """:func:`typed_rows`, also refusing rows of another generation than the call's."""
        rows = typed_rows(rows, cls, call)
        for row in rows:
            if row.generation != generation:
                raise ValueError(f"RunStore.{call} of generation {generation} was given a "
                                 f"{cls.__name__} of generation {row.generation}")
        return rows

    def checkpoint(self, generation: int, state: dict[str, Any], solutions: Sequence[SolutionRow],
                   evaluations: Sequence[EvaluationRow] = (),
                   inserts: Sequence[InsertRow] = ()) -> None:
        """Store the search state with the solutions, evaluations and accepted archive inserts
        it accounts for, atomically."""
        solutions = typed_rows(solutions, SolutionRow, "checkpoint")
        evaluations = self._typed_for(generation, evaluations, EvaluationRow, "checkpoint")
        inserts = self._typed_for(generation, inserts, InsertRow, "checkpoint")
        with self.conn:
            self._checkpoint(generation, state, solutions, evaluations, inserts)

    def _insert_evaluations(self, rows: Sequence[EvaluationRow]) -> None:
        if rows:
            self.conn.executemany(
                "INSERT OR REPLACE INTO evaluations (generation, solution_id, task, fitness,"
                " valid, reason, status) VALUES (?, ?, ?, ?, ?, ?, ?)",
                [(r.generation, r.solution_id, r.task, r.fitness, int(r.valid), r.reason,
                  r.status) for r in rows],
            )

    def _checkpoint(self, generation: int, state: dict[str, Any],
                    solutions: Sequence[SolutionRow], evaluations: Sequence[EvaluationRow],
                    inserts: Sequence[InsertRow]) -> None:
        # a writer that was paused (or bypassed the lock) must not write a stale state back
        self._require_search(generation, "this checkpoint was not written")
        row = self.conn.execute("SELECT evaluations, state FROM checkpoints WHERE generation = ?",
                                (generation,)).fetchone()
        if row is not None:
            stored = self._state(generation, row[1])
            if (row[0] > state["evaluations"]
                    or stored.get("next_id", -1) > state["next_id"]
                    or stored.get("inserts", -1) > state["inserts"]):
                raise StoreError(
                    f"{self.path}: the stored checkpoint of generation {generation} is ahead of "
                    f"this one ({row[0]} evaluations, not {state['evaluations']}): another "
                    "process wrote this run meanwhile; this checkpoint was not written")
        self._insert_solutions(solutions)
        self.conn.executemany(
            "INSERT INTO inserts (generation, seq, task, solution_id, fitness, size, behaviour)"
            " VALUES (?, ?, ?, ?, ?, ?, ?)",
            [(r.generation, r.seq, r.task, r.solution_id, r.fitness, r.size, blob(r.behaviour))
             for r in inserts],
        )
        self._insert_evaluations(evaluations)
        self.conn.execute(
            "INSERT OR REPLACE INTO checkpoints (generation, evaluations, state) VALUES (?, ?, ?)",
            (generation, state["evaluations"], dump_state(state)),
        )
        self._set_meta("next_id", state["next_id"])

    def _require_search(self, generation: int, consequence: str) -> None:
        """Refuse a search write for a generation that is no longer searching (another
        process wrote this run meanwhile)."""
        phase = self.conn.execute("SELECT phase FROM generations WHERE generation = ?",
                                  (generation,)).fetchone()
        if phase is None or phase[0] != "search":
            raise StoreError(f"{self.path}: generation {generation} has moved past its search "
                             f"(another process wrote this run meanwhile); {consequence}")

    def _state(self, generation: int, data: Any) -> dict[str, Any]:
        """A stored checkpoint state, decoded as JSON; never unpickled."""
        if isinstance(data, bytes):  # this GAME writes text: a blob is an old pickle
            raise StoreError(
                f"{self.path} holds a checkpoint in the old pickled format, which GAME no "
                "longer loads (it could run code); start the run again, or take its completed "
                "generations as they are (game show, game analyze)")
        try:
            state = load_state(data)
        except (TypeError, ValueError):
            raise self._damaged(f"the checkpoint of generation {generation} is not valid "
                                "JSON") from None
        problem = state_problem(state)
        if problem:
            raise self._damaged(f"the checkpoint of generation {generation} {problem}")
        return state

    def load_checkpoint(self, generation: int) -> dict[str, Any] | None:
        """The last checkpoint of ``generation`` (JSON data), or None."""
        row = self.conn.execute(
            "SELECT state FROM checkpoints WHERE generation = ?", (generation,)
        ).fetchone()
        return None if row is None else self._state(generation, row[0])

    def inserts(self, generation: int) -> list[InsertRow]:
        """The checkpointed accepted inserts of a generation in progress, in ``seq`` order."""
        return self._same_dim([
            InsertRow(generation, q, t, s, f, z, self._unblob(b))
            for q, t, s, f, z, b in self.conn.execute(
                "SELECT seq, task, solution_id, fitness, size, behaviour FROM inserts"
                " WHERE generation = ? ORDER BY seq",
                (generation,),
            )
        ], "checkpointed insert")

    def _same_dim(self, rows: list[Any], what: str) -> list[Any]:
        """``rows`` (with a ``behaviour``), refusing behaviours of different lengths."""
        if rows and len({len(r.behaviour) for r in rows}) > 1:
            raise self._damaged(f"{what} behaviours have different lengths")
        return rows

    def end_search(
        self,
        generation: int,
        *,
        elites: Sequence[EliteRow],
        tasks: Sequence[int],
        solutions: Sequence[SolutionRow],
        evaluations: Sequence[EvaluationRow],
        counters: dict[str, Any],
        next_id: int,
    ) -> None:
        """Write a generation's elites and tasks and move it to the tournament phase, atomically."""
        elites = self._typed_for(generation, elites, EliteRow, "end_search")
        solutions = typed_rows(solutions, SolutionRow, "end_search")
        evaluations = self._typed_for(generation, evaluations, EvaluationRow, "end_search")
        with self.conn:
            self._require_search(generation, "its elites were not written")
            self._insert_solutions(solutions)
            self._insert_evaluations(evaluations)
            self.conn.executemany(
                "INSERT INTO elites (generation, task, cell, solution_id, fitness, size, behaviour)"
                " VALUES (?, ?, ?, ?, ?, ?, ?)",
                [(e.generation, e.task, e.cell, e.solution_id, e.fitness, e.size,
                  blob(e.behaviour)) for e in elites],
            )
            self._write_tasks(generation, tasks)
            self.conn.execute(
                "UPDATE generations SET phase = 'tournament', evaluations = ?, invalid = ?,"
                " bootstrap = ?, summary = ?, timings = ? WHERE generation = ?",
                (counters["evaluations"], counters["invalid"], counters["bootstrap"],
                 json.dumps(counters["summary"]), json.dumps(counters["timings"]), generation),
            )
            self.conn.execute("DELETE FROM checkpoints WHERE generation = ?", (generation,))
            self.conn.execute("DELETE FROM inserts WHERE generation = ?", (generation,))
            self._set_meta("next_id", next_id)

    def initial_tasks(self, side: str, solutions: Sequence[SolutionRow], tasks: Sequence[int],
                      next_id: int, *, generation: int = 0) -> None:
        """Write a generation of opponents (generation 0's random initial tasks, or those of a
        one-sided baseline's other side, see :mod:`game.schedule`): phase ``done`` with no
        search, atomically."""
        solutions = typed_rows(solutions, SolutionRow, "initial_tasks")
        with self.conn:
            self._insert_solutions(solutions)
            self.conn.execute(
                "INSERT INTO generations (generation, side, phase) VALUES (?, ?, 'done')",
                (generation, side),
            )
            self._write_tasks(generation, tasks)
            self._set_meta("next_id", next_id)

    def _write_tasks(self, generation: int, tasks: Sequence[int]) -> None:
        self.conn.executemany(
            "INSERT INTO tasks (generation, idx, solution_id) VALUES (?, ?, ?)",
            [(generation, i, int(sid)) for i, sid in enumerate(tasks)],
        )

    def tasks(self, generation: int) -> list[int]:
        """The solution ids of a generation's tasks, in order."""
        return [
            r[0]
            for r in self.conn.execute(
                "SELECT solution_id FROM tasks WHERE generation = ? ORDER BY idx", (generation,)
            )
        ]

    def elites(self, generation: int) -> list[EliteRow]:
        """A generation's final elites, by task and cell."""
        return self._same_dim([
            EliteRow(generation, t, c, s, f, z, self._unblob(b))
            for t, c, s, f, z, b in self.conn.execute(
                "SELECT task, cell, solution_id, fitness, size, behaviour FROM elites"
                " WHERE generation = ? ORDER BY task, cell",
                (generation,),
            )
        ], "elite")

    # -- tournaments -----------------------------------------------------------------------

    def tournament_count(self, generation: int) -> int:
        """How many duels of a generation's tournament are stored."""
        return self.conn.execute(
            "SELECT COUNT(*) FROM tournament WHERE generation = ?", (generation,)
        ).fetchone()[0]

    def add_duels(self, generation: int, rows: Sequence[DuelRow], *, start: int) -> None:
        """Append tournament duels, the first at place ``start`` of the generation's
        tournament (:meth:`tournament_count` when appending), atomically."""
        rows = typed_rows(rows, DuelRow, "add_duels")
        with self.conn:
            self.conn.executemany(
                "INSERT INTO tournament (generation, idx, red_id, blue_id, fitness_red,"
                " fitness_blue, valid, reason, features, behaviour)"
                " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                [(generation, start + n, *duel_values(row)) for n, row in enumerate(rows)],
            )

    def duels(self, generation: int) -> list[DuelRow]:
        """A generation's tournament duels in order, features and behaviours decoded."""
        out = []
        for idx, red, blue, f_red, f_blue, valid, reason, features, behaviour in self.conn.execute(
            "SELECT idx, red_id, blue_id, fitness_red, fitness_blue, valid, reason, features,"
            " behaviour FROM tournament WHERE generation = ? ORDER BY idx",
            (generation,),
        ):
            out.append(DuelRow(
                red, blue, f_red, f_blue, bool(valid), reason,
                self._json(features, f"the features of duel {idx}"),
                None if behaviour is None else self._unblob(behaviour)))
        if len({len(d.behaviour) for d in out if d.behaviour is not None}) > 1:
            raise self._damaged(f"tournament {generation}'s behaviours have different lengths")
        return out

    def finish_generation(self, generation: int, timings: dict[str, float]) -> None:
        """Mark a generation done, merging the tournament's timings."""
        with self.conn:
            row = self.conn.execute(
                "SELECT timings FROM generations WHERE generation = ?", (generation,)
            ).fetchone()
            if row is None:
                raise StoreError(f"{self.path}: generation {generation} is not in the store; "
                                 "another process changed this run meanwhile")
            merged = {**self._json(row[0], f"the timings of generation {generation}"), **timings}
            self.conn.execute(
                "UPDATE generations SET phase = 'done', timings = ? WHERE generation = ?",
                (json.dumps(merged), generation),
            )

    # -- derived tables (analysis) -----------------------------------------------------------

    def ensure_tables(self, schema: str) -> None:
        """Create the tables of ``schema`` (``CREATE TABLE IF NOT EXISTS`` statements).

        On a store opened read-only they are made as TEMP tables of this connection, filled
        with what the store already holds, so that an analysis computes without writing:
        unqualified names find the TEMP table first.
        """
        if self.writable:
            with self.conn:
                self.conn.executescript(schema)
            return
        existing = {r[0] for r in self.conn.execute("SELECT name FROM temp.sqlite_master")}
        names = re.findall(r"CREATE TABLE IF NOT EXISTS (\w+)", schema)
        self.conn.executescript(schema.replace("CREATE TABLE IF NOT EXISTS",
                                               "CREATE TEMP TABLE IF NOT EXISTS"))
        for name in names:
            if name in existing:
                continue
            mine = [r[1] for r in self.conn.execute(f"PRAGMA temp.table_info({name})")]
            theirs = [r[1] for r in self.conn.execute(f"PRAGMA main.table_info({name})")]
            if mine == theirs:
                with self.conn:
                    self.conn.execute(f"INSERT INTO temp.{name} SELECT * FROM main.{name}")


def open_run(directory: str | os.PathLike[str]) -> RunStore:
    """A run's store opened read-only (the public way to read a run: it changes nothing,
    creates no file, and works beside a live writer); close it when done, or use it as a
    context manager."""
    return RunStore.open(directory, mode="read")
