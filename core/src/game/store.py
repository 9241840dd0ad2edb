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

Safety (a store is data that people exchange, and runs are long):

- No pickle: checkpoints are JSON (:func:`dump_state`, exact for the generator's big
  integers), checked before use (:func:`_state_problem`). A pickled checkpoint is refused,
  never unpickled; a schema-1 store (pickled checkpoints) can be read (shown, analysed without
  caching) but not resumed or written. The schema version is checked on every open; a newer or
  unknown one is refused. Genomes are decoded and validated by the domain
  (:meth:`RunStore.decode_genomes`) before anything plays them.
- One writer per run directory: a writer (``game run``, ``game analyze``) holds an exclusive
  ``flock`` on ``DIR/run.lock`` (its PID and command written in it) for its lifetime; a second
  writer is refused naming that PID (a writer waits up to :data:`READER_WAIT_S` for readers
  that hold the shared lock, then is refused). ``next_id`` never decreases and a checkpoint
  older than the stored one is refused, so even a writer that bypassed the lock cannot move a
  run back.
- Readers (``mode="read"``) open with ``mode=ro`` (or ``immutable=1`` when no writer is active
  and the store has no ``-wal`` file, holding a shared lock so that no writer starts
  meanwhile): they never write, never set the journal mode and never create files beside the
  store.
- Every SQLite, JSON or blob error met while reading or writing becomes one
  :class:`StoreError` naming the file ("the store is damaged", "the disk is full", ...);
  a failed write is rolled back, so the store stays resumable.
- What a store holds is checked before it is used (:meth:`RunStore.check`): every open checks
  the schema and the config's types; ``game show`` and every writer (``game run --resume``,
  ``game analyze``, ``game report``, before anything is written: nothing is ever written into a
  damaged store) check in SQL that tasks, elites and duels name stored solutions and stored
  generations, and that behaviours are float32 blobs of one length per generation. Page-level
  damage is found by SQLite's ``PRAGMA quick_check``, which reads the whole file: measured on a
  128 MB store, 0.13 s when the file is in the page cache and 2.0 s when it is not (about
  1.6 s per 100 MB, over the 1 s per 100 MB a summary may cost), so writers and ``game analyze``
  always run it, and ``game show`` only on stores up to :data:`QUICK_CHECK_READ_BYTES` (under
  a second even from a cold disk); a larger store shown with damaged pages nobody reads shows.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import os
import re
import sqlite3
import stat
import time
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any
from urllib.parse import quote

import numpy as np

from .config import CORE_OPTIONS, ConfigError, _typed
from .errors import StoreError  # noqa: F401 (re-exported)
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

#: 2: checkpoints are JSON (1: pickled, refused since it could run code)
SCHEMA_VERSION = 2
#: schemas that can still be read (never resumed nor written)
READABLE_SCHEMAS = (1, 2)
FILENAME = "run.sqlite"
LOCKNAME = "run.lock"
#: how long a writer waits for read commands (``game show``...) that hold the shared lock
READER_WAIT_S = 10.0
#: the largest store that readers (``game show``) check page by page (``PRAGMA quick_check``,
#: about 1.6 s per 100 MB from a cold disk); writers check every store
QUICK_CHECK_READ_BYTES = 48 * 2**20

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


def blob(array: np.ndarray) -> bytes:
    """A behaviour as a float32 blob."""
    return np.ascontiguousarray(array, dtype=np.float32).tobytes()


def damaged(where: Any, what: str) -> StoreError:
    """The one-line error for a damaged store at ``where``: ``what`` is wrong with it."""
    return StoreError(f"{where}: the store is damaged ({what}); restore it from a copy or run the "
                      "experiment again")


def unblob(data: bytes, where: Any = "the run store") -> np.ndarray:
    """A float32 blob back as a 1-D array; :class:`StoreError` for a blob that is none."""
    if not isinstance(data, bytes | memoryview) or len(data) % 4:
        size = len(data) if isinstance(data, bytes | str) else type(data).__name__
        raise StoreError(f"{where}: the store is damaged (a behaviour holds {size} bytes, not "
                         "float32 values); restore it from a copy or run again")
    return np.frombuffer(data, dtype=np.float32).copy()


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


# -- checkpoint state as JSON (exact) ------------------------------------------------------

