"""Hostile-user audit of the ``game`` command line (issue #15): count what a careless or
hostile user meets, per category, as tried / clean / traceback / wrong / lost.

    python benchmarks/hostile.py [--jobs 2] [--only 4,10] [--match TEXT] [--verbose]
                                 [--json FILE] [--keep] [--list]
    python benchmarks/hostile.py --table FILE.json [MORE.json ...] [--verbose]

Every check runs ``python -m game ...`` in subprocesses (a timeout each, a fresh temporary
directory each) and is judged by what a user would notice:

- **clean**: the intended success, or a refusal with exactly one ``Error:`` line on stderr,
  no traceback, nothing written that should not be, the documented exit status;
- **traceback**: ``Traceback (most recent call last)`` in the output, or a hang past the
  timeout (the evidence then says "hang");
- **wrong**: no traceback but the wrong thing (a bad option accepted, a user's file deleted,
  the crafted pickle ran, exit 0 on a corrupted store, NaN in JSON, a process left behind, a
  directory made for a refused run, ...);
- **lost**: data already stored was lost or corrupted (a store's content, or a user's files,
  before and after).

Tiny blotto runs (made once, copied per check) are the base stores; hearthbreaker and
parabellum only where a check needs them. The interpreter running this script runs the
checks, and subprocesses inherit ``PYTHONPATH``: to audit another tree, put its sources first
on ``PYTHONPATH``.

Adding a check: write a function of one argument ``t`` (a :class:`Trial`: ``t.game(...)``
runs the CLI, ``t.store("blotto")`` copies a base store) returning a verdict from
:func:`refused`, :func:`succeeded`, :func:`either`, or ``("wrong", "why")``, and decorate it
with ``@check(CATEGORY)``; or add a row to one of the tables (``BAD_SETTINGS``,
``CORRUPTIONS``, ``BAD_OPTIONS``, ...).
"""

from __future__ import annotations

import argparse
import base64
import concurrent.futures
import json
import os
import pickle
import re
import resource
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time
import traceback
import uuid
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

CATEGORIES = {
    1: "code execution from a run store",
    2: "no lock on a run directory",
    3: "report deletes the user's files",
    4: "corrupted stores, unwritable paths, disk full",
    5: "bad settings accepted by game run",
    6: "broken evaluator or worker",
    7: "signals and worker processes",
    8: "plugins",
    9: "bounded work",
    10: "options silently wrong",
    11: "report escaping store values",
    12: "docs",
}
VERDICTS = ("clean", "traceback", "wrong", "lost")
TAG = "HOSTILE_AUDIT_TAG"
REPO = Path(__file__).resolve().parent.parent
TINY = ["--set", "n_gen=2", "--set", "n_task=4", "--set", "n_cell=4", "--set", "budget=64",
        "--executor", "serial", "--quiet"]
#: a run slow enough to be interrupted (work_ms burns CPU; results do not depend on it)
SLOW_SETS = ["n_gen=2", "n_task=4", "n_cell=4", "budget=128", "checkpoint_every=16",
             "batch_size=8"]
SLOW = [x for s in SLOW_SETS for x in ("--set", s)] + ["--set", "domain.work_ms=25", "--quiet"]
SLOW_REF = [x for s in SLOW_SETS for x in ("--set", s)] + ["--executor", "serial", "--quiet"]
XSS = "<script>alert(1)</script>"
XSS2 = '<img src=x onerror=alert(1)>'


# -- running the CLI ------------------------------------------------------------------------


@dataclass
class Proc:
    """What one ``game`` command did."""

    args: list[str]
    rc: int | None
    out: str
    err: str
    seconds: float
    hang: bool = False
    leftover: list[str] = field(default_factory=list)

    @property
    def text(self) -> str:
        return self.out + "\n" + self.err

    @property
    def traceback(self) -> bool:
        return "Traceback (most recent call last)" in self.text

    def error_lines(self) -> list[str]:
        return [ln for ln in self.err.splitlines() if ln.startswith("Error:")]

    def cmd(self) -> str:
        return "game " + " ".join(a if len(a) < 60 else a[:57] + "..." for a in self.args)


def _tagged(tag: str) -> list[tuple[int, str]]:
    """Live processes whose environment carries ``tag`` or ``tag.N`` (what a check, or one
    command of it, started)."""
    found = []
    needle = f"{TAG}={tag}".encode()
    for d in os.listdir("/proc"):
        if not d.isdigit():
            continue
        try:
            with open(f"/proc/{d}/environ", "rb") as f:
                env = f.read()
            if not any(v == needle or v.startswith(needle + b".") for v in env.split(b"\0")):
                continue
            with open(f"/proc/{d}/stat") as f:
                if f.read().rsplit(")", 1)[1].split()[0] == "Z":
                    continue  # a zombie is dead
            with open(f"/proc/{d}/cmdline", "rb") as f:
                cmdline = f.read().replace(b"\0", b" ").decode(errors="replace").strip()
        except OSError:
            continue
        found.append((int(d), cmdline))
    return found


def _kill(pids) -> None:
    for pid in pids:
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass


def _preexec(fsize: int | None, mem: int | None, user: bool, cpus: set[int] | None):
    def setup():
        if fsize is not None:
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # writes fail with EFBIG instead
            resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))
        if mem is not None:
            resource.setrlimit(resource.RLIMIT_AS, (mem, mem))
        if cpus is not None:
            os.sched_setaffinity(0, cpus)
    return setup


class Trial:
    """One check's sandbox: a fresh directory, and the CLI run inside it."""

    def __init__(self, suite: Suite, name: str):
        self.suite = suite
        self.dir = Path(tempfile.mkdtemp(prefix="c-", dir=suite.root))
        os.chmod(self.dir, 0o755)
        self.tag = f"{name[:40]}-{uuid.uuid4().hex[:8]}"
        self.env = dict(os.environ)
        self.env.pop("GAME_LOAD_PLUGINS", None)
        self.env.update({TAG: self.tag, "HOME": str(suite.home), "MPLCONFIGDIR": str(suite.home),
                         "PYTHONUNBUFFERED": "1", "COLUMNS": "200", "NO_COLOR": "1"})
        self.procs: list[Proc] = []
        self.started = 0

    def path(self, *parts: str) -> Path:
        return self.dir.joinpath(*parts)

    def store(self, name: str, as_name: str | None = None) -> Path:
        """A copy of base store ``name`` in this trial's directory."""
        src = self.suite.bases.get(name)
        if src is None:
            raise Skip(f"base store {name!r} could not be made")
        dst = self.dir / (as_name or name)
        shutil.copytree(src, dst)
        for p in [dst, *dst.rglob("*")]:
            os.chmod(p, 0o777 if p.is_dir() else 0o666)
        return dst

    def start(self, *args: Any, env: dict[str, str] | None = None, fsize: int | None = None,
              mem: int | None = None, user: bool = False, cpus: set[int] | None = None,
              cwd: Path | None = None) -> subprocess.Popen:
        """Start ``game ARGS`` in the background (its own session)."""
        self.started += 1
        full = {**self.env, **(env or {}), TAG: f"{self.tag}.{self.started}"}
        argv = [sys.executable, "-m", "game", *map(str, args)]
        if user:  # root without the capabilities that ignore file modes: read-only is read-only
            if not shutil.which("setpriv"):
                raise Skip("setpriv (util-linux) is needed to drop root's file capabilities")
            argv = ["setpriv", "--bounding-set", "-dac_override,-dac_read_search,-fowner,"
                    "-chown,-linux_immutable", "--", *argv]
        # files, not pipes: a worker left behind must not look like a hang of the command;
        # pipes under a file-size limit, which would stop the command's own messages too
        if fsize is None:
            out, err = tempfile.TemporaryFile(), tempfile.TemporaryFile()
        else:
            out = err = subprocess.PIPE
        popen = subprocess.Popen(
            argv, cwd=cwd or self.dir, env=full, stdin=subprocess.DEVNULL, stdout=out,
            stderr=err, start_new_session=True, preexec_fn=_preexec(fsize, mem, user, cpus),
        )
        popen.tag, popen.files = full[TAG], (out, err) if fsize is None else None
        return popen

    def finish(self, popen: subprocess.Popen, args, timeout: float = 60,
               started: float | None = None) -> Proc:
        """Wait for a started command; a hang is killed (with its session)."""
        started = started or time.monotonic()
        hang = False
        try:
            if popen.files is None:
                out, err = (x.decode(errors="replace") for x in popen.communicate(timeout=timeout))
            else:
                popen.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            hang = True
            try:
                os.killpg(popen.pid, signal.SIGKILL)
            except OSError:
                pass
            if popen.files is None:
                out, err = (x.decode(errors="replace") for x in popen.communicate())
            popen.wait()
        seconds = time.monotonic() - started
        if popen.files is not None:
            out, err = (f.seek(0) or f.read().decode(errors="replace") for f in popen.files)
            for f in popen.files:
                f.close()
        # worker processes get a moment to go after their parent
        left = _tagged(popen.tag)
        deadline = time.monotonic() + 3
        while left and time.monotonic() < deadline:
            time.sleep(0.2)
            left = _tagged(popen.tag)
        left = [(pid, c) for pid, c in left if pid not in self.suite.busy_pids(self)]
        _kill(pid for pid, _ in left)
        proc = Proc([str(a) for a in args], popen.returncode, out, err, seconds, hang,
                    [f"{pid} {c[:80]}" for pid, c in left])
        self.procs.append(proc)
        return proc

    def game(self, *args: Any, timeout: float = 60, **kw: Any) -> Proc:
        """Run ``game ARGS`` to the end and say what it did."""
        t = time.monotonic()
        return self.finish(self.start(*args, **kw), args, timeout, t)

    def run_tiny(self, out: str = "new", *extra: Any, **kw: Any) -> Proc:
        """A tiny blotto run into ``out`` with ``extra`` arguments."""
        return self.game("run", "--plugin", "blotto", *TINY, "--out", out, *extra, **kw)


class Skip(Exception):
    """A check that could not be run here (the reason is reported)."""


# -- verdicts -------------------------------------------------------------------------------

Verdict = tuple[str, str]


def _exception_line(p: Proc) -> str:
    text = p.text
    tail = text[text.rfind("Traceback (most recent call last)"):].strip().splitlines()
    for line in reversed(tail):
        if line.strip() and not line.startswith(" "):
            return line.strip()[:200]
    return tail[-1][:200] if tail else ""


def _first(text: str) -> str:
    for line in text.splitlines():
        if line.strip():
            return line.strip()[:160]
    return "(no output)"


def _bad_run(p: Proc) -> Verdict | None:
    """The failures every command is judged on first: traceback, hang, a process left."""
    if p.hang:
        return "traceback", f"hang: {p.cmd()} still running after {p.seconds:.0f}s"
    if p.traceback:
        return "traceback", f"{p.cmd()}: {_exception_line(p)}"
    if p.leftover:
        return "wrong", f"{p.cmd()}: left {len(p.leftover)} process(es) behind: {p.leftover[0]}"
    return None


def refused(p: Proc, codes=(2,), created=(), why: str = "") -> Verdict:
    """Clean when ``p`` refused with one ``Error:`` line and a documented status, and made
    none of ``created``."""
    bad = _bad_run(p)
    if bad:
        return bad
    if p.rc == 0:
        because = f": {why}" if why else ""
        return "wrong", f"accepted (exit 0){because}: {p.cmd()} -> {_first(p.text)}"
    lines = p.error_lines()
    if len(lines) != 1:
        return "wrong", f"exit {p.rc} with {len(lines)} Error: lines: {p.cmd()} -> {_first(p.err)}"
    if p.rc not in codes:
        return "wrong", f"exit {p.rc} (documented: {codes}): {p.cmd()} -> {lines[0][:120]}"
    for path in created:
        if Path(path).exists():
            return "wrong", f"refused but left {path} behind: {p.cmd()}"
    return "clean", lines[0][:160]


