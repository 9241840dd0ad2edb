"""The dask executor on a real LocalCluster (worker processes, loopback only): same results as
serial, a worker killed mid-batch costs only a resubmission, a lost scheduler ends the run
with one line and --resume finishes it."""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

distributed = pytest.importorskip("distributed")

from game.coevolution import Game  # noqa: E402
from game.config import resolve  # noqa: E402
from game.dask_executor import QUIET_SCHEDULER  # noqa: E402
from game.store import RunStore  # noqa: E402
from game.testing import run_content as content  # noqa: E402

SETTINGS = {"n_gen": 2, "budget": 120, "batch_size": 16, "seed": 5, "checkpoint_every": 32}


def play(tmp_path, name, executor, settings=SETTINGS, **options):
    config = resolve("blotto", overrides=settings)
    store = RunStore.create(tmp_path / name, {"config": config.to_dict()})
    workers = options.pop("workers", None)
    Game(config, store, executor=executor, workers=workers, executor_options=options).run()
    return content(store)


@pytest.fixture
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None,
                                  scheduler_kwargs=QUIET_SCHEDULER,
                                  silence_logs=40) as c:
        yield c


@pytest.mark.slow
def test_dask_gives_the_serial_result_on_its_own_local_cluster(tmp_path):
    assert play(tmp_path, "dask", "dask", workers=2) == play(tmp_path, "serial", "serial")


@pytest.mark.slow
def test_a_worker_killed_mid_batch_costs_only_a_resubmission(tmp_path, cluster):
    settings = {**SETTINGS, "domain": {"work_ms": 15.0}}  # batches long enough to hit
    reference = play(tmp_path, "serial", "serial", settings)
    killed = []

    def kill_a_busy_worker():
        with distributed.Client(cluster.scheduler_address, timeout=10) as client:
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:
                busy = [w for w, tasks in client.processing().items() if tasks]
                if busy:
                    pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                    return
                time.sleep(0.01)

    thread = threading.Thread(target=kill_a_busy_worker)
    thread.start()
    result = play(tmp_path, "dask", "dask", settings, scheduler=cluster.scheduler_address)
    thread.join()
    assert killed, "no worker was killed"
    assert result == reference


