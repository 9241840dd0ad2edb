"""The run store against hostile inputs and concurrent writers: nothing executed, nothing lost,
one line each (issue #15, items 1, 2 and 4)."""

import hashlib
import json
import os
import pickle
import shutil
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from game.cli import cli
from game.rows import SolutionRow
from game.store import RunStore, StoreError, dump_state, load_state
from game.testing import run_content

GAME = [sys.executable, "-m", "game"]
SMALL = ["--plugin", "blotto", "--executor", "serial", "--quiet", "--seed", "5",
         "--set", "n_gen=2", "--set", "budget=120", "--set", "batch_size=16"]


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def one_error_line(result, name):
    """The command failed with exactly one ``Error:`` line naming ``name``, no traceback."""
    assert isinstance(result.exception, SystemExit), result.exception
    assert result.exit_code != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), result.stderr
    assert str(name) in lines[0], lines[0]
    return lines[0]


def snapshot(directory):
    """Every file of a directory with its content digest."""
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "dir"
            for p in Path(directory).iterdir()}


@pytest.fixture(scope="module")
def valid_run(tmp_path_factory):
    """A small complete blotto run (closed, all in run.sqlite)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-blotto")
        from game import plugins

        plugins.reset()
        out = tmp_path_factory.mktemp("valid") / "run"
        result = invoke("run", *SMALL, "--out", out)
        assert result.exit_code == 0, result.output
        plugins.reset()
    return out


def copy_run(valid_run, tmp_path, name="run"):
    target = tmp_path / name
    shutil.copytree(valid_run, target)
    return target


def sql(directory, *statements):
    conn = sqlite3.connect(directory / "run.sqlite")
    with conn:
        for s in statements:
            conn.execute(s)
    conn.close()


# -- 1. no pickle --------------------------------------------------------------------------

class Evil:
    """Unpickling this creates the file ``path``: proof that a store ran code."""

    def __init__(self, path):
        self.path = str(path)

    def __reduce__(self):
        return (open, (self.path, "w"))


def interrupted_in_search(directory):
    """Make a complete run look killed inside generation 2's search."""
    sql(directory,
        "DELETE FROM meta WHERE key = 'status'",
        "UPDATE generations SET phase = 'search' WHERE generation = 2",
        "DELETE FROM tasks WHERE generation = 2", "DELETE FROM elites WHERE generation = 2",
        "DELETE FROM tournament WHERE generation = 2")


@pytest.mark.parametrize("schema", [2, 1])
def test_a_pickled_checkpoint_is_refused_in_one_line_and_never_unpickled(valid_run, tmp_path,
                                                                          schema):
    run = copy_run(valid_run, tmp_path)
    marker = tmp_path / "marker"
    interrupted_in_search(run)
    conn = sqlite3.connect(run / "run.sqlite")
    with conn:
        conn.execute("INSERT INTO checkpoints VALUES (2, 16, ?)",
                     (pickle.dumps({"rng": Evil(marker), "evaluations": 16}),))
        conn.execute("UPDATE meta SET value = ? WHERE key = 'schema'", (json.dumps(schema),))
    conn.close()
    result = invoke("run", "--resume", run, "--executor", "serial", "--quiet")
    line = one_error_line(result, run)
    assert "pickled" in line
    assert not marker.exists()


def test_checkpoints_are_json_and_resume_from_them_exactly(tmp_path, monkeypatch):
    from game.search import GenerationSearch

    settings = [*SMALL, "--set", "checkpoint_every=32"]
    assert invoke("run", *settings, "--out", tmp_path / "reference").exit_code == 0

    class Killed(Exception):
        pass

    original = GenerationSearch._checkpoint

    def checkpoint_then_die(self):
        original(self)
        if self.generation == 2 and self.counters["evaluations"] >= 64:
            raise Killed

    monkeypatch.setattr(GenerationSearch, "_checkpoint", checkpoint_then_die)
    run = tmp_path / "run"
    assert isinstance(invoke("run", *settings, "--out", run).exception, Killed)
    monkeypatch.setattr(GenerationSearch, "_checkpoint", original)
    conn = sqlite3.connect(run / "run.sqlite")
    (kind, text), = conn.execute("SELECT typeof(state), state FROM checkpoints").fetchall()
    conn.close()
    assert kind == "text" and json.loads(text)["evaluations"] == 64
    done = invoke("run", "--resume", run, "--executor", "serial", "--quiet")
    assert done.exit_code == 0, done.output
    assert run_content(run) == run_content(tmp_path / "reference")