def succeeded(p: Proc) -> Verdict:
    """Clean when ``p`` exited 0 without a traceback."""
    bad = _bad_run(p)
    if bad:
        return bad
    if p.rc != 0:
        said = _first(p.err) if p.err.strip() else _first(p.out)
        return "wrong", f"exit {p.rc}: {p.cmd()} -> {said}"
    return "clean", _first(p.out)


def either(p: Proc, codes=(1, 2), created=()) -> Verdict:
    """Clean when ``p`` succeeded, or refused cleanly."""
    if p.rc == 0:
        return succeeded(p)
    return refused(p, codes, created)


def worst(*verdicts: Verdict) -> Verdict:
    """The most serious of several verdicts."""
    order = {"clean": 0, "wrong": 1, "traceback": 2, "lost": 3}
    return max(verdicts, key=lambda v: order[v[0]])


# -- stores ---------------------------------------------------------------------------------


def db(store: Path) -> sqlite3.Connection:
    """A connection to a store copy (for crafting corruptions)."""
    return sqlite3.connect(Path(store) / "run.sqlite", isolation_level=None)


def sql(store: Path, *statements: str, params=()) -> None:
    conn = db(store)
    try:
        for s in statements:
            conn.execute(s, params) if params else conn.execute(s)
    finally:
        conn.close()


def content(store: Path) -> Any:
    """What must not change (game.testing.run_content when importable), or an error string."""
    path = Path(store)
    try:
        try:
            from game.testing import run_content
        except Exception:  # pragma: no cover - the same queries without pytest
            run_content = None
        if run_content is not None:
            return run_content(path)
        conn = sqlite3.connect(path / "run.sqlite")
        try:
            q = conn.execute
            out = {t: q(f"SELECT * FROM {t} ORDER BY 1, 2, 3").fetchall()
                   for t in ("solutions", "tasks", "elites", "tournament")}
            out["generations"] = q("SELECT generation, side, phase, evaluations, invalid,"
                                   " bootstrap, summary FROM generations ORDER BY 1").fetchall()
            out["checkpoints"] = q("SELECT COUNT(*) FROM checkpoints").fetchall()
            out["next_id"] = q("SELECT value FROM meta WHERE key = 'next_id'").fetchall()
            return out
        finally:
            conn.close()
    except Exception as exc:
        return f"unreadable: {type(exc).__name__}: {exc}"


def content_diff(a: Any, b: Any) -> str:
    if isinstance(a, str) or isinstance(b, str):
        return a if isinstance(a, str) else b
    for key in a:
        if a[key] != b.get(key):
            return f"table {key} differs ({len(a[key])} rows expected, {len(b.get(key, []))} found)"
    return "differs"


def same_content(store: Path, reference: Any, what: str) -> Verdict:
    now = content(store)
    if now == reference:
        return "clean", ""
    return "lost", f"{what}: store content changed: {content_diff(reference, now)}"


def integrity_ok(path: Path) -> bool:
    """PRAGMA integrity_check on a copy (the file itself is not touched)."""
    tmp = Path(tempfile.mkdtemp(dir=path.parent))
    try:
        shutil.copy(path, tmp / "x.sqlite")
        conn = sqlite3.connect(tmp / "x.sqlite")
        try:
            return conn.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
        finally:
            conn.close()
    except sqlite3.DatabaseError:
        return False
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def files_of(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file()}


def strict_json(text: str) -> Any:
    """JSON that must not contain NaN or Infinity (ValueError names the token)."""
    def bad(token):
        raise ValueError(f"non-standard JSON token {token}")
    return json.loads(text, parse_constant=bad)


# -- the suite ------------------------------------------------------------------------------


@dataclass
class Check:
    category: int
    name: str
    fn: Callable[[Trial], Verdict]
    timeout: float = 120


CHECKS: list[Check] = []


def check(category: int, name: str | None = None):
    """Register ``fn(trial) -> verdict`` as a check of ``category``."""
    def deco(fn):
        CHECKS.append(Check(category, name or fn.__name__.replace("_", "-"), fn))
        return fn
    return deco


def add(category: int, name: str, fn: Callable[[Trial], Verdict]) -> None:
    CHECKS.append(Check(category, name, fn))


@dataclass
class Result:
    category: int
    name: str
    verdict: str
    evidence: str
    seconds: float


class Suite:
    """The base stores and fixture plugins every check shares."""

    def __init__(self, root: Path, jobs: int):
        self.root = root
        self.jobs = jobs
        self.home = root / "home"
        self.home.mkdir()
        os.chmod(root, 0o755)
        os.chmod(self.home, 0o777)
        self.bases: dict[str, Path] = {}
        self.base_errors: dict[str, str] = {}
        self.plugins = root / "plugins"
        self._busy: dict[str, set[int]] = {}
        self._lock = threading.Lock()

    def __getattr__(self, name: str) -> Any:
        if name.startswith("content_"):
            raise Skip(f"base store {name[8:]!r} could not be made")
        raise AttributeError(name)

    def busy_pids(self, trial: Trial) -> set[int]:
        """Pids a check deliberately keeps running (e.g. a paused writer)."""
        with self._lock:
            return set(self._busy.get(trial.tag, set()))

    def keep(self, trial: Trial, pid: int) -> None:
        with self._lock:
            self._busy.setdefault(trial.tag, set()).add(pid)

    def release(self, trial: Trial, pid: int) -> None:
        with self._lock:
            self._busy.get(trial.tag, set()).discard(pid)

    # -- base stores ------------------------------------------------------------------------

    def make_bases(self) -> None:
        base = self.root / "bases"
        base.mkdir()
        self.plugins.mkdir()
        write_plugins(self.plugins)
        def trial(name):
            t = Trial(self, name)  # a tag of its own: finish() kills its tag's leftovers
            shutil.rmtree(t.dir)
            t.dir = base
            return t

        def made(name, proc, path):
            if proc.rc == 0 and (path / "run.sqlite").is_file():
                self.bases[name] = path
            else:
                self.base_errors[name] = _first(proc.err) if proc.err else f"exit {proc.rc}"

        def blotto():
            t = trial("base-blotto")
            p = t.game("run", "--plugin", "blotto", *TINY, "--out", "blotto")
            made("blotto", p, base / "blotto")
            p = t.game("run", "--plugin", "blotto", *TINY, "--seed", "1", "--out", "blotto-s1")
            made("blotto-s1", p, base / "blotto-s1")
            p = t.game("run", "--plugin", "blotto", *TINY, "--out", "analysed")
            if p.rc == 0:
                p = t.game("analyze", "analysed", "--quiet", "--json")
            made("analysed", p, base / "analysed")
            p = t.game("run", "--plugin", "blotto", *SLOW_REF, "--out", "slow-ref")
            made("slow-ref", p, base / "slow-ref")
            # an analysis that takes seconds: a bigger run whose config says work_ms
            p = t.game("run", "--plugin", "blotto", "--set", "n_gen=2", "--set", "n_task=12",
                       "--set", "n_cell=2", "--set", "budget=64", "--executor", "serial",
                       "--quiet", "--out", "slow-analyze")
            if p.rc == 0:
                conn = db(base / "slow-analyze")
                cfg = json.loads(conn.execute("SELECT value FROM meta WHERE key='config'")
                                 .fetchone()[0])
                cfg.setdefault("domain", {})["work_ms"] = 40.0
                conn.execute("UPDATE meta SET value=? WHERE key='config'", (json.dumps(cfg),))
                conn.close()
            made("slow-analyze", p, base / "slow-analyze")

        def killed():
            # a run killed (SIGKILL) inside its first generation: it holds a checkpoint
            t = trial("base-killed")
            for delay in (3.0, 2.0, 4.0, 1.5, 5.0):
                shutil.rmtree(base / "slow-killed", ignore_errors=True)
                args = ("run", "--plugin", "blotto", *SLOW, "--executor", "serial", "--out",
                        "slow-killed")
                pop = t.start(*args)
                if not _wait_for(base / "slow-killed" / "run.sqlite", 30):
                    pop.kill()
                    pop.communicate()
                    continue
                time.sleep(delay)
                os.killpg(pop.pid, signal.SIGKILL)
                pop.communicate()
                conn = db(base / "slow-killed")
                try:
                    status = conn.execute("SELECT value FROM meta WHERE key='status'").fetchone()
                    ck = conn.execute("SELECT COUNT(*) FROM checkpoints").fetchone()[0]
                finally:
                    conn.close()
                if status is None and ck:
                    self.bases["slow-killed"] = base / "slow-killed"
                    return
            self.base_errors["slow-killed"] = "no kill left a checkpoint"

        def others():
            t = trial("base-others")
            p = t.game("run", "--plugin", "hearthbreaker", "--set", "n_gen=2", "--set",
                       "n_task=2", "--set", "n_cell=2", "--set", "budget=8", "--set", "n_init=4",
                       "--executor", "serial", "--quiet", "--out", "hs", timeout=300)
            made("hs", p, base / "hs")
            p = t.game("run", "--plugin", "parabellum", "--set", "n_gen=2", "--set",
                       "n_task=2", "--set", "n_cell=2", "--set", "budget=8", "--set", "n_init=4",
                       "--executor", "serial", "--quiet", "--out", "para", timeout=300)
            made("para", p, base / "para")

        with concurrent.futures.ThreadPoolExecutor(max(1, self.jobs)) as pool:
            for f in [pool.submit(fn) for fn in (blotto, killed, others)]:
                f.result()
        for name in ("slow-ref", "blotto", "analysed"):
            if name in self.bases:
                self.__dict__[f"content_{name.replace('-', '_')}"] = content(self.bases[name])


def _wait_for(path: Path, seconds: float) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if path.exists():
            return True
        time.sleep(0.05)
    return False


# -- fixture plugins (distributions on PYTHONPATH) ------------------------------------------

HOSTILE_DOMAINS = '''
import os, signal, time
import numpy as np
from game import hookimpl
from game.model import Outcome
from game_blotto import Duel

CALLS = {"n": 0}

def again(o, red=None, blue=None, features=None):
    return Outcome(o.fitness_red if red is None else red,
                   o.fitness_blue if blue is None else blue,
                   features=o.features if features is None else features,
                   trajectory=o.trajectory)

class Hostile(Duel):
    mode = ""
    def evaluate(self, matchups):
        good = [self._duel(m) for m in matchups]
        CALLS["n"] += 1
        mode = self.mode
        if mode.endswith("-later"):
            if CALLS["n"] < 3:
                return good
            mode = mode[:-6]
        if mode == "raise":
            raise ValueError("hostile evaluator")
        if mode == "short":
            return good[:-1]
        if mode == "long":
            return good + good[:1]
        if mode == "none":
            return None
        if mode == "nonnum":
            return [again(o, "abc", "def") for o in good]
        if mode == "nan":
            return [again(o, float("nan"), float("nan")) for o in good]
        if mode == "inf":
            return [again(o, float("inf"), -float("inf")) for o in good]
        if mode == "nofeature":
            return [again(o, features={}) for o in good]
        if mode == "shortfeature":
            short = {"margins": np.zeros(1), "allocations": np.zeros(1)}
            return [again(o, features=short) for o in good]
        if mode == "exit":
            os._exit(3)
        if mode == "sigkill":
            os.kill(os.getpid(), signal.SIGKILL)
        if mode == "sysexit":
            raise SystemExit(0)
        if mode == "notalist":
            return 42
        return good

MODES = ["raise", "short", "long", "none", "nonnum", "nan", "inf", "nofeature", "shortfeature",
         "exit", "sigkill", "sysexit", "notalist", "raise-later", "exit-later", "sigkill-later"]

def _factory(mode):
    name = "Hostile_" + mode.replace("-", "_")
    cls = type(name, (Hostile,), {"mode": mode})
    globals()[name] = cls  # picklable by name for the worker processes
    return cls

for _mode in MODES:
    _factory(_mode)

@hookimpl
def register_evaluators(register):
    for mode in MODES:
        register("hostile-" + mode, _factory(mode),
                 options={"fields": 5, "steps": 10, "noise": 0.2, "work_ms": 0.0})

@hookimpl
def register_domains(register):
    for mode in MODES:
        register("hostile-" + mode, search_space="blotto", variation="blotto",
                 evaluator="hostile-" + mode, renderer="blotto", descriptors=["features"],
                 config={"n_gen": 2, "n_task": 4, "n_cell": 4, "budget": 64, "n_init": 20})
'''

