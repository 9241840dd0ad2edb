"""The run store: one SQLite file per run (``DIR/run.sqlite``, WAL journal).

It holds the config and code versions (table ``meta``), every solution that entered an
archive or became a task, with its parents (``solutions``: the lineage; ancestors of elites are
always stored, since parents are drawn from archives), per-generation summaries
(``generations``), tasks (``tasks``), final elites (``elites``), tournament duels
(``tournament``), log lines (``events``), and the checkpoint of the generation in progress
(``checkpoints``: random state and counters; ``inserts``: the archive inserts accepted so
far, replayed on resume, see :mod:`game.search`). Behaviours are float32 blobs
(``numpy.frombuffer(blob, numpy.float32)``); genomes, parents, features and timings are JSON
text. Frames are never stored: duels are deterministic, so they are re-rendered.

Crash safety: every write is one SQLite transaction, and the search writes its solutions only
in the same transaction as the checkpoint that accounts for them, so a process killed at any
moment (SIGKILL included) leaves a readable store whose last checkpoint is consistent; resuming
from it reproduces the uninterrupted run exactly.

Departure from DESIGN.md section 5: candidates that entered no archive are not stored unless
``store_all`` is set, because they cannot be ancestors of anything and would dominate the file
(100,000 per generation at paper scale). Their ids are still allocated, so ids stay identical.
"""

from __future__ import annotations

import json
import os
import pickle
import sqlite3
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .errors import StoreError  # noqa: F401 (re-exported)

SCHEMA_VERSION = 1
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



def blob(array: np.ndarray) -> bytes:
    """A behaviour as a float32 blob."""
    return np.ascontiguousarray(array, dtype=np.float32).tobytes()


def unblob(data: bytes) -> np.ndarray:
    """A float32 blob back as a 1-D array."""
    return np.frombuffer(data, dtype=np.float32).copy()


