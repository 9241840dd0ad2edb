"""Options that used to give wrong answers or unbounded work (issue #15, items 9 and 10): each
bad value is one ``Error:`` line and exit status 2, before anything is played or allocated;
and every ``--json`` output is strict JSON (no ``NaN`` / ``Infinity``)."""

import json
import shutil
import sqlite3
from pathlib import Path

import pytest
from click.testing import CliRunner
from game import plugins
from game.analysis.replay import ReplayError
from game.analysis.report_cli import MAX_FRAME_SIDE, check_scale
from game.cli import cli
from game.testing import make_run


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    root = tmp_path_factory.mktemp("options")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-blotto")
        plugins.reset()
        make_run(root / "run", "blotto", n_gen=2, budget=60, batch_size=12).close()
        plugins.reset()
    return root / "run"


def one_error(result, fragment):
    assert result.exit_code == 2, result.output
    errors = [line for line in result.output.splitlines() if line.startswith("Error:")]
    assert len(errors) == 1 and fragment in errors[0], result.output
    assert "Traceback" not in result.output


BAD = [
    # analyze
    (["analyze", "RUN", "--robustness-seed", "-1"], "--robustness-seed"),
    (["analyze", "RUN", "--robustness-seed", str(2**64)], "--robustness-seed"),
    (["analyze", "RUN", "--bins", "0"], "--bins"),
    (["analyze", "RUN", "--bins", "-5"], "--bins"),
    (["analyze", "RUN", "--bins", "100000000"], "--bins"),
    (["analyze", "RUN", "--bin-size", "0"], "--bin-size"),
    (["analyze", "RUN", "--bin-size", "-0.1"], "--bin-size"),
    (["analyze", "RUN", "--bin-size", "1.5"], "--bin-size"),
    (["analyze", "RUN", "--bin-size", "nan"], "--bin-size"),
    (["analyze", "RUN", "--bin-size", "inf"], "--bin-size"),
    (["analyze", "RUN", "--bin-size", "1e-300"], "--bin-size"),
    # compare
    (["compare", "RUN", "RUN", "--top", "0"], "--top"),
    (["compare", "RUN", "RUN", "--top", "-2"], "--top"),
    (["compare", "RUN", "RUN", "--bins", "0"], "--bins"),
    (["compare", "RUN", "RUN", "--bin-size", "nan"], "--bin-size"),
    # lineage
    (["lineage", "RUN", str(2**70)], "SOLUTION_ID"),
    # replay
    (["replay", "RUN", "--red", "1", "--blue", "2", "--out", "x.gif", "--fps", "inf"], "--fps"),
    (["replay", "RUN", "--red", "1", "--blue", "2", "--out", "x.gif", "--fps", "nan"], "--fps"),
    (["replay", "RUN", "--red", "1", "--blue", "2", "--out", "x.gif", "--fps", "0"], "--fps"),
    (["replay", "RUN", "--red", "1", "--blue", "2", "--out", "x.gif", "--fps", "-3"], "--fps"),
    (["replay", "RUN", "--red", "1", "--blue", "2", "--out", "x.gif", "--scale",
      str(MAX_FRAME_SIDE + 1)], "--scale"),
    (["replay", "RUN", "--red", str(2**70), "--blue", "2", "--out", "x.gif"], "--red"),
    # report
    (["report", "RUN", "--videos", "1000000"], "--videos"),
    # an executor no plugin registered, though the duels are all stored already
    (["analyze", "RUN", "--executor", "nope"], "unknown executor 'nope'"),
    (["report", "RUN", "--executor", "nope"], "unknown executor 'nope'"),
    # one run twice: its picks would count twice under one name
    (["compare", "RUN", "RUN"], "is given twice"),
    (["report", "RUN", "--compare", "RUN"], "is given twice"),
    # a video file name it cannot write: said before the duel is replayed
    (["replay", "RUN", "--red", "1", "--blue", "2", "--out", "x.txt"], "unknown video extension"),
]


@pytest.mark.parametrize("args, fragment", BAD, ids=[" ".join(a[2:]) for a, _ in BAD])
def test_a_bad_option_value_is_one_error_line(run, args, fragment):
    args = [str(run) if a == "RUN" else a for a in args]
    one_error(CliRunner().invoke(cli, args), fragment)


@pytest.mark.parametrize("generations, fragment", [
    ("1-1000000000", "generation 3 is out of range: the run has generations 0 to 2"),
    ("2-1000000000000000000000", "generation 3 is out of range"),
    ("5-2", "generation 5 is out of range"),
    ("2-1", "is an empty range"),
])
def test_generations_the_run_does_not_have_are_refused_before_allocating(run, generations,
                                                                         fragment):
    result = CliRunner().invoke(cli, ["analyze", str(run), "--quiet", "--generations",
                                      generations])
    one_error(result, fragment)


def test_the_runs_own_duel_seed_is_refused_as_a_robustness_seed(run):
    from game.config import resolve
    from game.store import RunStore

    store = RunStore.open(run, mode="read")
    seed = resolve(None, file=store.meta("config")).duel_seed
    store.close()
    result = CliRunner().invoke(cli, ["analyze", str(run), "--quiet", "--robustness-seed",
                                      str(seed)])
    one_error(result, f"robustness seed {seed} is the run's own duel seed")