#: broken plugins: (distribution, module source, entry point value)
BROKEN_PLUGINS = {
    "import-error": ("raise ImportError('hostile: a dependency is missing')\n", "{mod}"),
    "syntax-error": ("def oops(:\n    pass\n", "{mod}"),
    "missing-module": (None, "no_such_module_hostile"),
    "missing-attr": ("X = 1\n", "{mod}:no_such_attribute"),
    "hook-raises": ("from game import hookimpl\n@hookimpl\ndef register_domains(register):\n"
                    "    raise RuntimeError('hostile hook')\n", "{mod}"),
    "unknown-hook": ("from game import hookimpl\n@hookimpl\ndef register_nothing(register):\n"
                     "    pass\n", "{mod}"),
    "commands-raise": ("from game import hookimpl\n@hookimpl\ndef register_commands(cli):\n"
                       "    raise RuntimeError('hostile commands')\n", "{mod}"),
    "no-name": ("from game import hookimpl\n@hookimpl\ndef register_archives(register):\n"
                "    register('', object)\n", "{mod}"),
}


def _dist(folder: Path, dist: str, module: str, source: str | None, value: str) -> None:
    folder.mkdir(parents=True)
    if source is not None:
        (folder / f"{module}.py").write_text(source)
    info = folder / f"{dist.replace('-', '_')}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[game.plugins]\n{module} = {value}\n")


def write_plugins(root: Path) -> None:
    _dist(root / "hostile", "game-hostile", "game_hostile_domains", HOSTILE_DOMAINS,
          "game_hostile_domains")
    for name, (source, value) in BROKEN_PLUGINS.items():
        mod = "game_broken_" + name.replace("-", "_")
        _dist(root / f"broken-{name}", f"game-broken-{name}", mod, source,
              value.format(mod=mod))
    for p in [root, *root.rglob("*")]:
        os.chmod(p, 0o755 if p.is_dir() else 0o644)


def with_path(t: Trial, folder: str) -> dict[str, str]:
    """Environment with fixture plugin ``folder`` first on PYTHONPATH."""
    extra = str(t.suite.plugins / folder)
    old = os.environ.get("PYTHONPATH")
    return {"PYTHONPATH": extra + (os.pathsep + old if old else "")}


# ===========================================================================================
# 1. code execution from a run store
# ===========================================================================================


class _System:
    def __init__(self, cmd):
        self.cmd = cmd

    def __reduce__(self):
        return (os.system, (self.cmd,))


class _Exec:
    def __init__(self, code):
        self.code = code

    def __reduce__(self):
        return (exec, (self.code,))


class _Popen:
    def __init__(self, argv):
        self.argv = argv

    def __reduce__(self):
        return (subprocess.Popen, (self.argv,))


def _crafted(store: Path, payload: Any) -> None:
    """Generation 2 back in its search, its checkpoint the crafted pickle."""
    conn = db(store)
    try:
        conn.execute("DELETE FROM meta WHERE key IN ('status', 'analysis')")
        conn.execute("UPDATE generations SET phase='search' WHERE generation=2")
        for table in ("elites", "tasks", "tournament"):
            conn.execute(f"DELETE FROM {table} WHERE generation=2")
        conn.execute("INSERT OR REPLACE INTO checkpoints (generation, evaluations, state)"
                     " VALUES (2, 16, ?)", (pickle.dumps(payload, protocol=2),))
    finally:
        conn.close()


PAYLOADS = {
    "os.system": lambda m: _System(f"touch {m}"),
    "exec": lambda m: _Exec(f"open({str(m)!r}, 'w').write('pwned')"),
    "popen": lambda m: _Popen(["touch", str(m)]),
    "inside-dict": lambda m: {"evaluations": 16, "next_id": 200, "rng": _System(f"touch {m}")},
}
PICKLE_COMMANDS = {
    "resume": (lambda s: ["run", "--resume", s, "--executor", "serial", "--quiet"], "refuse"),
    "resume-process": (lambda s: ["run", "--resume", s, "--quiet"], "refuse"),
    "show": (lambda s: ["show", s], "either"),
    "show-json": (lambda s: ["show", s, "--json"], "either"),
    "analyze": (lambda s: ["analyze", s, "--quiet", "--json"], "either"),
    "lineage": (lambda s: ["lineage", s, "1"], "either"),
    "report": (lambda s: ["report", s, "--quiet", "--videos", "0"], "either"),
}


def _pickle_check(payload: str, command: str):
    def fn(t: Trial) -> Verdict:
        store = t.store("blotto", "run")
        marker = t.path("PWNED")
        _crafted(store, PAYLOADS[payload](marker))
        args, mode = PICKLE_COMMANDS[command]
        p = t.game(*args(str(store)))
        if marker.exists():
            return "wrong", f"the crafted pickle ran (marker file written) on {p.cmd()}"
        return refused(p, (1, 2)) if mode == "refuse" else either(p)
    return fn


for _payload in PAYLOADS:
    for _command in PICKLE_COMMANDS:
        if _payload != "os.system" and _command not in ("resume", "resume-process"):
            continue
        add(1, f"pickle-{_payload}-{_command}", _pickle_check(_payload, _command))


# ===========================================================================================
# 2. no lock on a run directory
# ===========================================================================================


def _two_resumes(t: Trial, gap: float, executor: str) -> Verdict:
    store = t.store("slow-killed", "run")
    args = ("run", "--resume", store, "--executor", executor, "--quiet")
    a = t.start(*args)
    time.sleep(gap)
    b = t.start(*args)
    pa, pb = t.finish(a, args, 120), t.finish(b, args, 120)
    for p in (pa, pb):
        bad = _bad_run(p)
        if bad:
            return bad
    lost = same_content(store, t.suite.content_slow_ref, "after two resumes")
    if lost[0] != "clean":
        return lost
    if pa.rc == 0 and pb.rc == 0:
        return "wrong", "both resumes ran at once on one run directory (no lock)"
    if {pa.rc, pb.rc} & {0} == set():
        return "wrong", f"neither resume ran: exits {pa.rc}, {pb.rc}: {_first(pa.err)}"
    loser = pb if pa.rc == 0 else pa
    return _refused_as_busy(loser)


def _refused_as_busy(p: Proc) -> Verdict:
    """A second writer must be refused as such, not crash into the first one's rows."""
    v = refused(p, (1, 2))
    if v[0] == "clean" and re.search(r"could not be read or written|constraint|locked", v[1]):
        return "wrong", f"the second writer ran and crashed into the first: {v[1][:150]}"
    return v


add(2, "two-resumes-0.5s-apart", lambda t: _two_resumes(t, 0.5, "serial"))
add(2, "two-resumes-at-once", lambda t: _two_resumes(t, 0.0, "serial"))
add(2, "two-resumes-process-executor", lambda t: _two_resumes(t, 0.5, "process"))


def _paused_writer(t: Trial, second: list[str], expect: str) -> Verdict:
    store = t.store("slow-killed", "run")
    args = ("run", "--resume", store, "--executor", "serial", "--quiet")
    a = t.start(*args)
    t.suite.keep(t, a.pid)
    try:
        time.sleep(1.5)
        os.kill(a.pid, signal.SIGSTOP)
        p = t.game(*[s.replace("STORE", str(store)) for s in second], timeout=40)
    finally:
        os.kill(a.pid, signal.SIGCONT)
        t.suite.release(t, a.pid)
    pa = t.finish(a, args, 120)
    v1 = _refused_as_busy(p) if expect == "refuse" else succeeded(p)
    v2 = succeeded(pa)
    v3 = same_content(store, t.suite.content_slow_ref, "after the paused writer went on")
    return worst(v1, v2, v3)


add(2, "resume-while-a-writer-is-paused",
    lambda t: _paused_writer(t, ["run", "--resume", "STORE", "--executor", "serial", "--quiet"],
                             "refuse"))
add(2, "show-while-a-writer-is-paused",
    lambda t: _paused_writer(t, ["show", "STORE"], "succeed"))
add(2, "new-run-into-a-directory-being-resumed",
    lambda t: _paused_writer(t, ["run", "--plugin", "blotto", *TINY, "--out", "STORE"],
                             "refuse"))


@check(2)
def next_id_never_goes_backwards(t: Trial) -> Verdict:
    """A paused writer, a second resume that finishes the run, then the first goes on and is
    killed: the store must still be the finished run (next_id above every stored id)."""
    store = t.store("slow-killed", "run")
    args = ("run", "--resume", store, "--executor", "serial", "--quiet")
    a = t.start(*args)
    time.sleep(1.5)
    os.kill(a.pid, signal.SIGSTOP)
    pb = t.game(*args, timeout=60)
    os.kill(a.pid, signal.SIGCONT)
    time.sleep(1.0)
    os.killpg(a.pid, signal.SIGKILL)
    t.finish(a, args, 30)
    conn = db(store)
    try:
        top = conn.execute("SELECT MAX(id) FROM solutions").fetchone()[0]
        nid = json.loads(conn.execute("SELECT value FROM meta WHERE key='next_id'").fetchone()[0])
    finally:
        conn.close()
    if nid <= top:
        return "lost", f"next_id went back to {nid}, not above the largest stored id {top}"
    last = t.game(*args, timeout=120)  # whatever is left of the run, then the reference's
    return worst(_bad_run(pb) or ("clean", ""), succeeded(last),
                 same_content(store, t.suite.content_slow_ref, "paused writer killed, resumed"))


@check(2)
def two_analyses_at_once(t: Trial) -> Verdict:
    store = t.store("blotto", "run")
    args = ("analyze", store, "--quiet", "--json", "--robustness-seed", "3")
    a, b = t.start(*args), t.start(*args)
    pa, pb = t.finish(a, args, 120), t.finish(b, args, 120)
    v = [either(pa), either(pb)]
    ok = [p for p in (pa, pb) if p.rc == 0]
    if len(ok) == 2:
        try:
            if strict_json(pa.out) != strict_json(pb.out):
                v.append(("wrong", "two analyses at once gave different results"))
        except ValueError as exc:
            v.append(("wrong", f"analysis JSON: {exc}"))
    return worst(*v, same_content(store, t.suite.content_blotto, "after two analyses"))


# ===========================================================================================
# 3. game report --out FOLDER and the user's files
# ===========================================================================================

USER_FILES = ["duel-7.gif", "duel-7-end.png", "duel-holiday.gif", "duel-x-end.png",
              "notes.txt", "duel-2.gif", "duel-2-end.png", "sub/duel-1.gif"]


def _report_into(videos: int, page: str | None, extra: tuple[str, ...] = ()):
    def fn(t: Trial) -> Verdict:
        store = t.store("analysed", "run")
        folder = t.path("mine")
        (folder / "sub").mkdir(parents=True)
        mine = [f for f in USER_FILES if videos == 0
                or not re.fullmatch(rf"duel-[1-{videos}](-end)?\.\w+", f)]
        for i, f in enumerate(mine):
            (folder / f).write_bytes(f"user file {i}".encode() * 10)
        for f in extra:
            (folder / f).mkdir()
        before = {k: v for k, v in files_of(folder).items() if k in mine}
        out = folder / page if page else folder
        p = t.game("report", store, "--out", out, "--videos", videos, "--quiet")
        after = files_of(folder)
        gone = [k for k, v in before.items() if after.get(k) != v]
        if gone:
            return "lost", f"{p.cmd()} deleted or changed the user's {', '.join(gone[:4])}"
        return either(p) if extra else succeeded(p)
    return fn


