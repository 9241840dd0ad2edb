"""A run killed with SIGKILL at any moment resumes to exactly the uninterrupted result."""

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest
from game.testing import run_content as _content

GAME = [sys.executable, "-m", "game"]
ARGS = [
    "--plugin", "blotto", "--seed", "11", "--executor", "serial", "--quiet",
    "--set", "n_gen=3", "--set", "budget=1500", "--set", "batch_size=16",
    "--set", "checkpoint_every=100", "--set", "domain.work_ms=0.6",
]


def _env():
    return {**os.environ, "GAME_LOAD_PLUGINS": "game-blotto"}


def _progress(directory: Path) -> tuple[int, int, int]:
    """(generations started, evaluations checkpointed in the last one, tournament duels)."""
    path = directory / "run.sqlite"
    if not path.exists():
        return (0, 0, 0)
    try:
        conn = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=5)
        try:
            gens = conn.execute("SELECT COUNT(*) FROM generations").fetchone()[0]
            ckpt = conn.execute("SELECT MAX(evaluations) FROM checkpoints").fetchone()[0] or 0
            duels = conn.execute("SELECT COUNT(*) FROM tournament").fetchone()[0]
        finally:
            conn.close()
    except sqlite3.OperationalError:  # tables not created yet
        return (0, 0, 0)
    return (gens, ckpt, duels)


def _run_until(directory: Path, done, timeout: float = 120.0) -> None:
    proc = subprocess.Popen([*GAME, "run", *ARGS, "--out", str(directory)], env=_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + timeout
    try:
        while not done(_progress(directory)):
            assert proc.poll() is None, f"run ended before it was killed: {proc.stderr.read()}"
            assert time.monotonic() < deadline, "run made no progress"
            time.sleep(0.02)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()


@pytest.mark.slow
def test_sigkilled_run_resumes_to_the_uninterrupted_result(tmp_path):
    reference = tmp_path / "reference"
    subprocess.run([*GAME, "run", *ARGS, "--out", str(reference)], env=_env(), check=True,
                   capture_output=True)

    killed = tmp_path / "killed"
    # kill inside generation 2's search, after some checkpoints (generation 1 and 0 done)
    _run_until(killed, lambda p: p[0] >= 3 and p[1] >= 300)
    resume = [*GAME, "run", "--resume", str(killed), "--executor", "serial", "--quiet"]
    # resume, then kill again somewhere in a later tournament or search
    proc = subprocess.Popen(resume, env=_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    time.sleep(1.0)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    result = subprocess.run(resume, env=_env(), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert "run complete" in result.stdout

    assert _content(killed) == _content(reference)
    shown = [json.loads(subprocess.run([*GAME, "show", str(d), "--json"], env=_env(),
                                       check=True, capture_output=True, text=True).stdout)
             for d in (reference, killed)]
    for s in shown:
        s.pop("timings")
        s["config"].pop("created", None)
    assert shown[0] == shown[1]
    assert shown[1]["status"] == "done"


@pytest.mark.slow
def test_resume_of_a_complete_run_changes_nothing(tmp_path):
    out = tmp_path / "run"
    args = [a.replace("n_gen=3", "n_gen=1").replace("budget=1500", "budget=200") for a in ARGS]
    subprocess.run([*GAME, "run", *args, "--out", str(out)], env=_env(), check=True,
                   capture_output=True)
    before = _content(out)
    result = subprocess.run([*GAME, "run", "--resume", str(out), "--quiet"], env=_env(),
                            capture_output=True, text=True)
    assert result.returncode == 0
    assert "already complete" in result.stdout
    assert _content(out) == before


@pytest.mark.slow
def test_repeated_kills_at_random_moments_still_give_the_uninterrupted_result(tmp_path):
    import random

    reference = tmp_path / "reference"
    subprocess.run([*GAME, "run", *ARGS, "--out", str(reference)], env=_env(), check=True,
                   capture_output=True)
    killed = tmp_path / "killed"
    rng = random.Random(3)
    first = [*GAME, "run", *ARGS, "--out", str(killed)]
    resume = [*GAME, "run", "--resume", str(killed), "--executor", "serial", "--quiet"]
    kills = 0
    finished = False
    for attempt in range(7):  # six runs killed at random moments (unless one finishes), then
        last = attempt == 6   # one left to finish
        proc = subprocess.Popen(first if attempt == 0 else resume, env=_env(),
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            out, err = proc.communicate(timeout=300 if last else rng.uniform(0.8, 2.5))
        except subprocess.TimeoutExpired:
            proc.send_signal(signal.SIGKILL)
            proc.communicate()
            kills += 1
            continue
        assert proc.returncode == 0, err
        finished = "run complete" in out or "already complete" in out
        if finished:
            break
    assert finished, "the run never completed"
    assert kills >= 2
    assert _content(killed) == _content(reference)


@pytest.mark.slow
def test_a_sigkilled_each_once_baseline_resumes_to_the_uninterrupted_result(tmp_path):
    # MTMB-ME (sides = each-once): killed inside Blue's search (generation 3, after the Red
    # opponents of generation 2 were made), resumed, killed again, resumed to the end
    args = [*ARGS, "--preset", "mtmb-me"]
    reference = tmp_path / "reference"
    subprocess.run([*GAME, "run", *args, "--out", str(reference)], env=_env(), check=True,
                   capture_output=True)
    killed = tmp_path / "killed"
    proc = subprocess.Popen([*GAME, "run", *args, "--out", str(killed)], env=_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 120
    try:
        while not (lambda p: p[0] >= 4 and p[1] >= 300)(_progress(killed)):
            assert proc.poll() is None, f"run ended before it was killed: {proc.stderr.read()}"
            assert time.monotonic() < deadline, "run made no progress"
            time.sleep(0.02)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    resume = [*GAME, "run", "--resume", str(killed), "--executor", "serial", "--quiet"]
    proc = subprocess.Popen(resume, env=_env(), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    time.sleep(0.8)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    result = subprocess.run(resume, env=_env(), capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert _content(killed) == _content(reference)
    conn = sqlite3.connect(killed / "run.sqlite")
    try:
        rows = conn.execute("SELECT side, evaluations FROM generations ORDER BY generation"
                            ).fetchall()
    finally:
        conn.close()
    # n_gen x budget = 3 x 1500: 2250 evaluations per side
    assert rows == [("blue", 0), ("red", 2250), ("red", 0), ("blue", 2250)]