def test_checkpoint_state_round_trips_exactly_through_json():
    rng = np.random.default_rng(123)
    rng.integers(10, size=7)
    state = {"rng": rng.bit_generator.state, "evaluations": 3, "next_id": 10, "inserts": 2,
             "timings": {"x": 0.1 + 0.2}, "invalid_reasons": {"too many": 1}, "t": (1, 2)}
    back = load_state(dump_state(state))
    assert back == state
    again = np.random.default_rng(0)
    again.bit_generator.state = back["rng"]
    assert (again.random(5) == rng.random(5)).all()
    mt = np.random.MT19937(4).state  # arrays, exactly
    mt_back = load_state(dump_state(mt))
    assert (mt_back["state"]["key"] == mt["state"]["key"]).all()
    assert mt_back["state"]["key"].dtype == mt["state"]["key"].dtype


def test_no_pickle_anywhere_in_the_core():
    core = Path(__file__).parents[2] / "core" / "src" / "game"
    users = [p.name for p in core.rglob("*.py") if "import pickle" in p.read_text()]
    assert users == []


def test_a_newer_schema_is_refused_in_one_line_by_every_command(valid_run, tmp_path):
    run = copy_run(valid_run, tmp_path)
    sql(run, "UPDATE meta SET value = '99' WHERE key = 'schema'")
    for args in (["show", run], ["analyze", run, "--quiet"],
                 ["run", "--resume", run, "--executor", "serial", "--quiet"]):
        assert "newer GAME" in one_error_line(invoke(*args), run)


# -- 2. one writer per run directory ---------------------------------------------------------

HOLD = """
import sys, time
from game.store import RunStore
store = RunStore.open(sys.argv[1], command="test holder")
print("locked", flush=True)
time.sleep(60)
"""


def test_a_second_writer_is_refused_naming_the_holder(valid_run, tmp_path):
    run = copy_run(valid_run, tmp_path)
    holder = subprocess.Popen([sys.executable, "-c", HOLD, str(run)], stdout=subprocess.PIPE,
                              text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        before = run_content(run)
        for args in (["run", "--resume", run, "--executor", "serial", "--quiet"],
                     ["analyze", run, "--quiet"]):
            line = one_error_line(invoke(*args), run)
            assert f"being written by process {holder.pid} (test holder)" in line
        assert invoke("show", run, "--json").exit_code == 0  # readers are welcome
        with pytest.raises(StoreError, match=str(holder.pid)):
            RunStore.open(run)
    finally:
        holder.kill()
        holder.wait()
    assert run_content(run) == before
    again = invoke("analyze", run, "--quiet", "--json")  # the lock went with its holder
    assert again.exit_code == 0, again.output


def _checkpointed(path):
    try:
        conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=5)
        try:
            return conn.execute("SELECT COUNT(*) FROM checkpoints WHERE evaluations > 0"
                                ).fetchone()[0] > 0
        finally:
            conn.close()
    except sqlite3.Error:
        return False


RACE = ["--plugin", "blotto", "--executor", "serial", "--quiet", "--seed", "8",
        "--set", "n_gen=2", "--set", "budget=600", "--set", "batch_size=8",
        "--set", "checkpoint_every=40", "--set", "domain.work_ms=0.5"]