def _plain(value: Any) -> Any:
    """``value`` as JSON data, exactly: big ints stay ints, arrays and tuples are tagged."""
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, np.ndarray):
        return {"__ndarray__": value.dtype.str, "shape": list(value.shape),
                "data": [_plain(v) for v in value.ravel().tolist()]}
    if isinstance(value, tuple):
        return {"__tuple__": [_plain(v) for v in value]}
    if isinstance(value, list):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        if not all(isinstance(k, str) for k in value):
            raise TypeError(f"checkpoint state keys must be strings: {list(value)[:5]}")
        if "__ndarray__" in value or "__tuple__" in value:
            raise TypeError("checkpoint state uses a reserved key (__ndarray__, __tuple__)")
        return {k: _plain(v) for k, v in value.items()}
    raise TypeError(f"checkpoint state holds a {type(value).__name__}, which has no exact JSON "
                    "form")


def _unplain(d: dict[str, Any]) -> Any:
    if "__ndarray__" in d:
        dtype = np.dtype(d["__ndarray__"])
        if dtype.kind not in "biufc" or dtype.itemsize > 16:  # numbers only: no objects
            raise ValueError(f"an array of dtype {dtype} in a checkpoint")
        return np.array(d["data"], dtype=dtype).reshape(d["shape"])
    if "__tuple__" in d:
        return tuple(d["__tuple__"])
    return d


#: the generators a checkpoint's ``rng`` may name (numpy's; default_rng makes PCG64)
BIT_GENERATORS = ("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64")
_COUNTERS = ("evaluations", "invalid", "bootstrap", "inserts", "next_id")


def _state_problem(state: Any) -> str | None:
    """What is wrong with a decoded checkpoint state (None: a search can resume from it)."""
    if not isinstance(state, dict):
        return "is not a JSON object"
    for key in _COUNTERS:
        value = state.get(key)
        if not isinstance(value, int) or isinstance(value, bool) or value < 0:
            return f"has no valid counter {key!r}"
    reasons, timings = state.get("invalid_reasons"), state.get("timings")
    if not isinstance(reasons, dict) or not all(
            isinstance(v, int) and not isinstance(v, bool) for v in reasons.values()):
        return "has no valid invalid_reasons"
    if not isinstance(timings, dict) or not all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in timings.values()):
        return "has no valid timings"
    rng = state.get("rng")
    if not isinstance(rng, dict) or rng.get("bit_generator") not in BIT_GENERATORS:
        return f"names no known random generator (one of {', '.join(BIT_GENERATORS)})"
    try:
        getattr(np.random, rng["bit_generator"])().state = rng
    except (TypeError, ValueError, KeyError, OverflowError) as exc:
        return f"holds a random generator state that numpy refuses ({exc})"
    return None


def dump_state(state: dict[str, Any]) -> str:
    """A checkpoint state (the generator state and counters) as JSON text, exactly."""
    return json.dumps(_plain(state), sort_keys=True)


def load_state(text: str) -> dict[str, Any]:
    """The inverse of :func:`dump_state` (plain data only: nothing is executed)."""
    return json.loads(text, object_hook=_unplain)


# -- the lock: one writer per run directory --------------------------------------------------

class _Lock:
    """A ``flock`` on ``DIR/run.lock``, shared by every store of this process on that file."""

    held: dict[str, _Lock] = {}

    def __init__(self, key: str, fd: int, exclusive: bool):
        self.key, self.fd, self.exclusive, self.count = key, fd, exclusive, 1

    @classmethod
    def writer(cls, directory: Path, command: str) -> _Lock:
        """The exclusive lock of ``directory`` (waits a little for readers, then refuses)."""
        path = directory / LOCKNAME
        key = os.path.realpath(path)
        lock = cls.held.get(key)
        if lock is not None and lock.exclusive:  # this process writes it already
            lock.count += 1
            return lock
        if lock is None:
            try:  # never through a link: a planted run.lock must not truncate another file
                fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC | os.O_NOFOLLOW, 0o644)
            except OSError as exc:
                why = ("it is a symbolic link; remove it" if path.is_symlink()
                       else "the run directory must be writable")
                raise StoreError(f"cannot write {path}: {exc.strerror}; {why}") from None
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                os.close(fd)
                raise StoreError(f"{path} is not a regular file; remove it")
        else:
            fd = lock.fd
        deadline = time.monotonic() + READER_WAIT_S
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:
                pass
            holder = cls._holder(path)
            if holder is not None:
                if lock is None:
                    os.close(fd)
                raise StoreError(f"{directory} is being written by process {holder}; wait for "
                                 "it or stop it")
            if time.monotonic() > deadline:
                if lock is None:
                    os.close(fd)
                raise StoreError(f"{directory} is being read by another process (game show, "
                                 "lineage, compare...); try again when it has finished")
            time.sleep(0.05)
        try:
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()} ({command})\n".encode(), 0)
        except OSError as exc:
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)
            raise StoreError(f"cannot write {path}: {exc.strerror}") from None
        if lock is None:
            lock = cls.held[key] = cls(key, fd, True)
        else:
            lock.exclusive, lock.count = True, lock.count + 1
        return lock

    @staticmethod
    def _holder(path: Path) -> str | None:
        """The writer holding ``path`` ("PID (command)"), or None when only readers hold it."""
        try:
            fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC | os.O_NOFOLLOW)
        except OSError:
            return "another process"
        try:
            try:
                fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
            except BlockingIOError:  # an exclusive holder: a writer
                text = os.pread(fd, 200, 0).decode(errors="replace").strip()
                text = "".join(c if c.isprintable() else "?" for c in text)[:100]
                return text or "another process"
            fcntl.flock(fd, fcntl.LOCK_UN)
            return None
        finally:
            os.close(fd)

    @classmethod
    def reader(cls, directory: Path) -> tuple[_Lock | None, bool]:
        """A shared lock (never creating ``run.lock``) and whether a writer is active."""
        path = directory / LOCKNAME
        key = os.path.realpath(path)
        lock = cls.held.get(key)
        if lock is not None:
            lock.count += 1
            return lock, lock.exclusive
        try:
            fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC | os.O_NOFOLLOW | os.O_NONBLOCK)
        except OSError:  # no lock file (or a link): no writer of this version opened it here
            return None, False
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            return None, True
        lock = cls.held[key] = cls(key, fd, False)
        return lock, False

    def release(self) -> None:
        self.count -= 1
        if self.count > 0:
            return
        del self.held[self.key]
        with contextlib.suppress(OSError):
            if self.exclusive:
                os.ftruncate(self.fd, 0)
            fcntl.flock(self.fd, fcntl.LOCK_UN)
        os.close(self.fd)