def _start_cluster(directory: Path) -> tuple[list[subprocess.Popen], Path]:
    """A scheduler and two workers started with Dask's own commands, as the README shows."""
    sched = directory / "scheduler.json"
    dask = str(Path(sys.executable).with_name("dask"))
    procs = [subprocess.Popen([dask, "scheduler", "--scheduler-file", str(sched), "--host",
                               "127.0.0.1", "--port", "0", "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    deadline = time.monotonic() + 60
    while not sched.exists():
        assert time.monotonic() < deadline, "the scheduler did not start"
        time.sleep(0.1)
    procs.append(subprocess.Popen([dask, "worker", "--scheduler-file", str(sched), "--host",
                                   "127.0.0.1", "--nworkers", "2", "--nthreads", "1",
                                   "--no-dashboard"],
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    return procs, sched


def _stop(procs):
    for p in procs:
        if p.poll() is None:
            p.kill()
        p.wait()


@pytest.mark.slow
def test_a_lost_scheduler_ends_the_run_in_one_line_and_resume_finishes_it(tmp_path):
    env = {**os.environ, "GAME_LOAD_PLUGINS": "game-blotto"}
    args = ["--plugin", "blotto", "--seed", "5", "--quiet", "--set", "n_gen=2",
            "--set", "budget=400", "--set", "batch_size=16", "--set", "checkpoint_every=32",
            "--set", "domain.work_ms=4.0"]
    game = [sys.executable, "-m", "game", "run"]
    subprocess.run([*game, *args, "--executor", "serial", "--out", str(tmp_path / "serial")],
                   env=env, check=True, capture_output=True)

    first = tmp_path / "first"
    first.mkdir()
    procs, sched = _start_cluster(first)
    out = tmp_path / "run"
    try:
        run = subprocess.Popen([*game, *args, "--executor", "dask", "--scheduler", str(sched),
                                "--out", str(out)], env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + 120
        while True:  # wait for a checkpoint inside generation 1, then kill the scheduler
            assert run.poll() is None, run.communicate()
            assert time.monotonic() < deadline, "the run made no progress"
            if (out / "run.sqlite").exists():
                with _open(out) as store:
                    ckpt = store.load_checkpoint(1)
                if ckpt and ckpt["evaluations"] >= 64:
                    break
            time.sleep(0.05)
        procs[0].send_signal(signal.SIGKILL)
        _, err = run.communicate(timeout=120)
    finally:
        _stop(procs)
    assert run.returncode == 1
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: the Dask scheduler at "), err
    assert "went away" in lines[0] and f"game run --resume {out}" in lines[0]

    second = tmp_path / "second"
    second.mkdir()
    procs, sched = _start_cluster(second)
    try:
        done = subprocess.run([*game, "--resume", str(out), "--executor", "dask", "--scheduler",
                               str(sched), "--quiet"], env=env, capture_output=True, text=True,
                              timeout=300)
    finally:
        _stop(procs)
    assert done.returncode == 0, done.stderr
    shown = [json.loads(subprocess.run([sys.executable, "-m", "game", "show", str(d), "--json"],
                                       env=env, check=True, capture_output=True,
                                       text=True).stdout)
             for d in (tmp_path / "serial", out)]
    for s in shown:
        s.pop("timings")
    assert shown[0] == shown[1]


class _open:
    def __init__(self, path):
        self.store = RunStore.open(path, mode="read")  # the run is writing it

    def __enter__(self):
        return self.store

    def __exit__(self, *exc):
        self.store.close()


# -- --scheduler is checked before anything is written, and never hangs ----------------------

def _run_cli(tmp_path, *args, timeout=60):
    """`game run --executor dask ARGS` in a subprocess: (exit status, stderr lines, out dir)."""
    out = tmp_path / "never"
    env = {**os.environ, "GAME_LOAD_PLUGINS": "game-blotto"}
    done = subprocess.run([sys.executable, "-m", "game", "run", "--plugin", "blotto", "--quiet",
                           "--executor", "dask", "--out", str(out), *args], env=env,
                          capture_output=True, text=True, timeout=timeout)
    return done.returncode, done.stderr.strip().splitlines(), out


def _free_port():
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
@pytest.mark.parametrize("scheduler, content, message", [
    ("missing.json", None, "--scheduler '{path}': no such scheduler file"),
    ("sched.json", '{"id": "Scheduler-1"}',
     "--scheduler '{path}' is not a Dask scheduler file (no \"address\" in it)"),
    ("sched.json", "not json", "--scheduler '{path}' is not a Dask scheduler file (not JSON)"),
    ("sched.json", '{"address": "http://127.0.0.1:8787"}',
     "the scheduler file '{path}' holds 'http://127.0.0.1:8787' is not a Dask scheduler "
     "address: unknown scheme 'http'"),
    ("http://127.0.0.1:8787", None,
     "--scheduler 'http://127.0.0.1:8787' is not a Dask scheduler address: unknown scheme "
     "'http'; choose from: inproc, tcp, tls"),
])
def test_a_bad_scheduler_is_one_line_at_once_and_nothing_written(tmp_path, scheduler, content,
                                                                 message):
    path = scheduler if "://" in scheduler else str(tmp_path / scheduler)
    if content is not None:
        Path(path).write_text(content)
    start = time.monotonic()
    status, lines, out = _run_cli(tmp_path, "--scheduler", path)
    assert time.monotonic() - start < 30
    assert status == 2 and len(lines) == 1, lines
    assert lines[0].startswith("Error: " + message.format(path=path)), lines[0]
    assert not out.exists()


@pytest.mark.slow
def test_a_scheduler_that_does_not_answer_times_out_in_one_line(tmp_path):
    address = f"tcp://127.0.0.1:{_free_port()}"
    status, lines, out = _run_cli(tmp_path, "--scheduler", address, "--scheduler-timeout", "1")
    assert status == 2 and len(lines) == 1, lines
    assert lines[0].startswith(f"Error: cannot reach the Dask scheduler at {address} within "
                               "1 s"), lines[0]
    assert "--scheduler-timeout" in lines[0]
    assert not out.exists()


@pytest.mark.slow
def test_a_scheduler_without_workers_times_out_in_one_line(tmp_path):
    sched = tmp_path / "scheduler.json"
    dask = str(Path(sys.executable).with_name("dask"))
    proc = subprocess.Popen([dask, "scheduler", "--scheduler-file", str(sched), "--host",
                             "127.0.0.1", "--port", "0", "--no-dashboard"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 60
        while not sched.exists():
            assert time.monotonic() < deadline, "the scheduler did not start"
            time.sleep(0.1)
        status, lines, out = _run_cli(tmp_path, "--scheduler", str(sched),
                                      "--scheduler-timeout", "1")
    finally:
        _stop([proc])
    assert status == 2 and len(lines) == 1, lines
    assert lines[0].startswith("Error: the Dask scheduler at tcp://127.0.0.1:"), lines[0]
    assert "has no worker after 1 s" in lines[0]
    assert not out.exists()


@pytest.mark.slow
def test_a_local_cluster_has_a_worker_per_core_this_process_may_use(monkeypatch):
    from game.dask_executor import DaskExecutor
    from game.executors import EvaluationJob
    from game_blotto import Duel

    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0}, raising=False)
    monkeypatch.setattr(os, "cpu_count", lambda: 64)
    with DaskExecutor(EvaluationJob(Duel())) as ex:
        assert ex.workers == 1


class _KillsItsWorker(__import__("game_blotto").Duel):
    def evaluate(self, matchups):
        os.kill(os.getpid(), signal.SIGKILL)


@pytest.mark.slow
def test_a_batch_that_kills_every_worker_is_one_line_naming_the_plugin():
    import numpy as np
    from game.dask_executor import DaskExecutor
    from game.executors import EvaluationJob, ExecutorLost
    from game.model import Matchup

    with DaskExecutor(EvaluationJob(_KillsItsWorker()), workers=2) as ex, \
            pytest.raises(ExecutorLost) as info:
        ex.map([Matchup(np.full(5, 0.2), np.full(5, 0.2), 0)])
    assert str(info.value).startswith("a batch of evaluator _KillsItsWorker killed every Dask "
                                      "worker that ran it")


@pytest.mark.slow
def test_a_close_that_races_a_restarting_worker_still_stops_the_scheduler(monkeypatch):
    """Dask's close of a LocalCluster whose nanny is restarting a killed worker fails with
    "can only join a started process" and leaves the scheduler up (it held port 8787 for the
    rest of a test session); the executor closes it again."""
    import distributed.nanny
    from distributed.core import Status
    from game.dask_executor import DaskExecutor
    from game.executors import EvaluationJob
    from game_blotto import Duel

    kill, calls = distributed.nanny.Nanny.kill, []

    async def races(self, *args, **kwargs):
        calls.append(self)
        if len(calls) == 1:
            raise AssertionError("can only join a started process")
        return await kill(self, *args, **kwargs)

    monkeypatch.setattr(distributed.nanny.Nanny, "kill", races)
    executor = DaskExecutor(EvaluationJob(Duel()), workers=2)
    cluster, scheduler = executor._cluster, executor._cluster.scheduler
    start = time.monotonic()
    executor.close()
    assert calls, "the race was not staged"
    assert cluster.status == Status.closed and scheduler.status == Status.closed
    assert time.monotonic() - start < 8