def test_a_paused_writer_keeps_its_run_and_a_second_one_is_refused(tmp_path):
    reference = tmp_path / "reference"
    assert invoke("run", *RACE, "--out", reference).exit_code == 0
    run = tmp_path / "run"
    env = {**os.environ, "GAME_LOAD_PLUGINS": "game-blotto"}
    first = subprocess.Popen([*GAME, "run", *RACE, "--out", str(run)], env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while not _checkpointed(run / "run.sqlite"):
            assert first.poll() is None, first.communicate()
            assert time.monotonic() < deadline
            time.sleep(0.005)
        first.send_signal(signal.SIGSTOP)
        second = subprocess.run([*GAME, "run", "--resume", str(run), "--executor", "serial",
                                 "--quiet"], env=env, capture_output=True, text=True, timeout=60)
        assert second.returncode == 2
        lines = second.stderr.strip().splitlines()
        assert len(lines) == 1 and f"being written by process {first.pid}" in lines[0], lines
    finally:
        first.send_signal(signal.SIGCONT)
    out, err = first.communicate(timeout=120)
    assert first.returncode == 0, err
    assert run_content(run) == run_content(reference)


def test_a_stale_writer_cannot_move_the_run_back(tmp_path):
    # two writers in one process share the lock: what a writer that bypassed it could do
    a = RunStore.create(tmp_path / "run", {"config": {"plugin": "blotto"}})
    a.initial_tasks("blue", [SolutionRow(0, "blue", 0, [], (), 1.0, "d")], [0], 1)
    state = {"rng": np.random.default_rng(0).bit_generator.state, "evaluations": 0,
             "next_id": 1, "inserts": 0, "invalid": 0, "bootstrap": 0, "invalid_reasons": {},
             "timings": {}}
    a.begin_generation(1, "red", state, [])
    a.checkpoint(1, {**state, "evaluations": 100, "next_id": 101, "inserts": 5}, [])
    b = RunStore.open(tmp_path / "run")
    with pytest.raises(StoreError, match="ahead of this one"):
        b.checkpoint(1, {**state, "evaluations": 50, "next_id": 51, "inserts": 2}, [])
    with pytest.raises(StoreError, match="next_id back"):
        b.set_meta("next_id", 60)
    assert a.meta("next_id") == 101
    assert a.load_checkpoint(1)["evaluations"] == 100


# -- 4. readers change nothing; damaged stores give one line -------------------------------

def test_read_commands_never_modify_a_store(valid_run, tmp_path):
    run = copy_run(valid_run, tmp_path)
    assert invoke("analyze", run, "--quiet", "--json").exit_code == 0
    other = copy_run(run, tmp_path, "other")
    for d in (run, other):  # a store shared as one file, in rollback-journal mode
        conn = sqlite3.connect(d / "run.sqlite")
        conn.execute("PRAGMA journal_mode=DELETE")
        conn.close()
        (d / "run.lock").unlink(missing_ok=True)
    before = snapshot(run)
    blue = json.loads(invoke("show", run, "--json").output)["generations"][2]["tasks"][0]["id"]
    for args in (["show", run], ["show", run, "--json"], ["lineage", run, blue],
                 ["lineage", run, blue, "--json"], ["compare", run, other, "--quiet", "--json"]):
        result = invoke(*args)
        assert result.exit_code == 0, (args, result.output)
        assert snapshot(run) == before, args


def test_a_read_only_store_is_read_and_analyzed_without_caching(valid_run, tmp_path,
                                                                 monkeypatch):
    run = copy_run(valid_run, tmp_path)
    before = snapshot(run)
    # what a read-only file and directory mean to a user who is not root
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, m, **kw: False if m & os.W_OK and str(
        p).startswith(str(run)) else real(p, m, **kw))
    os.chmod(run / "run.sqlite", 0o444)
    os.chmod(run, 0o555)
    try:
        shown = invoke("show", run, "--json")
        assert shown.exit_code == 0
        result = invoke("analyze", run, "--quiet", "--json")
        assert result.exit_code == 0, result.output
        assert "not stored" in result.stderr and len(result.stderr.strip().splitlines()) == 1
        assert json.loads(result.stdout)["duels"] > 0
        assert "being written" not in result.stderr
        resumed = invoke("run", "--resume", run, "--executor", "serial", "--quiet")
        assert "read-only" in one_error_line(resumed, run)
    finally:
        os.chmod(run, 0o755)
        os.chmod(run / "run.sqlite", 0o644)
    assert snapshot(run) == before