# -- errors: one line naming the file ------------------------------------------------------

def _translate(path: Path, exc: sqlite3.Error) -> StoreError:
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
def _guard(path: Path) -> Iterator[None]:
    try:
        yield
    except sqlite3.Error as exc:
        raise _translate(path, exc) from None


class _Cursor:
    """A cursor whose rows are fetched under the store's error translation."""

    def __init__(self, cursor: sqlite3.Cursor, path: Path):
        self._cursor, self._path = cursor, path

    def __iter__(self) -> Iterator[Any]:
        with _guard(self._path):
            yield from self._cursor

    def fetchone(self) -> Any:
        with _guard(self._path):
            return self._cursor.fetchone()

    def fetchall(self) -> list[Any]:
        with _guard(self._path):
            return self._cursor.fetchall()

    def fetchmany(self, size: int = 1) -> list[Any]:
        with _guard(self._path):
            return self._cursor.fetchmany(size)

    def __getattr__(self, name: str) -> Any:
        return getattr(self._cursor, name)


class Connection:
    """A ``sqlite3.Connection`` whose every error is a one-line :class:`StoreError` naming
    the store (damaged, disk full, read-only, ...); ``with conn:`` is one transaction."""

    def __init__(self, conn: sqlite3.Connection, path: Path):
        self.raw, self.path = conn, path

    def execute(self, sql: str, params: Any = ()) -> _Cursor:
        with _guard(self.path):
            return _Cursor(self.raw.execute(sql, params), self.path)

    def executemany(self, sql: str, rows: Iterable[Any]) -> _Cursor:
        with _guard(self.path):
            return _Cursor(self.raw.executemany(sql, rows), self.path)

    def executescript(self, script: str) -> _Cursor:
        with _guard(self.path):
            return _Cursor(self.raw.executescript(script), self.path)

    def commit(self) -> None:
        with _guard(self.path):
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
            raise _translate(self.path, error) from None

    def close(self) -> None:
        self.raw.close()

    def __getattr__(self, name: str) -> Any:
        return getattr(self.raw, name)


