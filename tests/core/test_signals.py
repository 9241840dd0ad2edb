"""Signals and processes as a batch scheduler meets them: SIGTERM stops a run like Ctrl-C (exit
143, the resume command), and no worker or resource_tracker process outlives `game run`,
whatever signal ended it (SIGKILL of the main process included). Pools use the cores the run
may use (`taskset`)."""

import os
import shutil
import signal
import subprocess
import sys
import time

import pytest
from game.store import RunStore

psutil = pytest.importorskip("psutil")

pytestmark = pytest.mark.slow

ENV = {**os.environ, "GAME_LOAD_PLUGINS": "game-blotto"}
RUN = [sys.executable, "-m", "game", "run", "--plugin", "blotto", "--quiet", "--seed", "1",
       "--set", "batch_size=16"]
LONG = ["--workers", "2", "--set", "n_gen=2", "--set", "budget=1000000",
        "--set", "domain.work_ms=2.0"]


def start_mid_run(out, executor="process"):
    """`game run` in its own session, returned once both workers are playing duels."""
    proc = subprocess.Popen([*RUN, "--executor", executor, *LONG, "--out", str(out)], env=ENV,
                            stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    main = psutil.Process(proc.pid)
    deadline = time.monotonic() + 60  # a Dask cluster starts slowly on a loaded machine
    try:
        while True:
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "the workers did not start"
            children = main.children(recursive=True)
            busy = [c for c in children if _cpu(c) > 0.05]
            started = (out / "run.sqlite").exists()
            if started and len(children) >= 3 and len(busy) >= 2:  # 2 workers, tracker
                return proc, children
            time.sleep(0.2)
    except BaseException:
        # never leave the endless run behind (it would hold the Dask dashboard's port and
        # fail the next Dask test)
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
        raise


def _cpu(process):
    try:
        times = process.cpu_times()
    except psutil.Error:
        return 0.0
    return times.user + times.system


def left_over(processes, timeout):
    """The processes still alive (not zombies) after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while True:
        alive = []
        for p in processes:
            try:
                if p.is_running() and p.status() != psutil.STATUS_ZOMBIE:
                    alive.append(p)
            except psutil.NoSuchProcess:
                pass
        if not alive or time.monotonic() > deadline:
            return alive
        time.sleep(0.1)


@pytest.mark.parametrize("sig, group, status, executor", [
    (signal.SIGTERM, False, 143, "process"),  # kill PID
    (signal.SIGTERM, True, 143, "process"),   # a batch scheduler signals the job's processes
    (signal.SIGINT, True, 130, "process"),    # Ctrl-C reaches the foreground process group
    (signal.SIGTERM, True, 143, "dask"),      # a LocalCluster's workers
])
def test_a_signal_stops_the_run_with_the_resume_hint_and_no_process_left(tmp_path, sig, group,
                                                                          status, executor):
    if executor == "dask":
        pytest.importorskip("distributed")
    out = tmp_path / "run"
    proc, children = start_mid_run(out, executor)
    if group:
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == status, err
    assert err.strip() == f"interrupted; continue with: game run --resume {out} --executor " \
                          f"{executor}", err
    assert not left_over(children, 5)


def test_no_worker_outlives_a_main_process_killed_with_sigkill(tmp_path):
    proc, children = start_mid_run(tmp_path / "run")
    proc.kill()
    proc.communicate(timeout=30)
    assert not left_over(children, 5), "workers outlived the main process"


@pytest.mark.skipif(shutil.which("taskset") is None or not hasattr(os, "sched_getaffinity"),
                    reason="needs taskset")
def test_a_run_pinned_to_one_core_gets_one_worker(tmp_path):
    out = tmp_path / "run"
    subprocess.run(["taskset", "-c", "0", *RUN, "--executor", "process", "--set", "n_gen=1",
                    "--set", "budget=16", "--out", str(out)], env=ENV, check=True,
                   capture_output=True, timeout=60)
    store = RunStore.open(out)
    try:
        assert store.meta("executor")["workers"] == 1
    finally:
        store.close()