def test_an_empty_store_is_refused_not_converted(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    (run / "run.sqlite").touch()
    for args in (["show", run], ["analyze", run, "--quiet"],
                 ["run", "--resume", run, "--executor", "serial", "--quiet"]):
        assert "empty" in one_error_line(invoke(*args), run)
        assert (run / "run.sqlite").stat().st_size == 0
        assert [p.name for p in run.iterdir()] == ["run.sqlite"]


def _flip(offset):
    def damage(d):
        path = d / "run.sqlite"
        data = bytearray(path.read_bytes())
        at = offset if offset >= 0 else len(data) + offset
        data[at] ^= 0xFF
        path.write_bytes(bytes(data))
    return damage


def _truncate(length):
    def damage(d):
        path = d / "run.sqlite"
        data = path.read_bytes()
        n = length if length >= 0 else len(data) + length
        path.write_bytes(data[:n])
    return damage


def _sql(*statements):
    return lambda d: sql(d, *statements)


def _zero_last_page(d):
    """The last page zeroed: a file SQLite's integrity check fails, which no query may read."""
    path = d / "run.sqlite"
    data = bytearray(path.read_bytes())
    size = int.from_bytes(data[16:18], "big") or 65536
    data[len(data) - size:] = bytes(size)
    path.write_bytes(bytes(data))


def _config(**change):
    def damage(d):
        conn = sqlite3.connect(d / "run.sqlite")
        with conn:
            config = json.loads(conn.execute("SELECT value FROM meta WHERE key = 'config'")
                                .fetchone()[0])
            conn.execute("UPDATE meta SET value = ? WHERE key = 'config'",
                         (json.dumps({**config, **change}),))
        conn.close()
    return damage


def _replace(content):
    def damage(d):
        (d / "run.sqlite").unlink()
        if content is None:
            (d / "run.sqlite").mkdir()
        else:
            (d / "run.sqlite").write_bytes(content)
    return damage


TABLES = ["meta", "solutions", "generations", "tasks", "elites", "tournament", "events",
          "checkpoints", "inserts", "evaluations"]
META = ["config", "versions", "status", "next_id", "schema", "executor", "created"]
DAMAGES = {
    **{f"truncated-{n}": _truncate(n) for n in (50, 100, 1000, 4096, 4097, 8192, 20000, -4096,
                                                 -100, -1)},
    **{f"header-byte-{n}": _flip(n) for n in (0, 7, 16, 18, 19, 21, 28, 40, 44, 48, 56, 96)},
    **{f"page-byte-{n}": _flip(n) for n in (4096, 4100, 4096 * 2 + 8, 4096 * 3 + 2000,
                                            4096 * 5 + 100, -2000, -4000)},
    **{f"dropped-{t}": _sql(f"DROP TABLE {t}") for t in TABLES},
    **{f"bad-json-meta-{k}": _sql(f"UPDATE meta SET value = '{{oops' WHERE key = '{k}'")
       for k in META},
    "wrong-json-config": _sql("UPDATE meta SET value = '[1, 2]' WHERE key = 'config'"),
    "bad-json-summary": _sql("UPDATE generations SET summary = '{oops' WHERE generation = 1"),
    "list-summary": _sql("UPDATE generations SET summary = '[1]' WHERE generation = 1"),
    "bad-json-timings": _sql("UPDATE generations SET timings = 'nan}' WHERE generation = 2"),
    "bad-json-genome": _sql("UPDATE solutions SET genome = '{oops' WHERE id IN"
                            " (SELECT solution_id FROM tasks WHERE generation = 1)"),
    "bad-json-features": _sql("UPDATE tournament SET features = '{oops'"),
    "odd-elite-behaviour": _sql("UPDATE elites SET behaviour = x'010203' WHERE cell = 0"),
    "short-elite-behaviour": _sql("UPDATE elites SET behaviour = x'01020304' WHERE cell = 0"),
    "odd-duel-behaviour": _sql("UPDATE tournament SET behaviour = x'0102030405' WHERE idx = 3"),
    "short-duel-behaviour": _sql("UPDATE tournament SET behaviour = x'00000000' WHERE idx = 3"),
    "text-duel-behaviour": _sql("UPDATE tournament SET behaviour = 'abc' WHERE idx = 4"),
    "dangling-task": _sql("UPDATE tasks SET solution_id = 999999 WHERE generation = 2 AND idx = 0"),
    "dangling-elite": _sql("UPDATE elites SET solution_id = 999999 WHERE cell = 0"),
    "dangling-duel": _sql("UPDATE tournament SET red_id = 999999 WHERE idx = 0"),
    "text-in-counts": _sql("UPDATE generations SET evaluations = 'many' WHERE generation = 1"),
    **{f"parents-{n}": _sql(f"UPDATE solutions SET parents = '{v}' WHERE id IN"
                            " (SELECT solution_id FROM tasks WHERE generation = 2)")
       for n, v in (("dangling", "[999999]"), ("bad-json", "{oops"), ("not-a-list", '"x"'))},
    "zeroed-last-page": _zero_last_page,
    "config-n-gen-text": _config(n_gen="ten"),
    "config-domain-list": _config(domain=[1]),
    "generation-row-deleted": _sql("DELETE FROM generations WHERE generation = 1"),
    "dangling-elite-generation": _sql("UPDATE elites SET generation = 77 WHERE rowid ="
                                      " (SELECT MIN(rowid) FROM elites)"),
    "solutions-emptied": _sql("DELETE FROM solutions"),
    "wrong-dim-duel-behaviour": _sql("UPDATE tournament SET behaviour = x'0000803f'"
                                     " WHERE idx = 0"),
    "dangling-duel-blue": _sql("UPDATE tournament SET blue_id = 999999 WHERE idx = 1"),
    "not-sqlite": _replace(b"this is not a database\n" * 100),
    "random-bytes": _replace(np.random.default_rng(0).bytes(8192)),
    "directory": _replace(None),
}


#: damages that show (and analyze, and every writer) must refuse, not only read: what they
#: would show or analyse is wrong (the audit's category 4, benchmarks/hostile.py)
REFUSED = {"zeroed-last-page", "config-n-gen-text", "config-domain-list",
           "generation-row-deleted", "dangling-elite-generation", "solutions-emptied",
           "dangling-task", "dangling-elite", "dangling-duel", "dangling-duel-blue"}
#: damages only analyze must refuse (show does not read behaviours)
REFUSED_BY_ANALYZE = {"wrong-dim-duel-behaviour", "short-duel-behaviour", "odd-duel-behaviour",
                      "text-duel-behaviour"}


@pytest.mark.parametrize("name", sorted(DAMAGES))
def test_a_damaged_store_gives_one_error_line_never_a_traceback(valid_run, tmp_path, name):
    run = copy_run(valid_run, tmp_path)
    conn = sqlite3.connect(run / "run.sqlite")
    lineage_of = conn.execute("SELECT solution_id FROM tasks WHERE generation = 2").fetchone()[0]
    conn.close()
    DAMAGES[name](run)
    path = run / "run.sqlite"
    before = hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else None
    for args in (["show", run], ["show", run, "--json"]):
        result = invoke(*args)
        if result.exit_code != 0 or name in REFUSED:
            assert "the store is damaged" in one_error_line(result, run) or name not in REFUSED
        assert (hashlib.sha256(path.read_bytes()).hexdigest() if path.is_file() else None
                ) == before, "show changed the store"
    result = invoke("analyze", run, "--quiet", "--json")
    if result.exit_code != 0 or name in REFUSED | REFUSED_BY_ANALYZE:
        line = one_error_line(result, run)
        if name in REFUSED | REFUSED_BY_ANALYZE:
            assert "the store is damaged" in line, line
            assert hashlib.sha256(path.read_bytes()).hexdigest() == before, (
                "analyze wrote into a damaged store")
    result = invoke("lineage", run, lineage_of, "--json")
    if result.exit_code != 0:
        one_error_line(result, run)


# -- a full disk, and --out where nothing can be written -----------------------------------

FULL = ["--plugin", "blotto", "--executor", "serial", "--quiet", "--seed", "5",
        "--set", "n_gen=3", "--set", "budget=300", "--set", "batch_size=16",
        "--set", "checkpoint_every=32"]


def _game_with_file_limit(limit, *args):
    """``game ARGS`` in a process that cannot write files beyond ``limit`` bytes (a full disk:
    writes fail with EFBIG, SIGXFSZ ignored)."""
    import resource

    def small_disk():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return subprocess.run([*GAME, *map(str, args)], preexec_fn=small_disk, capture_output=True,
                          text=True, timeout=120,
                          env={**os.environ, "GAME_LOAD_PLUGINS": "game-blotto"})


def test_a_full_disk_ends_in_one_line_and_the_run_and_analysis_resume(tmp_path):
    reference = tmp_path / "reference"
    assert invoke("run", *FULL, "--out", reference).exit_code == 0
    run = tmp_path / "run"
    full = _game_with_file_limit(150_000, "run", *FULL, "--out", run)
    assert full.returncode == 2
    lines = full.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"Error: {run / 'run.sqlite'}"), lines
    assert "full" in lines[0] and f"game run --resume {run}" in lines[0]
    resumed = invoke("run", "--resume", run, "--executor", "serial", "--quiet")
    assert resumed.exit_code == 0, resumed.output
    assert run_content(run) == run_content(reference)

    full = _game_with_file_limit(20_000, "analyze", run, "--quiet", "--json")
    assert full.returncode == 2
    lines = full.stderr.strip().splitlines()
    assert len(lines) == 1 and "full" in lines[0] and str(run) in lines[0], lines
    assert run_content(run) == run_content(reference)
    analysed = invoke("analyze", run, "--quiet", "--json")
    assert analysed.exit_code == 0, analysed.output
    assert json.loads(analysed.stdout) == json.loads(
        invoke("analyze", reference, "--quiet", "--json").stdout) | {
        "timings": json.loads(analysed.stdout)["timings"]}