class RunStore:
    """One run's SQLite store. Use :meth:`create` for a new run, :meth:`open` to read or resume.

    ``writable``: False for a store opened to read (``mode="read"``, or ``mode="cache"`` on a
    store that cannot be written); ``read_only_reason`` then says why, in words.
    """

    def __init__(self, path: Path, conn: sqlite3.Connection | Connection, *,
                 lock: _Lock | None = None, writable: bool = True, read_only_reason: str = ""):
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
        lock = _Lock.writer(directory, command)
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
        lock, writer_active = _Lock.reader(path.parent)
        wal = path.with_name(path.name + "-wal")
        # immutable: no lock, no -wal/-shm created; only while no writer can change the file
        how = "mode=ro" if writer_active or wal.exists() else "mode=ro&immutable=1"
        try:
            with _guard(path):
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
        lock = _Lock.writer(path.parent, command)
        raw = None
        try:
            with _guard(path):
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
            with _guard(path):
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
        schema, or missing tables."""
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
        if not isinstance(config, dict) or not isinstance(config.get("plugin"), str):
            raise self._damaged("the config in meta is not a run's settings")
        self._check_config_types(config)
        return version

    def _check_config_types(self, config: dict[str, Any]) -> None:
        """Refuse a stored config whose core settings have the wrong types (``n_gen="ten"``):
        only types, since a config a newer GAME wrote may hold keys and bounds this one lacks."""

        for key, option in CORE_OPTIONS.items():
            if key in config:
                try:
                    _typed(key, config[key], option.default)
                except ConfigError:
                    raise self._damaged(f"the config in meta has {key} = {config[key]!r}, not "
                                        f"a {type(option.default).__name__}") from None
        for key in ("components", "domain", "descriptor"):
            if not isinstance(config.get(key, {}), dict):
                raise self._damaged(f"the config in meta has {key} = {config[key]!r}, not a "
                                    "table")

    def check(self, pages: bool | None = None) -> None:
        """Refuse a damaged store with one :class:`StoreError` naming it ("the store is
        damaged (...)"), cheaply, in SQL: tasks, elites and tournament duels that name a
        solution or a generation the store does not hold, and behaviours that are not float32
        blobs of one length per generation. ``pages``: also run SQLite's ``PRAGMA
        quick_check`` (reads the whole file; ``None``: only on stores up to
        :data:`QUICK_CHECK_READ_BYTES`)."""
        if pages is None:
            try:
                pages = self.path.stat().st_size <= QUICK_CHECK_READ_BYTES
            except OSError:
                pages = False
        if pages:
            problems = [r[0] for r in self.conn.execute("PRAGMA quick_check(1)")]
            if problems != ["ok"]:
                first = " ".join(str(problems[0] if problems else "no answer").split())[:200]
                raise self._damaged(f"SQLite's quick_check fails: {first}")
        for table, what, column in (("tasks", "task", "idx"), ("elites", "elite", "cell"),
                                    ("tournament", "duel", "idx")):
            for ref in (("red_id", "blue_id") if table == "tournament" else ("solution_id",)):
                row = self.conn.execute(
                    f"SELECT generation, {column}, {ref} FROM {table} WHERE NOT EXISTS"
                    f" (SELECT 1 FROM solutions WHERE id = {table}.{ref}) LIMIT 1").fetchone()
                if row is not None:
                    raise self._damaged(f"{what} {row[1]} of generation {row[0]} names solution "
                                        f"{row[2]}, which is not in the solutions table")
            row = self.conn.execute(
                f"SELECT generation FROM {table} WHERE NOT EXISTS (SELECT 1 FROM generations"
                f" WHERE generation = {table}.generation) LIMIT 1").fetchone()
            if row is not None:
                raise self._damaged(f"generation {row[0]} has {table} but no row in the "
                                    "generations table")
        for table, what in (("elites", "elite"), ("tournament", "duel")):
            row = self.conn.execute(
                f"SELECT generation, typeof(behaviour), length(behaviour) FROM {table}"
                " WHERE behaviour IS NOT NULL AND (typeof(behaviour) != 'blob'"
                " OR length(behaviour) % 4 != 0) LIMIT 1").fetchone()
            if row is not None:
                raise self._damaged(f"a{'n' if what[0] == 'e' else ''} {what} behaviour of "
                                    f"generation {row[0]} is a {row[1]} of {row[2]} bytes, not "
                                    "float32 values")
            row = self.conn.execute(
                f"SELECT generation FROM {table} WHERE behaviour IS NOT NULL GROUP BY generation"
                " HAVING COUNT(DISTINCT length(behaviour)) > 1 LIMIT 1").fetchone()
            if row is not None:
                raise self._damaged(f"the {what} behaviours of generation {row[0]} have "
                                    "different lengths")

    @staticmethod
    def _connect(path: Path) -> sqlite3.Connection:
        conn = sqlite3.connect(path, isolation_level="DEFERRED")
        conn.execute("PRAGMA journal_mode=WAL")
        conn.execute("PRAGMA synchronous=NORMAL")
        conn.execute("PRAGMA busy_timeout=10000")
        return conn

    def _json(self, text: Any, what: str) -> Any:
        try:
            return json.loads(text)
        except (TypeError, ValueError):
            raise self._damaged(f"{what} is not valid JSON") from None

    def _damaged(self, what: str) -> StoreError:
        return damaged(self.path, what)

    def _unblob(self, data: Any) -> np.ndarray:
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
        problem = _state_problem(state)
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