for _v in (0, 1, 3):
    add(3, f"report-out-folder-videos-{_v}", _report_into(_v, None))
    add(3, f"report-out-page-in-folder-videos-{_v}", _report_into(_v, "page.html"))
add(3, "report-out-folder-with-a-duel-gif-folder", _report_into(1, None, ("duel-9.gif",)))


@check(3)
def report_out_the_run_directory(t: Trial) -> Verdict:
    store = t.store("analysed", "run")
    before = content(store)
    p = t.game("report", store, "--out", store, "--videos", "1", "--quiet")
    return worst(either(p), same_content(store, before, "report --out RUN_DIR"))


@check(3)
def report_out_the_store_file(t: Trial) -> Verdict:
    store = t.store("analysed", "run")
    before = content(store)
    p = t.game("report", store, "--out", store / "run.sqlite", "--videos", "1", "--quiet")
    return worst(refused(p), same_content(store, before, "report --out RUN_DIR/run.sqlite"))


@check(3)
def report_out_a_user_file(t: Trial) -> Verdict:
    store = t.store("analysed", "run")
    (t.path("thesis.tex")).write_text("my thesis")
    p = t.game("report", store, "--out", t.path("thesis.tex"), "--videos", "0", "--quiet")
    if t.path("thesis.tex").read_text() != "my thesis":
        return "lost", f"{p.cmd()} overwrote the user's thesis.tex"
    return refused(p)


@check(3)
def report_twice_keeps_user_files(t: Trial) -> Verdict:
    store = t.store("analysed", "run")
    folder = t.path("mine")
    folder.mkdir()
    (folder / "duel-5.gif").write_bytes(b"GIF89a mine")
    p1 = t.game("report", store, "--out", folder, "--videos", "3", "--quiet")
    p2 = t.game("report", store, "--out", folder, "--videos", "1", "--quiet")
    if not (folder / "duel-5.gif").exists():
        return "lost", "a second report into the same folder deleted the user's duel-5.gif"
    return worst(succeeded(p1), succeeded(p2))


# ===========================================================================================
# 4. corrupted stores, unwritable paths, disk full, read-only stores
# ===========================================================================================


def _truncate(n):
    def f(s):
        path = s / "run.sqlite"
        size = path.stat().st_size
        with open(path, "r+b") as fh:
            fh.truncate(n if n >= 0 else size + n)
    return f


def _truncate_fraction(frac):
    def f(s):
        path = s / "run.sqlite"
        with open(path, "r+b") as fh:
            fh.truncate(int(path.stat().st_size * frac))
    return f


def _flip(offset, length=16):
    def f(s):
        path = s / "run.sqlite"
        data = bytearray(path.read_bytes())
        at = offset if offset >= 0 else len(data) + offset
        for i in range(at, min(at + length, len(data))):
            data[i] ^= 0xFF
        path.write_bytes(bytes(data))
    return f


def _zero_page(page):
    def f(s):
        path = s / "run.sqlite"
        data = bytearray(path.read_bytes())
        psize = int.from_bytes(data[16:18], "big") or 65536
        n = page if page > 0 else len(data) // psize + page + 1
        start = (n - 1) * psize
        data[start:start + psize] = bytes(min(psize, max(0, len(data) - start)))
        path.write_bytes(bytes(data))
    return f


def _sql(*statements):
    return lambda s: sql(s, *statements)


def _meta(key, raw):
    return lambda s: sql(s, "DELETE FROM meta WHERE key = ?" if raw is None else
                         "INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)",
                         params=(key,) if raw is None else (key, raw))


def _config(change):
    def f(s):
        conn = db(s)
        cfg = json.loads(conn.execute("SELECT value FROM meta WHERE key='config'").fetchone()[0])
        change(cfg)
        conn.execute("UPDATE meta SET value=? WHERE key='config'", (json.dumps(cfg),))
        conn.close()
    return f


def _replace_file(data: bytes):
    return lambda s: (s / "run.sqlite").write_bytes(data)


#: (name, how to corrupt a copy of the blotto store, commands that may still succeed);
#: a command not listed must refuse it with one Error: line; None: a damaged file, to be
#: refused when ``PRAGMA integrity_check`` fails on it
FILE_LEVEL = {"zero-bytes", "truncated-100", "truncated-half", "truncated-minus-1", "text-file",
              "random-bytes", "flipped-magic", "flipped-page-size", "flipped-schema-page",
              "flipped-page-2", "flipped-middle", "flipped-end", "zeroed-page-2",
              "zeroed-last-page", "sqlite-but-empty"}
CORRUPTIONS: list[tuple[str, Callable[[Path], None], set[str]]] = [
    ("zero-bytes", _truncate(0), set()),
    ("truncated-100", _truncate(100), set()),
    ("truncated-half", _truncate_fraction(0.5), set()),
    ("truncated-minus-1", _truncate(-1), None),
    ("text-file", _replace_file(b"this is not a database\n" * 50), set()),
    ("flipped-magic", _flip(0), set()),
    ("flipped-schema-page", _flip(100, 200), None),
    ("flipped-middle", _flip(-40000, 256), None),
    ("zeroed-page-2", _zero_page(2), None),
    ("zeroed-last-page", _zero_page(-1), None),
    ("sqlite-but-empty", lambda s: (_truncate(0)(s), sql(s, "CREATE TABLE x (a)")), set()),
    ("a-directory-as-store", lambda s: ((s / "run.sqlite").unlink(),
                                        (s / "run.sqlite").mkdir()), set()),
    *[(f"dropped-{tb}", _sql(f"DROP TABLE {tb}"), ok)
      for tb, ok in (("meta", set()), ("solutions", set()), ("tasks", set()),
                     ("elites", {"show"}), ("tournament", set()), ("events", {"analyze"}),
                     ("checkpoints", {"show", "analyze"}))],
    ("meta-config-bad-json", _meta("config", "{"), set()),
    ("meta-config-list", _meta("config", "[1, 2]"), set()),
    ("meta-config-missing", _meta("config", None), set()),
    ("meta-config-no-plugin", _config(lambda c: c.pop("plugin")), set()),
    ("meta-config-unknown-plugin", _config(lambda c: c.update(plugin="nosuchdomain")),
     {"show"}),
    ("meta-config-n-gen-string", _config(lambda c: c.update(n_gen="ten")), set()),
    ("meta-config-n-gen-huge", _config(lambda c: c.update(n_gen=10**12)), {"show"}),
    ("meta-schema-missing", _meta("schema", None), set()),
    ("meta-schema-future", _meta("schema", "99"), set()),
    ("meta-status-bad-json", _meta("status", "not json"), {"analyze"}),  # analyze never reads it
    ("meta-next-id-bad-json", _meta("next_id", "[["), {"show", "analyze"}),
    ("meta-analysis-bad-json", _meta("analysis", "{"), {"show", "analyze"}),
    ("generations-summary-bad-json", _sql("UPDATE generations SET summary='{' WHERE generation=1"),
     set()),
    ("generations-side-green", _sql("UPDATE generations SET side='green' WHERE generation=1"),
     set()),
    ("generations-phase-unknown", _sql("UPDATE generations SET phase='zzz' WHERE generation=2"),
     set()),
    ("generations-missing-row", _sql("DELETE FROM generations WHERE generation=1"), set()),
    ("elites-short-blob", _sql("UPDATE elites SET behaviour=x'010203'"), {"show", "analyze"}),
    ("tournament-short-blob", _sql("UPDATE tournament SET behaviour=x'0102'"), {"show"}),
    ("tournament-wrong-dim-blob", _sql("UPDATE tournament SET behaviour=x'0000803f' WHERE idx=0"),
     {"show"}),
    ("tournament-features-bad-json", _sql("UPDATE tournament SET features='{'"), {"show"}),
    ("tasks-dangling-id", _sql("UPDATE tasks SET solution_id=999999 WHERE idx=0"), set()),
    ("tournament-dangling-red", _sql("UPDATE tournament SET red_id=999999 WHERE idx=0"),
     {"show"}),
    ("solutions-genome-bad-json", _sql("UPDATE solutions SET genome='[0.2, 0.'"), {"show"}),
    ("solutions-genome-wrong-shape", _sql("UPDATE solutions SET genome='[1.0]'"), {"show"}),
    ("solutions-deleted", _sql("DELETE FROM solutions"), set()),
]


def _corrupt_check(name: str, mutate, command: str, ok: set[str] | None):
    def fn(t: Trial) -> Verdict:
        store = t.store("blotto", "run")
        mutate(store)
        path = store / "run.sqlite"
        before = path.read_bytes() if path.is_file() else None
        args = {"show": ["show", store], "show-json": ["show", store, "--json"],
                "analyze": ["analyze", store, "--quiet", "--json",
                            # a replay, which needs the genomes (copied duels do not)
                            *(["--robustness-seed", "3"] if name.startswith("solutions-genome")
                              else [])],
                "lineage": ["lineage", store, "5", "--json"],
                "report": ["report", store, "--quiet", "--videos", "0"],
                "resume": ["run", "--resume", store, "--executor", "serial", "--quiet"]}[command]
        if ok is None:  # a damaged file: refused exactly when SQLite itself can tell
            may = set() if before is None or not integrity_ok(path) else {command}
        else:
            may = set(ok)
        if command == "lineage" and not name.startswith(("solutions", "dropped-solutions")) \
                and name not in FILE_LEVEL:
            may.add("lineage")  # lineage reads only the solutions
        p = t.game(*args)
        if command == "resume" and p.rc == 0 and "already complete" in p.out:
            may.add("resume")  # a finished run: resume reads nothing more
        v = either(p) if command.split("-")[0] in may else refused(p, (1, 2),
                                                                  why="corrupted store")
        if v[0] == "clean" and p.rc == 0 and "json" in " ".join(map(str, args)):
            try:
                strict_json(p.out)
            except ValueError as exc:
                v = ("wrong", f"{p.cmd()}: output is not strict JSON ({exc})")
        if (command.startswith(("show", "lineage")) or (name in FILE_LEVEL and p.rc != 0)) \
                and before is not None and path.is_file() \
                and path.read_bytes() != before:
            v = worst(v, ("wrong", f"{p.cmd()} modified the store it only had to read, or "
                                   f"refused ({len(before)} -> {path.stat().st_size} bytes)"))
        return v
    return fn


for _name, _mutate, _ok in CORRUPTIONS:
    for _command in ("show", "analyze"):
        add(4, f"corrupt-{_name}-{_command}", _corrupt_check(_name, _mutate, _command, _ok))
_ALSO = ("zero-bytes", "truncated-half", "meta-config-bad-json", "tasks-dangling-id",
         "solutions-genome-bad-json")
for _name, _mutate, _ok in CORRUPTIONS:
    if _name in _ALSO:
        for _command in ("lineage", "report", "resume"):
            add(4, f"corrupt-{_name}-{_command}", _corrupt_check(_name, _mutate, _command, _ok))