@pytest.mark.parametrize("where", ["file-parent", "proc"])
def test_an_out_where_nothing_can_be_written_is_one_line_before_anything_is_written(
        tmp_path, where):
    (tmp_path / "file").write_text("a file, not a directory")
    out = {"file-parent": tmp_path / "file" / "run", "proc": Path("/proc/game-run")}[where]
    before = sorted(p.name for p in tmp_path.iterdir())
    line = one_error_line(invoke("run", *SMALL, "--out", out), out)
    assert "--out" in line
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.parametrize("genome", ['"abc"', "[1, 2]", '{"a": 1}',
                                    "[-5, 1, 1, 1, 1, 1, 1, 1, 1, 1]"])
def test_a_stored_genome_that_does_not_fit_the_domain_is_one_line(valid_run, tmp_path, genome):
    run = copy_run(valid_run, tmp_path)
    conn = sqlite3.connect(run / "run.sqlite")
    red = conn.execute("SELECT solution_id FROM tasks WHERE generation = 1").fetchone()[0]
    blue = conn.execute("SELECT solution_id FROM tasks WHERE generation = 2").fetchone()[0]
    with conn:
        conn.execute("UPDATE solutions SET genome = ? WHERE id = ?", (genome, red))
    conn.close()
    for args in (["analyze", run, "--quiet", "--robustness-seed", "3"],
                 ["replay", run, "--red", red, "--blue", blue, "--out", tmp_path / "duel.gif"]):
        assert f"genome of solution {red}" in one_error_line(invoke(*args), run)
    interrupted_in_search(run)  # generation 2's search needs generation 1's tasks again
    resumed = invoke("run", "--resume", run, "--executor", "serial", "--quiet")
    assert f"genome of solution {red}" in one_error_line(resumed, run)