class RunStore:
    """One run's SQLite store. Use :meth:`create` for a new run, :meth:`open` to read or resume."""

    def __init__(self, path: Path, conn: sqlite3.Connection):
        self.path = path
        self.conn = conn

    # -- opening ---------------------------------------------------------------------------

    @classmethod
    def create(cls, directory: str | os.PathLike[str], meta: dict[str, Any]) -> RunStore:
        """A new store in ``directory`` (created); refuses a directory that holds a run."""
        directory = Path(directory)
        path = directory / FILENAME
        if path.exists():
            raise StoreError(
                f"{directory} already holds a run; use --resume {directory} or another --out"
            )
        directory.mkdir(parents=True, exist_ok=True)
        # built under a temporary name and renamed, so a run.sqlite that exists is complete
        partial = directory / (FILENAME + ".partial")
        partial.unlink(missing_ok=True)
        conn = sqlite3.connect(partial)
        with conn:
            conn.executescript(SCHEMA)
            conn.executemany(
                "INSERT INTO meta (key, value) VALUES (?, ?)",
                [(k, json.dumps(v)) for k, v in {**meta, "schema": SCHEMA_VERSION}.items()],
            )
        conn.close()
        os.replace(partial, path)
        return cls(path, cls._connect(path))

    @classmethod
    def open(cls, directory: str | os.PathLike[str]) -> RunStore:
        """The store of an existing run directory (or a path to its ``run.sqlite``)."""
        path = Path(directory)
        if path.is_dir():
            path = path / FILENAME
        if not path.is_file():
            raise StoreError(f"no run found at {directory} (expected {path})")
        store = cls(path, cls._connect(path))
        try:
            store.meta("schema")
        except (sqlite3.DatabaseError, KeyError):
            raise StoreError(f"{path} is not a GAME run store") from None
        return store

    @staticmethod
    def _connect(path: Path) -> sqlite3.Connection:
        conn = sqlite3.connect(path, isolation_level="DEFERRED")
        conn.execute("PRAGMA journal_mode=WAL")
        conn.execute("PRAGMA synchronous=NORMAL")
        conn.execute("PRAGMA busy_timeout=10000")
        return conn

    def close(self) -> None:
        """Close the connection."""
        self.conn.close()

    # -- meta and events -------------------------------------------------------------------

    def meta(self, key: str) -> Any:
        """A meta value (JSON-decoded); KeyError when absent."""
        row = self.conn.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        if row is None:
            raise KeyError(key)
        return json.loads(row[0])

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

    def events(self) -> list[tuple[int | None, str]]:
        """All log lines in order."""
        return list(self.conn.execute("SELECT generation, message FROM events ORDER BY id"))

    # -- solutions -------------------------------------------------------------------------

    def _insert_solutions(self, rows: Iterable[Sequence[Any]]) -> None:
        self.conn.executemany(
            "INSERT OR IGNORE INTO solutions (id, side, generation, genome, parents, size, digest)"
            " VALUES (?, ?, ?, ?, ?, ?, ?)",
            rows,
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
                out[sid] = json.loads(genome)
        return out

    def generation_genomes(self, generation: int) -> dict[int, Any]:
        """Serialised genomes of the solutions created in ``generation``."""
        return {
            sid: json.loads(g)
            for sid, g in self.conn.execute(
                "SELECT id, genome FROM solutions WHERE generation = ?", (generation,)
            )
        }

    def solution(self, sid: int) -> dict[str, Any] | None:
        """One solution row as a dict (genome and parents decoded), or None."""
        row = self.conn.execute(
            "SELECT id, side, generation, genome, parents, size, digest FROM solutions"
            " WHERE id = ?",
            (sid,),
        ).fetchone()
        if row is None:
            return None
        keys = ("id", "side", "generation", "genome", "parents", "size", "digest")
        out = dict(zip(keys, row, strict=True))
        out["genome"] = json.loads(out["genome"])
        out["parents"] = json.loads(out["parents"])
        return out

    # -- generations -----------------------------------------------------------------------

    def begin_generation(self, generation: int, side: str, state: dict[str, Any],
                         inserts: Sequence[Sequence[Any]]) -> None:
        """Record a generation's start and its first checkpoint (the bootstrap), atomically."""
        with self.conn:
            self.conn.execute(
                "INSERT INTO generations (generation, side, phase) VALUES (?, ?, 'search')",
                (generation, side),
            )
            self._checkpoint(generation, state, [], [], inserts)

    def generation_rows(self) -> list[dict[str, Any]]:
        """Every generation's row, in order, with JSON fields decoded."""
        keys = ("generation", "side", "phase", "evaluations", "invalid", "bootstrap", "summary",
                "timings")
        rows = []
        for row in self.conn.execute(f"SELECT {', '.join(keys)} FROM generations ORDER BY 1"):
            d = dict(zip(keys, row, strict=True))
            d["summary"] = json.loads(d["summary"])
            d["timings"] = json.loads(d["timings"])
            rows.append(d)
        return rows

    def checkpoint(self, generation: int, state: dict[str, Any], solutions: Sequence[Sequence[Any]],
                   evaluations: Sequence[Sequence[Any]] = (),
                   inserts: Sequence[Sequence[Any]] = ()) -> None:
        """Store the search state with the solutions, evaluations and accepted archive inserts
        it accounts for, atomically."""
        with self.conn:
            self._checkpoint(generation, state, solutions, evaluations, inserts)

    def _checkpoint(self, generation: int, state: dict[str, Any],
                    solutions: Sequence[Sequence[Any]], evaluations: Sequence[Sequence[Any]],
                    inserts: Sequence[Sequence[Any]]) -> None:
        self._insert_solutions(solutions)
        self.conn.executemany(
            "INSERT INTO inserts VALUES (?, ?, ?, ?, ?, ?, ?)",
            [(generation, *row) for row in inserts],
        )
        if evaluations:
            self.conn.executemany(
                "INSERT OR REPLACE INTO evaluations VALUES (?, ?, ?, ?, ?, ?, ?)", evaluations
            )
        self.conn.execute(
            "INSERT OR REPLACE INTO checkpoints (generation, evaluations, state) VALUES (?, ?, ?)",
            (generation, state["evaluations"], pickle.dumps(state, protocol=5)),
        )
        self._set_meta("next_id", state["next_id"])

    def load_checkpoint(self, generation: int) -> dict[str, Any] | None:
        """The last checkpoint of ``generation``, or None."""
        row = self.conn.execute(
            "SELECT state FROM checkpoints WHERE generation = ?", (generation,)
        ).fetchone()
        return None if row is None else pickle.loads(row[0])

    def inserts(self, generation: int) -> list[tuple[int, int, float, float, np.ndarray]]:
        """The checkpointed accepted inserts of a generation in progress, in order:
        (task, solution id, fitness, size, behaviour)."""
        return [
            (t, s, f, z, unblob(b))
            for t, s, f, z, b in self.conn.execute(
                "SELECT task, solution_id, fitness, size, behaviour FROM inserts"
                " WHERE generation = ? ORDER BY seq",
                (generation,),
            )
        ]

    def end_search(
        self,
        generation: int,
        *,
        elites: Sequence[Sequence[Any]],
        tasks: Sequence[int],
        solutions: Sequence[Sequence[Any]],
        evaluations: Sequence[Sequence[Any]],
        counters: dict[str, Any],
        next_id: int,
    ) -> None:
        """Write a generation's elites and tasks and move it to the tournament phase, atomically."""
        with self.conn:
            self._insert_solutions(solutions)
            if evaluations:
                self.conn.executemany(
                    "INSERT OR REPLACE INTO evaluations VALUES (?, ?, ?, ?, ?, ?, ?)", evaluations
                )
            self.conn.executemany(
                "INSERT INTO elites (generation, task, cell, solution_id, fitness, size, behaviour)"
                " VALUES (?, ?, ?, ?, ?, ?, ?)",
                [(generation, *row) for row in elites],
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

    def initial_tasks(self, side: str, solutions: Sequence[Sequence[Any]], tasks: Sequence[int],
                      next_id: int) -> None:
        """Write generation 0 (the random initial tasks), atomically."""
        with self.conn:
            self._insert_solutions(solutions)
            self.conn.execute(
                "INSERT INTO generations (generation, side, phase) VALUES (0, ?, 'done')", (side,)
            )
            self._write_tasks(0, tasks)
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

    def elites(self, generation: int) -> list[tuple[int, int, int, float, float, np.ndarray]]:
        """A generation's final elites: (task, cell, solution id, fitness, size, behaviour)."""
        return [
            (t, c, s, f, z, unblob(b))
            for t, c, s, f, z, b in self.conn.execute(
                "SELECT task, cell, solution_id, fitness, size, behaviour FROM elites"
                " WHERE generation = ? ORDER BY task, cell",
                (generation,),
            )
        ]

    # -- tournaments -----------------------------------------------------------------------

    def tournament_count(self, generation: int) -> int:
        """How many duels of a generation's tournament are stored."""
        return self.conn.execute(
            "SELECT COUNT(*) FROM tournament WHERE generation = ?", (generation,)
        ).fetchone()[0]

    def add_duels(self, generation: int, rows: Sequence[Sequence[Any]]) -> None:
        """Append tournament duels ``(idx, red_id, blue_id, f_red, f_blue, valid, reason,
        features_json, behaviour_blob)``, atomically."""
        with self.conn:
            self.conn.executemany(
                "INSERT INTO tournament VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                [(generation, *row) for row in rows],
            )

    def duels(self, generation: int) -> list[dict[str, Any]]:
        """A generation's tournament duels in order, behaviours decoded."""
        keys = ("idx", "red_id", "blue_id", "fitness_red", "fitness_blue", "valid", "reason",
                "features", "behaviour")
        out = []
        for row in self.conn.execute(
            f"SELECT {', '.join(keys)} FROM tournament WHERE generation = ? ORDER BY idx",
            (generation,),
        ):
            d = dict(zip(keys, row, strict=True))
            d["valid"] = bool(d["valid"])
            d["features"] = json.loads(d["features"])
            d["behaviour"] = None if d["behaviour"] is None else unblob(d["behaviour"])
            out.append(d)
        return out

    def finish_generation(self, generation: int, timings: dict[str, float]) -> None:
        """Mark a generation done, merging the tournament's timings."""
        with self.conn:
            row = self.conn.execute(
                "SELECT timings FROM generations WHERE generation = ?", (generation,)
            ).fetchone()
            merged = {**json.loads(row[0]), **timings}
            self.conn.execute(
                "UPDATE generations SET phase = 'done', timings = ? WHERE generation = ?",
                (json.dumps(merged), generation),
            )
