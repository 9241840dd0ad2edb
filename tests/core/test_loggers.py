"""Progress as a user reads it outside a terminal (plain lines) and as a run's log files
(``game run --log csv:PATH`` / ``--log jsonl:PATH``), checked against ``game show --json``."""

import csv
import io
import json
import re

import pytest
from click.testing import CliRunner
from game import hookimpl, plugins, progress
from game.cli import cli
from game.executors import SerialExecutor

#: 2 generations of 120 evaluations in batches of 16 (7 of 16, then 8), 10 tasks of 5 cells
#: (capacity 50), tournaments of 10 new x 10 previous tasks = 100 duels in batches of 16
SMALL = ["--plugin", "blotto", "--executor", "serial", "--set", "n_gen=2",
         "--set", "budget=120", "--set", "batch_size=16"]
BATCHES = [16, 32, 48, 64, 80, 96, 112, 120]
DUEL_BATCHES = [16, 32, 48, 64, 80, 96, 100]


@pytest.fixture(autouse=True)
def _not_a_terminal(monkeypatch):
    """Rich's own overrides would turn CliRunner's stderr into a terminal."""
    for var in ("FORCE_COLOR", "TTY_COMPATIBLE"):
        monkeypatch.delenv(var, raising=False)


def invoke(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def _jsonl(path):
    return [json.loads(line) for line in path.read_text().splitlines()]


def _show(out):
    return json.loads(invoke("show", str(out), "--json").output)["generations"]


def test_jsonl_and_csv_logs_hold_every_batch_and_generation_as_game_show_counts(tmp_path):
    out, jl, cs = tmp_path / "run", tmp_path / "p.jsonl", tmp_path / "p.csv"
    result = invoke("run", *SMALL, "--quiet", "--out", str(out), "--log", f"jsonl:{jl}",
                    "--log", f"csv:{cs}")
    assert result.exit_code == 0 and result.stderr == ""  # --quiet: logged, nothing shown
    rows = _jsonl(jl)
    shown = {g["generation"]: g for g in _show(out)}
    for g, side in ((1, "red"), (2, "blue")):
        search = [r for r in rows if r["generation"] == g and r["event"] == "search"]
        assert [r["evaluations"] for r in search] == BATCHES
        assert {(r["side"], r["budget"]) for r in search} == {(side, 120)}
        # the batches' increments add up to the generation's evaluations
        steps = [b - a for a, b in zip([0] + BATCHES, BATCHES, strict=False)]
        assert sum(steps) == shown[g]["evaluations"] == 120
        assert search[-1]["invalid"] == shown[g]["invalid"]
        assert search[-1]["elites"] == shown[g]["num_elites"]
        assert all(r["coverage"] == r["elites"] / 50 for r in search)
        duels = [r["duels"] for r in rows if r["generation"] == g and r["event"] == "tournament"]
        assert duels == DUEL_BATCHES
        (end,) = [r for r in rows if r["generation"] == g and r["event"] == "generation"]
        assert end["evaluations"] == shown[g]["evaluations"]
        assert end["elites"] == shown[g]["num_elites"] and end["invalid"] == shown[g]["invalid"]
        assert end["duels"] == end["duels_total"] == shown[g]["tournament_duels"] == 100
    assert [r["event"] for r in rows] == (["search"] * 8 + ["tournament"] * 7
                                          + ["generation"]) * 2
    elapsed = [r["elapsed"] for r in rows]
    assert elapsed == sorted(elapsed) and elapsed[0] >= 0
    # the CSV holds the same rows, an empty cell for a figure the row does not hold
    with cs.open(newline="") as f:
        table = list(csv.DictReader(f))
    assert table == [{k: "" if v is None else str(v) for k, v in r.items()} for r in rows]
    assert cs.read_text().splitlines()[0] == ("event,generation,side,evaluations,budget,"
                                              "elites,coverage,invalid,duels,duels_total,"
                                              "elapsed,time")


def _lines(result):
    """The progress lines, each one's seconds as N (a slow machine may take one)."""
    text = result.stderr
    assert "\x1b" not in text and "\r" not in text  # no escape codes, no redrawn lines
    return [re.sub(r", \d+ s$", ", N s", line) for line in text.splitlines()]


@pytest.mark.parametrize("every, expected", [
    # a phase of this run takes milliseconds: only each phase's end line
    (3600.0, ["generation 1 of 2 (red): 120/120 evaluations, 50 elites, 0 invalid, N s",
              "tournament of generation 1: 100/100 duels, N s",
              "generation 2 of 2 (blue): 120/120 evaluations, 50 elites, 0 invalid, N s",
              "tournament of generation 2: 100/100 duels, N s"]),
    (0.0, 2 * (len(BATCHES) + len(DUEL_BATCHES))),  # no rate limit: a line per batch
])
def test_run_on_a_non_terminal_prints_plain_rate_limited_lines(tmp_path, monkeypatch, every,
                                                                 expected):
    monkeypatch.setattr(progress, "LINE_EVERY", every)
    result = invoke("run", *SMALL, "--out", str(tmp_path / "run"))
    assert result.exit_code == 0
    lines = _lines(result)
    if isinstance(expected, int):
        assert len(lines) == expected
        assert lines[0] == ("generation 1 of 2 (red): 16/120 evaluations, 16 elites, 0 invalid, "
                            "N s")
    else:
        assert lines == expected


def test_line_reporter_prints_at_most_one_line_per_interval_and_each_phase_end():
    now = [0.0]
    out = io.StringIO()
    r = progress.LineReporter(10, every=10.0, stream=out, clock=lambda: now[0])
    r.start_search(3, "red", 100, 50, 0)
    for t, evaluations, elites, invalid in ((4, 20, 5, 0), (11, 40, 9, 1), (15, 60, 12, 1),
                                            (21.5, 80, 14, 2), (22, 100, 15, 2)):
        now[0] = t
        r.update_search(evaluations, elites, invalid)
    now[0] = 23
    r.start_tournament(3, 50, 0)
    for t, done in ((24, 25), (25, 50)):
        now[0] = t
        r.update_tournament(done)
    r.log("generation 3: a message")
    assert out.getvalue().splitlines() == [
        "generation 3 of 10 (red): 40/100 evaluations, 9 elites, 1 invalid, 11 s",
        "generation 3 of 10 (red): 80/100 evaluations, 14 elites, 2 invalid, 21 s",
        "generation 3 of 10 (red): 100/100 evaluations, 15 elites, 2 invalid, 22 s",
        "tournament of generation 3: 50/50 duels, 2 s",
        "generation 3: a message",
    ]


def test_the_display_is_chosen_by_whether_stderr_is_a_terminal(monkeypatch):
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setattr("sys.stderr", Terminal())
    assert type(progress.reporter(4)) is progress.RichReporter
    monkeypatch.setenv("TTY_COMPATIBLE", "0")  # Rich's way to say: not a terminal
    assert type(progress.reporter(4)) is progress.LineReporter
    monkeypatch.setattr("sys.stderr", io.StringIO())
    monkeypatch.delenv("TTY_COMPATIBLE")
    assert type(progress.reporter(None)) is progress.LineReporter
    assert type(progress.reporter(4, quiet=True)) is progress.Display


class _Interrupting(SerialExecutor):
    """Plays as the serial executor, then is interrupted (Ctrl-C) at its 17th batch: the
    second batch of generation 2's search (generation 1 takes 8 + 7 batches)."""

    calls = 0

    def map(self, matchups):
        type(self).calls += 1
        if type(self).calls == 17:
            raise KeyboardInterrupt
        return super().map(matchups)


class _InterruptingPlugin:
    @hookimpl
    def register_executors(register):
        register("interrupting", _Interrupting)


def test_a_resumed_run_appends_to_its_logs(tmp_path):
    out, jl, cs = tmp_path / "run", tmp_path / "p.jsonl", tmp_path / "p.csv"
    logs = ["--log", f"jsonl:{jl}", "--log", f"csv:{cs}"]
    _Interrupting.calls = 0
    plugins.register_plugin(_InterruptingPlugin, "interrupting-plugin")
    try:
        first = CliRunner().invoke(cli, ["run", *SMALL[:2], "--executor", "interrupting",
                                         *SMALL[4:], "--quiet", "--out", str(out), *logs])
    finally:
        plugins.unregister_plugin("interrupting-plugin")
    assert first.exit_code == 130, first.output
    before = _jsonl(jl)
    assert [(r["generation"], r["event"]) for r in before][-2:] == [(1, "generation"),
                                                                    (2, "search")]
    again = invoke("run", "--resume", str(out), "--executor", "serial", "--quiet", *logs)
    assert again.exit_code == 0, again.output
    rows = _jsonl(jl)
    assert rows[:len(before)] == before  # appended to, not rewritten
    # generation 2 started again from its start (no checkpoint after 16 evaluations)
    assert [r["evaluations"] for r in rows[len(before):] if r["event"] == "search"] == BATCHES
    ends = [r for r in rows if r["event"] == "generation"]
    shown = _show(out)
    assert [(r["generation"], r["evaluations"], r["duels"]) for r in ends] == [
        (g["generation"], g["evaluations"], g["tournament_duels"]) for g in shown[1:]]
    text = cs.read_text().splitlines()
    assert text.count(text[0]) == 1 and len(text) == 1 + len(rows)  # one header


def test_a_logger_that_fails_is_dropped_with_one_warning_and_the_run_goes_on(tmp_path):
    class Broken:
        def __init__(self, target):
            self.closed = False

        def write(self, row):
            raise OSError("disk on fire")

        def close(self):
            pass

    class P:
        @hookimpl
        def register_loggers(register):
            register("broken", Broken)

    plugins.register_plugin(P, "broken-plugin")
    try:
        result = invoke("run", *SMALL, "--quiet", "--out", str(tmp_path / "run"),
                        "--log", "broken:x", "--log", f"jsonl:{tmp_path / 'p.jsonl'}")
    finally:
        plugins.unregister_plugin("broken-plugin")
    assert result.exit_code == 0
    assert result.stderr.splitlines() == [
        "Warning: --log broken:x failed (OSError: disk on fire); the run goes on without it"]
    assert len(_jsonl(tmp_path / "p.jsonl")) == 32  # the other logger got every row


@pytest.mark.parametrize("log, message", [
    ("nope:p.csv", "unknown logger 'nope'; choose from: csv, jsonl"),
    ("csv", "--log csv needs a file: --log csv:PATH"),
    ("jsonl:", "--log jsonl needs a file: --log jsonl:PATH"),
    ("csv:missing/p.csv", "--log csv:missing/p.csv: the directory missing does not exist"),
    ("csv:.", "--log csv:. is a directory; give a file"),
    ("csv:notes.csv", "--log csv:notes.csv: notes.csv exists and is not a GAME progress log"),
])
def test_a_bad_log_is_one_line_exit_2_nothing_written(tmp_path, monkeypatch, log, message):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "notes.csv").write_text("a,b\n1,2\n")
    result = CliRunner().invoke(cli, ["run", *SMALL, "--out", "never", "--log", log])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"Error: {message}"), result.output
    assert not (tmp_path / "never").exists() and not (tmp_path / "p.csv").exists()
    assert (tmp_path / "notes.csv").read_text() == "a,b\n1,2\n"


def test_analyze_on_a_non_terminal_prints_its_tournament_as_a_line(tmp_path, monkeypatch):
    out = tmp_path / "run"
    invoke("run", *SMALL, "--quiet", "--out", str(out))
    monkeypatch.setattr(progress, "LINE_EVERY", 3600.0)
    result = invoke("analyze", str(out), "--json")
    assert result.exit_code == 0
    # Red's 10 tasks of generation 1 against Blue's 10 of generation 2
    assert _lines(result) == ["tournament: 100/100 duels, N s"]