def _good_state():
    return {"rng": np.random.default_rng(1).bit_generator.state, "evaluations": 16,
            "invalid": 0, "bootstrap": 0, "inserts": 0, "next_id": 10 ** 6,
            "invalid_reasons": {}, "timings": {"evaluate": 0.0}}


CHECKPOINTS = {
    "not-json": "{oops",
    "a-list": "[1, 2]",
    "no-counters": json.dumps({"rng": _good_state()["rng"]}),
    "text-counter": json.dumps({**_good_state(), "evaluations": "16"}),
    "negative-counter": json.dumps({**_good_state(), "next_id": -1}),
    "no-timings": json.dumps({k: v for k, v in _good_state().items() if k != "timings"}),
    "unknown-generator": json.dumps({**_good_state(), "rng": {"bit_generator": "system"}}),
    "bad-generator-state": json.dumps({**_good_state(), "rng": {"bit_generator": "PCG64",
                                                               "state": {"state": "x"}}}),
    "object-array": json.dumps({**_good_state(), "x": {"__ndarray__": "|O", "shape": [1],
                                                       "data": [1]}}),
    "huge-int": '{"evaluations": 1' + "0" * 5000 + "}",
}


@pytest.mark.parametrize("name", sorted(CHECKPOINTS))
def test_a_crafted_json_checkpoint_is_one_line_on_resume(valid_run, tmp_path, name):
    run = copy_run(valid_run, tmp_path)
    interrupted_in_search(run)
    conn = sqlite3.connect(run / "run.sqlite")
    with conn:
        conn.execute("INSERT INTO checkpoints VALUES (2, 16, ?)", (CHECKPOINTS[name],))
    conn.close()
    resumed = invoke("run", "--resume", run, "--executor", "serial", "--quiet")
    assert "checkpoint of generation 2" in one_error_line(resumed, run)