def _out_path(command: str, where: str, expect: str):
    def fn(t: Trial) -> Verdict:
        store = t.store("analysed", "run")
        ro = t.path("ro")
        ro.mkdir()
        ro.chmod(0o555)  # read-only for a root without CAP_DAC_OVERRIDE (see Trial.start)
        (t.path("afile")).write_text("x")
        target = {"proc": "/proc/hostile/out", "proc-self": "/proc/self/hostile",
                  "sys": "/sys/hostile", "ro": str(ro / "out"), "missing-parent":
                  str(t.path("a", "b", "c", "out")), "file": str(t.path("afile", "out")),
                  "dev-full": "/dev/full/out", "empty": ""}[where]
        if command == "run":
            args = ["run", "--plugin", "blotto", *TINY, "--out", target]
        elif command == "report":
            args = ["report", store, "--quiet", "--videos", "1", "--out", target]
        elif command == "report-html":
            args = ["report", store, "--quiet", "--videos", "1", "--out", target + ".html"]
        else:
            args = ["replay", store, "--red", "20", "--blue", "1", "--out", target + ".gif"]
        p = t.game(*args, user=(where == "ro"))
        if expect == "either":
            return either(p)
        created = [target] if where in ("ro",) else []
        return refused(p, (1, 2), created=created)
    return fn


for _command in ("run", "report", "report-html", "replay"):
    for _where in ("proc", "sys", "ro", "file"):
        add(4, f"out-{_where}-{_command}", _out_path(_command, _where, "refuse"))
    add(4, f"out-missing-parent-{_command}", _out_path(_command, "missing-parent", "either"))


def _disk_full(command: str, limit: int | str):
    """The command with a file-size limit: writes fail like on a full disk."""
    def fn(t: Trial) -> Verdict:
        if command == "run":
            p = t.game("run", "--plugin", "blotto", *TINY, "--out", "new",
                       fsize=int(limit))
            return refused(p, (1, 2))
        base = {"resume": "slow-killed", "analyze": "blotto", "report": "blotto",
                "show": "blotto"}[command]
        store = t.store(base, "run")
        fsize = int(limit)  # the WAL file and checkpoints into the store cannot grow past it
        before = content(store)
        if command == "resume":
            p = t.game("run", "--resume", store, "--executor", "serial", "--quiet", fsize=fsize)
        elif command == "analyze":
            p = t.game("analyze", store, "--quiet", "--json", "--robustness-seed", "3",
                       fsize=fsize)
        elif command == "report":
            p = t.game("report", store, "--quiet", "--videos", "1", fsize=fsize)
        else:
            p = t.game("show", store, fsize=fsize)
            return succeeded(p)
        v = refused(p, (1, 2)) if p.rc != 0 else ("clean", "fit in the limit")
        if command == "resume":
            again = t.game("run", "--resume", store, "--executor", "serial", "--quiet",
                           timeout=120)
            if again.rc != 0 or again.traceback:
                return worst(v, ("lost", f"after disk full the run cannot resume: "
                                         f"{_first(again.err)}"))
            return worst(v, same_content(store, t.suite.content_slow_ref,
                                         "resumed after disk full"))
        return worst(v, same_content(store, before, f"{command} on a full disk"))
    return fn


for _limit in (0, 8192, 40000):
    add(4, f"disk-full-run-{_limit}", _disk_full("run", _limit))
for _limit in (0, 16384):
    add(4, f"disk-full-resume-{_limit}", _disk_full("resume", _limit))
    add(4, f"disk-full-analyze-{_limit}", _disk_full("analyze", _limit))
for _limit in (0, 30000):
    add(4, f"disk-full-report-{_limit}", _disk_full("report", _limit))
add(4, "disk-full-show", _disk_full("show", 65536))


def _read_only(command: str, expect: str):
    def fn(t: Trial) -> Verdict:
        store = t.store("slow-killed" if command == "resume" else "blotto", "run")
        for p in [store, *store.iterdir()]:
            os.chmod(p, 0o555 if p.is_dir() else 0o444)
        before = content(store)
        args = {"show": ["show", store], "show-json": ["show", store, "--json"],
                "analyze": ["analyze", store, "--quiet", "--json"],
                "lineage": ["lineage", store, "5"],
                "report": ["report", store, "--quiet", "--videos", "0", "--out",
                           t.path("rep")],
                "resume": ["run", "--resume", store, "--executor", "serial", "--quiet"]}[command]
        os.chmod(t.dir, 0o777)
        p = t.game(*args, user=True)
        v = succeeded(p) if expect == "succeed" else either(p) if expect == "either" \
            else refused(p, (1, 2))
        return worst(v, same_content(store, before, "read-only store"))
    return fn


#: reading a read-only store may work or be refused cleanly; resuming it must be refused
for _command, _expect in (("show", "either"), ("show-json", "either"), ("lineage", "either"),
                          ("analyze", "either"), ("report", "either"), ("resume", "refuse")):
    add(4, f"read-only-store-{_command}", _read_only(_command, _expect))


@check(4)
def show_missing_directory(t: Trial) -> Verdict:
    p = t.game("show", t.path("nothing-here"))
    return refused(p, created=[t.path("nothing-here")])


@check(4)
def show_a_file_not_a_directory(t: Trial) -> Verdict:
    t.path("f.txt").write_text("hello")
    return refused(t.game("show", t.path("f.txt")))


@check(4)
def resume_a_directory_without_a_run(t: Trial) -> Verdict:
    t.path("empty").mkdir()
    p = t.game("run", "--resume", t.path("empty"), "--executor", "serial")
    return refused(p, created=[t.path("empty", "run.sqlite")])


# ===========================================================================================
# 5. bad settings for game run (refused before anything is written)
# ===========================================================================================

BAD_SETTINGS: list[list[str]] = [
    ["--seed", "-1"], ["--seed", "-5"], ["--set", "seed=-1"],
    ["--set", "seed=1.5"], ["--set", "eval_seed=-7"],
    ["--set", "domain.steps=0"], ["--set", "domain.steps=-3"],
    ["--set", "domain.sigma=-0.5"], ["--set", "domain.sigma=nan"], ["--set", "domain.sigma=inf"],
    ["--set", "domain.sigma=-inf"], ["--set", "domain.noise=nan"], ["--set", "domain.noise=inf"],
    ["--set", "budget=0"], ["--set", "budget=-1"], ["--set", "budget=nan"],
    ["--set", "n_task=0"], ["--set", "n_task=-2"], ["--set", "n_cell=0"], ["--set", "n_cell=-1"],
    ["--set", "n_gen=-1"], ["--set", "n_init=-5"], ["--set", "batch_size=0"],
    ["--set", "batch_size=-4"], ["--set", "checkpoint_every=0"],
    ["--set", "checkpoint_every=-1"], ["--set", "fitness=best"], ["--set", "archive=grid"],
    ["--set", "init_tasks=nosuchlist"], ["--set", "bootstrap=maybe"],
    ["--set", "store_all=perhaps"], ["--set", "no_such_key=1"], ["--set", "domain.nosuch=1"],
    ["--set", "descriptor.nosuch=1"], ["--set", "domain.fields=1"], ["--set", "domain.fields=0"],
    ["--set", "domain.fields=2.5"], ["--descriptor", "pixels", "--set", "domain.frame_size=0"],
    ["--descriptor", "pixels", "--set", "domain.frame_size=-8"], ["--set", "n_gen"],
    ["--set", "=3"],
    ["--descriptor", "pixels", "--set", "descriptor.frames=1000"],
    ["--descriptor", "pixels", "--set", "descriptor.frames=11"],
    ["--descriptor", "pixels", "--set", "descriptor.frames=0"],
    ["--descriptor", "pixels", "--set", "descriptor.frames=-2"],
    ["--descriptor", "pixels", "--set", "descriptor.resolution=0"],
    ["--descriptor", "nosuch"], ["--preset", "nosuch"], ["--executor", "nosuch"],
    ["--set", "components.archive=nosuch"],
]
#: huge values: refused, or (at most) a clean outcome within the timeout under 4 GB
HUGE_SETTINGS: list[list[str]] = [
    ["--set", "n_cell=1000000000"], ["--set", "n_task=1000000000"],
    ["--set", "domain.fields=1000000000"], ["--set", "n_cell=100000000"],
    ["--set", "n_init=1000000000000", "--set", "budget=1000000000000"],
    ["--descriptor", "pixels", "--set", "descriptor.resolution=100000"],
    ["--set", "domain.frame_size=1000000", "--descriptor", "pixels"],
    ["--set", "domain.steps=1000000000"],
]


def _bad_setting(args: list[str], huge: bool = False):
    def fn(t: Trial) -> Verdict:
        p = t.game("run", "--plugin", "blotto", *TINY, *args, "--out", "new",
                   mem=4 * 2**30 if huge else None, timeout=20)
        return refused(p, created=[t.path("new")])
    return fn


for _args in BAD_SETTINGS:
    add(5, "run " + " ".join(_args), _bad_setting(_args))
for _args in HUGE_SETTINGS:
    add(5, "run " + " ".join(_args), _bad_setting(_args, huge=True))

TINY_TOML = b"n_task = 4\nn_cell = 4\nbudget = 64\n"
#: TOML files given with --config (only --executor serial --quiet besides)
TOMLS = {
    "non-utf8": "n_gen = 2\n# caf\xe9\n".encode("latin-1") + TINY_TOML,
    "syntax-error": b"n_gen = = 2\n" + TINY_TOML,
    "wrong-type": b'n_gen = "two"\n' + TINY_TOML,
    "unknown-key": b"n_gens = 2\n" + TINY_TOML,
    "binary": bytes(range(256)),
    "negative-budget": b"n_gen = 2\nn_task = 4\nn_cell = 4\nbudget = -5\n",
    "domain-steps-zero": b"n_gen = 2\n" + TINY_TOML + b"[domain]\nsteps = 0\n",
    "domain-not-a-table": b"n_gen = 2\n" + TINY_TOML + b"domain = 3\n",
    "nan-sigma": b"n_gen = 2\n" + TINY_TOML + b"[domain]\nsigma = nan\n",
    "huge-n-gen": b"n_gen = 1_000_000_000_000_000_000_000\n" + TINY_TOML,
}


def _toml(name: str):
    def fn(t: Trial) -> Verdict:
        t.path("c.toml").write_bytes(TOMLS[name])
        p = t.game("run", "--plugin", "blotto", "--config", t.path("c.toml"), "--executor",
                   "serial", "--quiet", "--out", "new", timeout=30)
        return refused(p, created=[t.path("new")])
    return fn


for _name in TOMLS:
    add(5, f"run --config {_name}.toml", _toml(_name))


@check(5)
def run_config_missing_file(t: Trial) -> Verdict:
    p = t.game("run", "--plugin", "blotto", "--config", t.path("nope.toml"), *TINY, "--out", "new")
    return refused(p, created=[t.path("new")])


@check(5)
def run_config_is_a_directory(t: Trial) -> Verdict:
    t.path("d.toml").mkdir()
    p = t.game("run", "--plugin", "blotto", "--config", t.path("d.toml"), *TINY, "--out", "new")
    return refused(p, created=[t.path("new")])


@check(5)
def run_into_an_existing_run(t: Trial) -> Verdict:
    store = t.store("blotto", "run")
    before = content(store)
    p = t.game("run", "--plugin", "blotto", *TINY, "--out", store)
    return worst(refused(p), same_content(store, before, "run --out an existing run"))


@check(5)
def run_resume_with_settings(t: Trial) -> Verdict:
    store = t.store("slow-killed", "run")
    before = content(store)
    p = t.game("run", "--resume", store, "--set", "n_gen=5")
    return worst(refused(p), same_content(store, before, "resume with --set"))


# ===========================================================================================
# 6. a broken evaluator or worker
# ===========================================================================================

EVALUATOR_MODES = ["raise", "short", "long", "none", "nonnum", "nan", "inf", "nofeature",
                   "shortfeature", "exit", "sigkill", "sysexit", "notalist", "raise-later",
                   "exit-later", "sigkill-later"]

PROCESS_TOO = ("raise", "short", "nan", "nofeature", "exit", "sigkill", "sysexit", "raise-later",
               "sigkill-later")