def test_a_scale_beyond_the_frame_bound_is_refused_before_enlarging():
    check_scale((10, 64, 64, 3), 64)  # 4096 a side: allowed
    with pytest.raises(ReplayError, match="at most 4096 a side: use --scale 64 or less"):
        check_scale((10, 64, 64, 3), 65)
    with pytest.raises(ReplayError, match="GiB"):
        check_scale((1000, 64, 64, 3), 32)


def strict(text):
    def refuse(constant):
        raise ValueError(f"not strict JSON: {constant}")

    return json.loads(text, parse_constant=refuse)


def test_json_output_is_strict_even_with_non_finite_numbers(run, tmp_path):
    crafted = tmp_path / "run"
    shutil.copytree(run, crafted)
    conn = sqlite3.connect(crafted / "run.sqlite")
    with conn:  # a domain whose size is infinite, a summary and a genome holding NaN
        conn.execute("UPDATE solutions SET size = 9e999")
        conn.execute("UPDATE generations SET summary = ? WHERE generation = 1",
                     ('{"best_fitness": NaN, "mean_fitness": Infinity}',))
        task = conn.execute("SELECT MAX(id) FROM solutions").fetchone()[0]
        conn.execute("UPDATE solutions SET genome = '[NaN, 1.0, Infinity]' WHERE id = ?",
                     (task,))
    conn.close()
    analysed = CliRunner().invoke(cli, ["analyze", str(crafted), "--json", "--quiet"])
    assert analysed.exit_code == 0, analysed.output
    data = strict(analysed.stdout)
    assert data["size"]["red"]["1"] is None  # infinite: null
    shown = CliRunner().invoke(cli, ["show", str(crafted), "--json"])
    assert shown.exit_code == 0, shown.output
    generation_1 = strict(shown.stdout)["generations"][1]
    assert generation_1["best_fitness"] is None and generation_1["mean_fitness"] is None
    line = CliRunner().invoke(cli, ["lineage", str(crafted), str(task), "--json"])
    assert line.exit_code == 0, line.output
    assert strict(line.stdout)[0]["genome"] == [None, 1.0, None]


# -- replay --out where nothing can be written: one line, before the duel is replayed -------

@pytest.mark.parametrize("out", ["/sys/hostile.gif", "/proc/self/hostile.gif",
                                 "/proc/hostile/out.gif"])
def test_a_replay_out_that_cannot_be_written_is_one_line_before_the_duel(run, out, monkeypatch):
    from game.analysis import replay

    def never(*args, **kwargs):
        raise AssertionError("the duel was replayed before the output was checked")

    monkeypatch.setattr(replay.Replayer, "from_store", never)
    result = CliRunner().invoke(cli, ["replay", str(run), "--red", "1", "--blue", "2",
                                      "--out", out])
    one_error(result, f"cannot write {out}")


def test_a_replay_into_a_read_only_folder_is_one_line_before_the_duel(run, tmp_path,
                                                                       monkeypatch):
    import tempfile

    from game.analysis import replay

    ro = tmp_path / "ro"
    ro.mkdir()
    made = []

    def read_only(*args, dir=None, **kwargs):  # what a user without root meets in a 0555 folder
        if dir is not None and Path(dir).resolve() == ro.resolve():
            raise PermissionError(13, "Permission denied")
        made.append(dir)
        return real(*args, dir=dir, **kwargs)

    real = tempfile.mkstemp
    monkeypatch.setattr(tempfile, "mkstemp", read_only)
    monkeypatch.setattr(replay.Replayer, "from_store", lambda *a: pytest.fail("replayed"))
    out = ro / "out.gif"
    result = CliRunner().invoke(cli, ["replay", str(run), "--red", "1", "--blue", "2",
                                      "--out", str(out)])
    one_error(result, f"cannot write {out}: directory {ro} is not writable")
    assert list(ro.iterdir()) == []


def test_write_video_turns_a_failed_write_into_a_replay_error(tmp_path, monkeypatch):
    import numpy as np
    from game.analysis import replay

    frames = np.zeros((2, 4, 4, 3), np.uint8)
    monkeypatch.setattr(replay, "check_writable", lambda path: None)  # the folder went away
    with pytest.raises(ReplayError, match="cannot write /sys/hostile.gif"):
        replay.write_video(frames, "/sys/hostile.gif")
    assert replay.write_video(frames, tmp_path / "ok.gif").stat().st_size > 0


def test_a_replay_out_in_sys_gives_one_line_and_no_traceback_at_exit(run, tmp_path):
    import os
    import subprocess
    import sys

    conn = sqlite3.connect(run / "run.sqlite")
    red, blue = (conn.execute("SELECT id FROM solutions WHERE side = ? LIMIT 1", (s,)
                              ).fetchone()[0] for s in ("red", "blue"))
    conn.close()
    env = {**os.environ, "GAME_LOAD_PLUGINS": "game-blotto"}
    p = subprocess.run([sys.executable, "-m", "game", "replay", str(run), "--red", str(red),
                        "--blue", str(blue), "--out", "/sys/hostile.gif"],
                       capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    assert p.returncode == 2, p.stderr
    assert p.stderr.strip().splitlines() == [
        "Error: cannot write /sys/hostile.gif: directory /sys is not writable (Permission "
        "denied)"], p.stderr