@pytest.fixture(scope="module")
def killed_in_search(tmp_path_factory):
    """A run killed inside generation 2's search, after a checkpoint with inserts."""
    from game import plugins
    from game.search import GenerationSearch

    original = GenerationSearch._checkpoint

    def checkpoint_then_die(self):
        original(self)
        if self.generation == 2 and self.counters["evaluations"] >= 64:
            raise KeyboardInterrupt

    run = tmp_path_factory.mktemp("killed") / "run"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-blotto")
        plugins.reset()
        mp.setattr(GenerationSearch, "_checkpoint", checkpoint_then_die)
        invoke("run", *SMALL, "--set", "checkpoint_every=32", "--out", run)
        plugins.reset()
    assert _checkpointed(run / "run.sqlite")
    return run


INSERTS = {
    "task-out-of-range": "UPDATE inserts SET task = 999 WHERE seq = 1",
    "negative-task": "UPDATE inserts SET task = -1 WHERE seq = 1",
    "short-behaviour": "UPDATE inserts SET behaviour = x'00000000'",
    "infinite-fitness": "UPDATE inserts SET fitness = 9e999 WHERE seq = 2",
}


@pytest.mark.parametrize("name", sorted(INSERTS))
def test_a_crafted_insert_log_is_one_line_on_resume(killed_in_search, tmp_path, name):
    run = copy_run(killed_in_search, tmp_path)
    assert invoke("show", run).exit_code == 0
    sql(run, INSERTS[name])
    resumed = invoke("run", "--resume", run, "--executor", "serial", "--quiet")
    assert "insert" in one_error_line(resumed, run)


def test_a_planted_lock_link_is_refused_and_its_target_untouched(valid_run, tmp_path):
    run = copy_run(valid_run, tmp_path)
    victim = tmp_path / "victim.txt"
    victim.write_text("precious\n")
    (run / "run.lock").unlink(missing_ok=True)
    (run / "run.lock").symlink_to(victim)
    for args in (["run", "--resume", run, "--executor", "serial", "--quiet"],
                 ["analyze", run, "--quiet"]):
        assert "symbolic link" in one_error_line(invoke(*args), run)
    assert invoke("show", run).exit_code == 0
    assert victim.read_text() == "precious\n"