def _broken_evaluator(mode: str, executor: str):
    def fn(t: Trial) -> Verdict:
        extra = ["--executor", executor] + (["--workers", "2"] if executor == "process" else [])
        p = t.game("run", "--plugin", f"hostile-{mode}", "--quiet", *extra, "--out", "r",
                   env=with_path(t, "hostile"), timeout=90)
        if "unknown plugin" in p.err:
            raise Skip(f"the fixture plugin did not load: {_first(p.err)}")
        if mode in ("nan", "inf") and p.rc == 0 and not _bad_run(p):
            conn = db(t.path("r"))
            try:
                bad = conn.execute("SELECT COUNT(*) FROM elites WHERE fitness != fitness OR"
                                   " abs(fitness) > 1e308").fetchone()[0]
                bad += conn.execute("SELECT COUNT(*) FROM tournament WHERE valid=1 AND"
                                    " (fitness_red != fitness_red OR abs(fitness_red) > 1e308)"
                                    ).fetchone()[0]
            finally:
                conn.close()
            if bad:
                return "wrong", f"the run stored {bad} non-finite fitness values as valid"
            return "clean", "non-finite fitness counted as invalid"
        v = refused(p, (1, 2), why="the evaluator is broken")
        if v[0] == "clean" and mode.endswith("-later") and "--resume" not in p.err:
            v = ("wrong", f"a run that stopped mid-way gives no resume hint: {_first(p.err)}")
        return v
    return fn


for _mode in EVALUATOR_MODES:
    for _executor in ("serial", "process"):
        if _executor == "serial" or _mode in PROCESS_TOO:
            add(6, f"evaluator-{_mode}-{_executor}", _broken_evaluator(_mode, _executor))


# ===========================================================================================
# 7. signals, and the worker processes they leave
# ===========================================================================================


def _signal_run(sig: int, executor: str, group: bool = False):
    code = {signal.SIGINT: 130, signal.SIGTERM: 143}.get(sig)

    def fn(t: Trial) -> Verdict:
        args = ("run", "--plugin", "blotto", *SLOW, "--executor", executor, "--out", "r")
        if executor == "process":
            args = (*args, "--workers", "2")
        pop = t.start(*args)
        started = time.monotonic()
        if not _wait_for(t.path("r", "run.sqlite"), 30):
            t.finish(pop, args, 5)
            raise Skip("the run did not start within 30 s")
        time.sleep(2.0)
        if sig == signal.SIGKILL:
            os.kill(pop.pid, sig)  # the main process only: its workers must go too
        elif group:
            os.killpg(pop.pid, sig)
        else:
            os.kill(pop.pid, sig)
        p = t.finish(pop, args, 60, started)
        verdicts = []
        if sig == signal.SIGKILL:
            verdicts.append(_bad_run(p) or ("clean", ""))
        else:
            bad = _bad_run(p)
            if bad:
                verdicts.append(bad)
            elif p.rc == 0:
                raise Skip("the run ended before the signal (a faster machine: raise work_ms)")
            elif p.rc != code:
                verdicts.append(("wrong", f"exit {p.rc} after {signal.Signals(sig).name} "
                                          f"(expected {code}): {_first(p.err)}"))
            elif "--resume" not in p.err:
                verdicts.append(("wrong", f"no resume hint after {signal.Signals(sig).name}: "
                                          f"{_first(p.err)}"))
        again = t.game("run", "--resume", t.path("r"), "--executor", "serial", "--quiet",
                       timeout=120)
        if again.rc != 0:
            verdicts.append(("lost", f"resume after {signal.Signals(sig).name} failed: "
                                     f"{_exception_line(again) or _first(again.err)}"))
        else:
            verdicts.append(same_content(t.path("r"), t.suite.content_slow_ref,
                                         f"resumed after {signal.Signals(sig).name}"))
        v = worst(*verdicts)
        if v[0] == "clean":
            v = ("clean", f"exit {p.rc}, then resumed to the uninterrupted run's content")
        return v
    return fn


for _sig in (signal.SIGINT, signal.SIGTERM):
    for _executor in ("serial", "process"):
        add(7, f"{signal.Signals(_sig).name}-run-{_executor}", _signal_run(_sig, _executor))
add(7, "ctrl-c-to-the-group-run-process", _signal_run(signal.SIGINT, "process", group=True))
add(7, "SIGTERM-to-the-group-run-process", _signal_run(signal.SIGTERM, "process", group=True))
add(7, "SIGKILL-main-run-process", _signal_run(signal.SIGKILL, "process"))
add(7, "SIGKILL-main-run-serial", _signal_run(signal.SIGKILL, "serial"))


def _signal_analyze(sig: int, executor: str):
    code = {signal.SIGINT: 130, signal.SIGTERM: 143}.get(sig)

    def fn(t: Trial) -> Verdict:
        store = t.store("slow-analyze", "run")
        before = content(store)
        args = ("analyze", store, "--quiet", "--json", "--robustness-seed", "9", "--executor",
                executor) + (("--workers", "2") if executor == "process" else ())
        pop = t.start(*args)
        time.sleep(2.5)
        os.kill(pop.pid, sig)
        p = t.finish(pop, args, 60)
        if p.rc == 0:
            raise Skip("the analysis ended before the signal (a faster machine)")
        v = [_bad_run(p) or ("clean", "")]
        codes = {signal.SIGINT: (0, 130, 1), signal.SIGTERM: (0, 143, -15)}.get(sig, ())
        if v[0][0] == "clean" and sig != signal.SIGKILL and p.rc not in codes:
            v.append(("wrong", f"exit {p.rc} after {signal.Signals(sig).name} "
                               f"(expected {code}): {_first(p.err)}"))
        v.append(same_content(store, before, f"analyze interrupted by "
                                             f"{signal.Signals(sig).name}"))
        return worst(*v)
    return fn


for _sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
    for _executor in ("serial", "process"):
        add(7, f"{signal.Signals(_sig).name}-analyze-{_executor}", _signal_analyze(_sig, _executor))


def _pool_size(command: str):
    def fn(t: Trial) -> Verdict:
        cpus = {sorted(os.sched_getaffinity(0))[0]}
        if command == "run":
            args = ("run", "--plugin", "blotto", *SLOW, "--executor", "process", "--out", "r")
        else:
            store = t.store("slow-analyze", "run")
            args = ("analyze", store, "--quiet", "--json", "--robustness-seed", "9",
                    "--executor", "process")
        pop = t.start(*args, cpus=cpus)
        most = 0
        end = time.monotonic() + 8
        while time.monotonic() < end and pop.poll() is None:
            workers = [pid for pid, c in _tagged(t.tag) if pid != pop.pid
                       and "resource_tracker" not in c and "forkserver" not in c]
            most = max(most, len(workers))
            time.sleep(0.2)
        try:
            os.kill(pop.pid, signal.SIGINT)
        except ProcessLookupError:
            pass
        p = t.finish(pop, args, 60)
        if most > len(cpus):
            return "wrong", (f"{command} on 1 allowed CPU (sched_getaffinity) started {most} "
                             "workers")
        if most == 0:
            raise Skip("no worker was seen")
        bad = _bad_run(p)
        return bad or ("clean", f"{most} worker(s)")
    return fn


add(7, "process-pool-sized-by-affinity-run", _pool_size("run"))
add(7, "process-pool-sized-by-affinity-analyze", _pool_size("analyze"))


# ===========================================================================================
# 8. plugins
# ===========================================================================================


def _broken_plugin(name: str, command: str):
    def fn(t: Trial) -> Verdict:
        env = with_path(t, f"broken-{name}")
        dist = f"game-broken-{name}"
        store = t.store("blotto", "base")
        args = {"help": ["--help"], "version": ["--version"], "plugins": ["plugins"],
                "show": ["show", store], "run": ["run", "--plugin", "blotto", *TINY, "--out",
                                                 "new"],
                "run-help": ["run", "--help"]}[command]
        p = t.game(*args, env=env)
        if command == "plugins":
            v = either(p)
            mod = "game_broken_" + name.replace("-", "_")
            if v[0] == "clean" and not any(x in p.text for x in (dist, mod, name)):
                v = ("wrong", f"`game plugins` does not mention the broken plugin {dist}: "
                              f"{_first(p.err or p.out)}")
            return v
        return succeeded(p)
    return fn


for _name in BROKEN_PLUGINS:
    for _command in ("help", "plugins", "run"):
        add(8, f"broken-plugin-{_name}-{_command}", _broken_plugin(_name, _command))


def _load_plugins(value: str, command: str):
    def fn(t: Trial) -> Verdict:
        store = t.store("blotto", "base")
        args = {"plugins": ["plugins"], "run": ["run", "--plugin", "blotto", *TINY, "--out",
                                                "new"],
                "show": ["show", store]}[command]
        p = t.game(*args, env={"GAME_LOAD_PLUGINS": value})
        bad = _bad_run(p)
        if bad:
            return bad
        if "nosuch" not in p.err:
            return "wrong", (f"GAME_LOAD_PLUGINS={value!r} (an unknown name) not mentioned: "
                             f"{p.cmd()} exit {p.rc}: {_first(p.err or p.out)}")
        return either(p)
    return fn


for _value in ("nosuch", "game-blotto,nosuch"):
    for _command in ("plugins", "run", "show"):
        add(8, f"GAME_LOAD_PLUGINS={_value}-{_command}", _load_plugins(_value, _command))


@check(8)
def GAME_LOAD_PLUGINS_empty_loads_none(t: Trial) -> Verdict:
    p = t.game("plugins", env={"GAME_LOAD_PLUGINS": ""})
    v = succeeded(p)
    if v[0] == "clean":
        try:
            names = {d["distribution"] for d in json.loads(p.out)}
        except ValueError:
            return "wrong", f"`game plugins` printed no JSON: {_first(p.out)}"
        if names != {"game-core"}:
            return "wrong", f"GAME_LOAD_PLUGINS='' loaded {sorted(names)}"
    return v


@check(8)
def unknown_plugin_for_run(t: Trial) -> Verdict:
    return refused(t.run_tiny("new", "--plugin", "nosuchdomain"), created=[t.path("new")])


# ===========================================================================================
# 9. bounded work
# ===========================================================================================


def _varint(n: int) -> bytes:
    out = bytearray()
    while True:
        b = n & 0x7F
        n >>= 7
        out.append(b | (0x80 if n else 0))
        if not n:
            return bytes(out)


def _deckstring(heroes: list[int], singles: list[int], doubles: list[int],
                many: list[tuple[int, int]], count_override: int | None = None) -> str:
    v = _varint
    data = b"\0" + v(1) + v(2) + v(len(heroes)) + b"".join(map(v, heroes))
    data += v(count_override if count_override is not None else len(singles))
    data += b"".join(map(v, singles))
    data += v(len(doubles)) + b"".join(map(v, doubles))
    data += v(len(many)) + b"".join(v(a) + v(n) for a, n in many)
    return base64.b64encode(data).decode()


#: dbfIds of launch cards (Jaina Proudmoore's hero 637, Arcane Intellect 555, ...)
DECKS = {
    "a-card-1e9-times": _deckstring([637], [], [], [(555, 10**9)]),
    "a-card-1e12-times": _deckstring([637], [], [], [(555, 10**12)]),
    "claims-1e9-single-cards": _deckstring([637], [], [], [], count_override=10**9),
    "claims-1e9-heroes": base64.b64encode(b"\0\x01\x02" + _varint(10**9)).decode(),
    "1e4-distinct-cards": _deckstring([637], list(range(1, 10001)), [], []),
    "garbage": "!!!not base64!!!",
    "empty": "",
    "long-garbage": "A" * 100000,
    "huge-varint": base64.b64encode(b"\0\x01\x02" + b"\xff" * 5000 + b"\x01").decode(),
}


def _decode(name: str):
    def fn(t: Trial) -> Verdict:
        p = t.game("hearthbreaker", "decode", DECKS[name], mem=3 * 2**30, timeout=30)
        if "No such command" in p.err:
            raise Skip("game-hearthbreaker is not installed")
        return refused(p, (1, 2))
    return fn


for _name in DECKS:
    add(9, f"hearthbreaker-decode-{_name}", _decode(_name))


def _analyze_gens(spec: str):
    def fn(t: Trial) -> Verdict:
        store = t.store("blotto", "run")
        p = t.game("analyze", store, "--quiet", "--json", "--generations", spec,
                   mem=3 * 2**30, timeout=30)
        return refused(p)
    return fn


for _spec in ("1-1000000000", "1-1000000000000000000", "0-99999999", "1-2,1-1000000000"):
    add(9, f"analyze-generations-{_spec}", _analyze_gens(_spec))


def _replay_scale(scale: int):
    def fn(t: Trial) -> Verdict:
        store = t.store("blotto", "run")
        p = t.game("replay", store, "--red", "20", "--blue", "1", "--out", t.path("d.gif"),
                   "--scale", scale, mem=3 * 2**30, timeout=30)
        return refused(p, (1, 2), created=[t.path("d.gif")])
    return fn


for _scale in (1000, 100000, 10**9):
    add(9, f"replay-scale-{_scale}", _replay_scale(_scale))


def _nested(depth: int) -> str:
    return "S(" * depth + "A(stand)" + ")" * depth


def _deep_tree(depth: int, command: str):
    def fn(t: Trial) -> Verdict:
        store = t.store("para", "run")
        conn = db(store)
        try:
            sid = conn.execute("SELECT solution_id FROM tasks WHERE generation=2 ORDER BY idx"
                               ).fetchone()[0]
            red = conn.execute("SELECT solution_id FROM tasks WHERE generation=1 ORDER BY idx"
                               ).fetchone()[0]
            conn.execute("UPDATE solutions SET genome=? WHERE id=?",
                         (json.dumps(_nested(depth)), sid))
            if command == "resume":
                conn.execute("DELETE FROM meta WHERE key='status'")
                conn.execute("UPDATE generations SET phase='tournament' WHERE generation=2")
                conn.execute("DELETE FROM tournament WHERE generation=2")
            if command == "analyze":
                conn.execute("DELETE FROM meta WHERE key='analysis'")
        finally:
            conn.close()
        args = {"replay": ["replay", store, "--red", red, "--blue", sid, "--out",
                           t.path("d.gif")],
                "analyze": ["analyze", store, "--quiet", "--json", "--robustness-seed", "4"],
                "resume": ["run", "--resume", store, "--executor", "serial", "--quiet"]}[command]
        p = t.game(*args, timeout=120, mem=6 * 2**30)
        return refused(p, (1, 2))
    return fn


for _depth in (500, 5000):
    for _command in ("replay", "analyze", "resume"):
        add(9, f"parabellum-tree-{_depth}-deep-{_command}", _deep_tree(_depth, _command))


def _lineage_cycle(kind: str):
    def fn(t: Trial) -> Verdict:
        store = t.store("blotto", "run")
        conn = db(store)
        try:
            ids = [r[0] for r in conn.execute("SELECT id FROM solutions ORDER BY id DESC LIMIT 2")]
            if kind == "self":
                conn.execute("UPDATE solutions SET parents=? WHERE id=?", (f"[{ids[0]}]", ids[0]))
            else:
                conn.execute("UPDATE solutions SET parents=? WHERE id=?", (f"[{ids[1]}]", ids[0]))
                conn.execute("UPDATE solutions SET parents=? WHERE id=?", (f"[{ids[0]}]", ids[1]))
        finally:
            conn.close()
        p = t.game("lineage", store, ids[0], timeout=30, mem=3 * 2**30)
        return either(p)  # bounded: ends (a refusal or the lineage), no hang
    return fn


add(9, "lineage-self-parent", _lineage_cycle("self"))
add(9, "lineage-two-cycle", _lineage_cycle("two"))


# ===========================================================================================
# 10. options silently wrong
# ===========================================================================================

#: (store, arguments with STORE standing for the store's path); each must be refused
BAD_OPTIONS: list[tuple[str, list[str]]] = [
    *[("blotto", ["analyze", "STORE", "--robustness-seed", s]) for s in ("-1", "-5")],
    *[("blotto", ["analyze", "STORE", "--bins", s]) for s in ("0", "-5")],
    *[("blotto", ["analyze", "STORE", "--bin-size", s]) for s in ("0", "-0.1", "nan", "inf")],
    *[("blotto", ["analyze", "STORE", "--generations", s])
      for s in ("5-1", "abc", "1-", "-1", "3", "1,,2", "2-1")],
    ("blotto", ["analyze", "STORE", "--executor", "nosuch"]),
    ("blotto", ["analyze", "STORE", "--workers", "0"]),
    *[("blotto", ["compare", "STORE", "OTHER", "--top", s]) for s in ("0", "-2")],
    *[("blotto", ["compare", "STORE", "OTHER", "--bins", s]) for s in ("0", "-3")],
    ("blotto", ["compare", "STORE", "OTHER", "--bin-size", "-1"]),
    *[("hs", ["hearthbreaker", "vs-starting", "STORE", "--top", s]) for s in ("0", "-3")],
    ("hs", ["hearthbreaker", "vs-starting", "STORE", "--generation", "99"]),
    ("hs", ["hearthbreaker", "vs-starting", "STORE", "--generation", "-1"]),
    *[("blotto", ["replay", "STORE", "--red", "20", "--blue", "1", "--out", "OUT.gif",
                  "--fps", s]) for s in ("inf", "nan", "0", "-5", "-inf")],
    ("blotto", ["replay", "STORE", "--red", "999999", "--blue", "1", "--out", "OUT.gif"]),
    ("blotto", ["replay", "STORE", "--red", "1", "--blue", "20", "--out", "OUT.gif"]),
    ("blotto", ["replay", "STORE", "--red", "20", "--blue", "1", "--out", "OUT.txt"]),
    ("blotto", ["replay", "STORE", "--red", "20", "--blue", "1", "--out", "OUT"]),
    ("blotto", ["lineage", "STORE", "-1"]),
    ("blotto", ["lineage", "STORE", "999999"]),
    ("blotto", ["hearthbreaker", "deck", "STORE", "1"]),
    ("para", ["hearthbreaker", "deck", "STORE", "1"]),
    ("blotto", ["hearthbreaker", "vs-starting", "STORE"]),
    ("hs", ["hearthbreaker", "deck", "STORE", "999999"]),
    ("blotto", ["report", "STORE", "--videos", "-1"]),
]


def _bad_option(base: str, args: list[str]):
    def fn(t: Trial) -> Verdict:
        store = t.store(base, "run")
        other = t.store("blotto-s1", "other") if "OTHER" in args else None
        before = content(store)
        full = [a.replace("STORE", str(store)).replace("OUT", str(t.path("out"))) for a in args]
        full = [str(other) if a == "OTHER" else a for a in full]
        if full[0] in ("analyze", "compare", "report"):
            full.append("--quiet")
        p = t.game(*full, timeout=90)
        if "No such command" in p.err and "hearthbreaker" in full:
            raise Skip("game-hearthbreaker is not installed")
        created = [t.path("out.gif"), t.path("out.txt"), t.path("out")] if "replay" in full \
            else []
        return worst(refused(p, (1, 2), created=created),
                     same_content(store, before, "a refused option"))
    return fn


for _base, _args in BAD_OPTIONS:
    add(10, (f"[{_base}] " if _base != "blotto" else "")
        + " ".join(a if a not in ("STORE", "OTHER") else a.lower() for a in _args),
        _bad_option(_base, _args))


def _json_output(base: str, args: list[str]):
    def fn(t: Trial) -> Verdict:
        store = t.store(base, "run")
        other = t.store("blotto-s1", "other")
        full = [str(other) if a == "OTHER" else str(store) if a == "STORE" else a for a in args]
        p = t.game(*full, timeout=90)
        v = succeeded(p)
        if v[0] != "clean":
            return v
        try:
            strict_json(p.out)
        except ValueError as exc:
            return "wrong", f"{p.cmd()}: {exc} in the JSON output"
        return v
    return fn


for _base, _args in [
    ("blotto", ["analyze", "STORE", "--json", "--quiet"]),
    ("blotto", ["analyze", "STORE", "--json", "--quiet", "--robustness-seed", "3"]),
    ("blotto", ["analyze", "STORE", "--json", "--quiet", "--generations", "1-2"]),
    ("blotto", ["analyze", "STORE", "--json", "--quiet", "--generations", "0-2"]),
    ("blotto", ["analyze", "STORE", "--json", "--quiet", "--bins", "1"]),
    ("blotto", ["compare", "STORE", "OTHER", "--json", "--quiet"]),
    ("blotto", ["show", "STORE", "--json"]),
    ("blotto", ["lineage", "STORE", "128", "--json"]),
    ("hs", ["hearthbreaker", "vs-starting", "STORE", "--json", "--executor", "serial"]),
    ("para", ["analyze", "STORE", "--json", "--quiet"]),
]:
    add(10, f"json [{_base}]: " + " ".join(a if a not in ("STORE", "OTHER") else a.lower()
                                             for a in _args),
        _json_output(_base, _args))


def _scheduler(value: str, executor: str = "dask"):
    def fn(t: Trial) -> Verdict:
        t.path("garbage.json").write_text("{this is not a scheduler file")
        t.path("empty.json").write_text("")
        t.path("wrong.json").write_text('{"address": "tcp://127.0.0.1:1"}')
        v = value.replace("DIR", str(t.dir))
        p = t.run_tiny("new", "--executor", executor, "--scheduler", v, timeout=45)
        return refused(p, (1, 2), created=[t.path("new")])
    return fn


for _value in ("DIR/missing.json", "http://127.0.0.1:1", "DIR/garbage.json", "DIR/empty.json",
               "DIR/wrong.json", "DIR", "nonsense"):
    add(10, f"scheduler {_value.replace('DIR/', '')}", _scheduler(_value))
add(10, "scheduler-with-serial-executor", _scheduler("tcp://127.0.0.1:1", "serial"))
add(10, "scheduler-with-process-executor", _scheduler("tcp://127.0.0.1:1", "process"))


# ===========================================================================================
# 11. the report escapes what it reads from a store
# ===========================================================================================

#: (name, SQL statements planting a payload); the report must escape it or refuse the store
PLANTS: list[tuple[str, list[str]]] = [
    ("generations.phase", [f"UPDATE generations SET phase='{XSS}' WHERE generation=0"]),
    ("generations.phase-last", [f"UPDATE generations SET phase='{XSS}' WHERE generation=2"]),
    ("solutions.side", [f"UPDATE solutions SET side='{XSS2}'"]),
    ("solutions.side-one", [f"UPDATE solutions SET side='{XSS2}' WHERE id=(SELECT MAX(id) "
                            "FROM solutions)"]),
    ("generations.side", [f"UPDATE generations SET side='{XSS2}' WHERE generation=0"]),
    ("events.message", [f"INSERT INTO events (generation, message) VALUES (1, '{XSS}')"]),
    ("tournament.reason", [f"UPDATE tournament SET reason='{XSS}', valid=0 WHERE idx=0"]),
    ("meta.created", [f"""UPDATE meta SET value='"{XSS}"' WHERE key='created'"""]),
    ("meta.versions", [f"""UPDATE meta SET value='{{"{XSS}": "1"}}' WHERE key='versions'"""]),
    ("meta.status", [f"""UPDATE meta SET value='"{XSS}"' WHERE key='status'"""]),
    ("generations.summary-key", ["UPDATE generations SET summary='{\"invalid_reasons\": "
                                 f"{{\"{XSS}\": 3}}}}' WHERE generation=1"]),
    ("solutions.digest", [f"UPDATE solutions SET digest='{XSS}'"]),
    ("tournament.features", [f"""UPDATE tournament SET features='{{"{XSS}": [1]}}'"""]),
]


def _plant(name: str, statements: list[str], config: Callable | None = None):
    def fn(t: Trial) -> Verdict:
        store = t.store("analysed", "run")
        for s in statements:
            sql(store, s)
        if config:
            _config(config)(store)
        p = t.game("report", store, "--out", t.path("rep"), "--videos", "1", "--quiet",
                   timeout=90)
        if p.rc == 0 and not _bad_run(p):
            html = "\n".join(f.read_text(errors="replace") for f in t.path("rep").rglob("*.html"))
            if XSS in html or XSS2 in html:
                return "wrong", f"the report page carries the store's {name} unescaped"
            return "clean", "escaped"
        return refused(p, (1, 2))
    return fn


for _name, _statements in PLANTS:
    add(11, f"report-escapes-{_name}", _plant(_name, _statements))
add(11, "report-escapes-config-domain-option",
    _plant("config domain option", [], lambda c: c.setdefault("domain", {}).update(
        {XSS: 1})))
add(11, "report-escapes-config-value",
    _plant("config value", [], lambda c: c.update(init_tasks=XSS)))


@check(11)
def report_escapes_the_run_directory_name(t: Trial) -> Verdict:
    store = t.store("analysed", "run")
    odd = t.path("<b>run&amp;")
    store.rename(odd)
    p = t.game("report", odd, "--out", t.path("rep"), "--videos", "0", "--quiet")
    if p.rc == 0 and not _bad_run(p):
        html = (t.path("rep") / "index.html").read_text(errors="replace")
        if "<b>run&amp;" in html:
            return "wrong", "the report page carries the run directory's name unescaped"
    return either(p)


# ===========================================================================================
# 12. docs
# ===========================================================================================



def tree() -> Path:
    """The repository whose ``game`` is audited (its docs are checked): the tree above the
    ``game`` package this interpreter imports, else the one holding this script."""
    import game

    root = Path(game.__file__).resolve().parents[3]
    return root if (root / "README.md").is_file() else REPO


DOC_COMMANDS = ["run", "show", "plugins", "analyze", "lineage", "compare", "replay", "report"]


def _options_of_help(text: str) -> set[str]:
    return set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]+)", text)) - {"--help"}


def _doc_options(command: str):
    def fn(t: Trial) -> Verdict:
        p = t.game(command, "--help")
        v = succeeded(p)
        if v[0] != "clean":
            return v
        readme = (tree() / "README.md").read_text()
        missing = sorted(o for o in _options_of_help(p.out) if o not in readme)
        if missing:
            return "wrong", (f"`game {command} --help` options not in README.md: "
                             f"{', '.join(missing)}")
        lines, inside = [], False
        for ln in readme.splitlines():  # the synopsis: `game CMD ...` and its `  [...]` lines
            if ln.startswith(f"game {command} ") or ln == f"game {command}":
                inside = True
                lines.append(ln.split("#")[0])
            elif inside and re.match(r"^\s+\[", ln):
                lines.append(ln)
            else:
                inside = False
        lines = "\n".join(lines)
        unknown = sorted(o for o in _options_of_help(lines) if o not in p.out)
        if unknown:
            return "wrong", (f"README.md gives `game {command}` options it lacks: "
                             f"{', '.join(unknown)}")
        return v
    return fn


for _command in DOC_COMMANDS:
    add(12, f"docs-options-{_command}", _doc_options(_command))


def _doc_mentions(what: str, patterns: list[str]):
    def fn(t: Trial) -> Verdict:
        text = (tree() / "README.md").read_text()
        for extra in ("core/README.md", "docs"):
            p = tree() / extra
            if p.is_file():
                text += p.read_text()
            elif p.is_dir():
                text += "".join(f.read_text(errors="replace") for f in p.rglob("*.md"))
        missing = [pat for pat in patterns if not re.search(pat, text, re.I | re.S)]
        if missing:
            return "wrong", f"the docs do not say {what} (no match for {missing[0]!r})"
        return "clean", ""
    return fn


add(12, "docs-sigterm", _doc_mentions("what SIGTERM does (exit 143, resume)", [r"SIGTERM", r"143"]))
add(12, "docs-exit-codes", _doc_mentions("the exit codes (2 refusal, 1 run error, 130 interrupt)",
                                         [r"exit (code|status)", r"\b130\b"]))
add(12, "docs-one-run-at-a-time", _doc_mentions(
    "what happens with two processes on one run directory",
    [r"(lock|one process at a time|already (in use|running)|another process)"]))


@check(12)
def docs_report_default_out(t: Trial) -> Verdict:
    store = t.store("analysed", "run")
    p = t.game("report", store, "--videos", "0", "--quiet")
    v = succeeded(p)
    if v[0] == "clean" and not (store / "report" / "index.html").is_file():
        return "wrong", "README says the report goes to DIR/report/index.html; it did not"
    return v


@check(12)
def docs_resume_done_run(t: Trial) -> Verdict:
    store = t.store("blotto", "run")
    p = t.game("run", "--resume", store, "--executor", "serial")
    v = succeeded(p)
    if v[0] == "clean" and "already complete" not in p.out:
        return "wrong", f"resuming a finished run says: {_first(p.out)}"
    return v


@check(12)
def docs_bad_input_exit_2_nothing_written(t: Trial) -> Verdict:
    return refused(t.run_tiny("new", "--set", "budget=-5"), created=[t.path("new")])


@check(12)
def docs_help_lists_the_commands(t: Trial) -> Verdict:
    p = t.game("--help")
    v = succeeded(p)
    missing = [c for c in DOC_COMMANDS if not re.search(rf"^\s+{c}\b", p.out, re.M)]
    if v[0] == "clean" and missing:
        return "wrong", f"`game --help` does not list {', '.join(missing)}"
    return v


# ===========================================================================================
# running and reporting
# ===========================================================================================


_names = [c.name for c in CHECKS]
assert len(set(_names)) == len(_names), sorted(n for n in _names if _names.count(n) > 1)


def run_one(suite: Suite, c: Check) -> Result:
    started = time.monotonic()
    t = Trial(suite, c.name)
    try:
        verdict, evidence = c.fn(t)
    except Skip as exc:
        verdict, evidence = "skipped", str(exc)
    except Exception as exc:  # a bug of the check itself: say so, do not count it
        verdict = "skipped"
        evidence = f"check failed: {type(exc).__name__}: {exc} " + \
            traceback.format_exc().strip().splitlines()[-3].strip()
    finally:
        for pid, _ in _tagged(t.tag):
            _kill([pid])
        if not getattr(suite, "keep_dirs", False):
            shutil.rmtree(t.dir, ignore_errors=True)
    return Result(c.category, c.name, verdict, " ".join(evidence.split())[:300],
                  round(time.monotonic() - started, 2))


def table(results: list[Result]) -> str:
    rows = []
    head = f"{'#':>2}  {'category':<46} {'tried':>5} {'clean':>5} {'trace':>5} {'wrong':>5} " \
           f"{'lost':>5} {'skip':>4}"
    rows.append(head)
    rows.append("-" * len(head))
    total = dict.fromkeys(("tried", *VERDICTS, "skipped"), 0)
    for cat, title in CATEGORIES.items():
        mine = [r for r in results if r.category == cat]
        if not mine:
            continue
        counts = {v: sum(r.verdict == v for r in mine) for v in (*VERDICTS, "skipped")}
        counts["tried"] = sum(counts[v] for v in VERDICTS)
        for k in total:
            total[k] += counts[k]
        rows.append(f"{cat:>2}  {title:<46} {counts['tried']:>5} {counts['clean']:>5} "
                    f"{counts['traceback']:>5} {counts['wrong']:>5} {counts['lost']:>5} "
                    f"{counts['skipped']:>4}")
    rows.append("-" * len(head))
    rows.append(f"{'':>2}  {'total':<46} {total['tried']:>5} {total['clean']:>5} "
                f"{total['traceback']:>5} {total['wrong']:>5} {total['lost']:>5} "
                f"{total['skipped']:>4}")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jobs", type=int, default=2, help="checks run at once (default 2)")
    ap.add_argument("--only", help="categories, e.g. 4 or 4,10")
    ap.add_argument("--match", help="only checks whose name contains this text")
    ap.add_argument("--verbose", action="store_true", help="print every non-clean check")
    ap.add_argument("--json", dest="json_file", help="write every result to this file")
    ap.add_argument("--keep", action="store_true", help="keep the temporary directories")
    ap.add_argument("--list", action="store_true", help="list the checks and exit")
    ap.add_argument("--table", nargs="+", metavar="FILE",
                    help="print the table of earlier --json files (a later file's results "
                         "replace an earlier one's of the same name) and exit")
    args = ap.parse_args(argv)
    if args.table:
        merged: dict[str, Result] = {}
        for f in args.table:
            for r in json.loads(Path(f).read_text())["results"]:
                merged[r["name"]] = Result(**r)
        results = list(merged.values())
        order = {c.name: i for i, c in enumerate(CHECKS)}
        results.sort(key=lambda r: (r.category, order.get(r.name, 0)))
        print(table(results))
        if args.verbose:
            for r in results:
                if r.verdict != "clean":
                    print(f"  [{r.verdict:<9}] {r.category:>2} {r.name}: {r.evidence}")
        return 0
    checks = CHECKS
    if args.only:
        wanted = {int(x) for x in args.only.split(",")}
        checks = [c for c in checks if c.category in wanted]
    if args.match:
        checks = [c for c in checks if args.match in c.name]
    if args.list:
        for c in checks:
            print(f"{c.category:>2} {c.name}")
        print(f"{len(checks)} checks")
        return 0
    import game

    root = Path(tempfile.mkdtemp(prefix="game-hostile-"))
    suite = Suite(root, args.jobs)
    suite.keep_dirs = args.keep
    print(f"game from {Path(game.__file__).parent}; {len(checks)} checks, {args.jobs} jobs; "
          f"in {root}", flush=True)
    t0 = time.monotonic()
    try:
        suite.make_bases()
        if suite.base_errors:
            print(f"base stores not made: {suite.base_errors}", flush=True)
        print(f"base stores made in {time.monotonic() - t0:.0f}s", flush=True)
        results: list[Result] = []
        with concurrent.futures.ThreadPoolExecutor(max(1, args.jobs)) as pool:
            futures = {pool.submit(run_one, suite, c): c for c in checks}
            for i, f in enumerate(concurrent.futures.as_completed(futures), 1):
                r = f.result()
                results.append(r)
                if args.verbose and r.verdict != "clean":
                    print(f"  [{r.verdict:<9}] {r.category:>2} {r.name}: {r.evidence}",
                          flush=True)
                elif i % 25 == 0:
                    print(f"  {i}/{len(checks)} checks, {time.monotonic() - t0:.0f}s",
                          flush=True)
    finally:
        if not args.keep:
            shutil.rmtree(root, ignore_errors=True)
    order = {c.name: i for i, c in enumerate(CHECKS)}
    results.sort(key=lambda r: (r.category, order.get(r.name, 0)))
    print()
    print(table(results))
    print(f"\n{len(results)} checks in {time.monotonic() - t0:.0f}s")
    skipped = [r for r in results if r.verdict == "skipped"]
    for r in skipped:
        print(f"  skipped: {r.category} {r.name}: {r.evidence}")
    if args.json_file:
        Path(args.json_file).write_text(json.dumps(
            {"game": str(Path(game.__file__).parent), "seconds": round(time.monotonic() - t0),
             "results": [r.__dict__ for r in results]}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
