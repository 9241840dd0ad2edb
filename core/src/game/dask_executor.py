"""The ``dask`` executor: evaluation spread over a Dask cluster (extra ``game-core[dask]``).

``--executor dask`` alone starts a ``LocalCluster`` of one single-threaded worker process per
core (or ``--workers N``); ``--scheduler tcp://HOST:PORT`` (or the path of a scheduler file)
connects to a running cluster, started with Dask's own commands::

    dask scheduler --scheduler-file sched.json
    dask worker --scheduler-file sched.json --nworkers 8 --nthreads 1   # on every machine
    game run --plugin blotto --executor dask --scheduler sched.json

Every worker needs the same Python environment (game-core and the domain's plugins).

How work travels: the evaluation job (the domain's evaluator and renderer) is installed on
each worker once, by a worker plugin, when the worker joins (a restarted or new worker gets
it too); the tasks carry only their matchups. A batch is cut into ``2 x workers`` contiguous
chunks, one Dask task each (per-duel tasks were 2x slower), and gathered in order, so the
results are those of ``serial`` and ``process``.

Two stages, for simulation workers and embedding (GPU) workers: with the descriptor on the
workers and ``describe_resources`` set (``--set describe_resources=GPU``), each chunk is two
tasks: the first plays and renders it on a worker that does not declare the resource (any
worker, when every one does or none of those is left), the second describes it on a worker
started with ``dask worker --resources GPU=1``, which alone loads the model. The frames go
from the one worker to the other, never through the main process; the chunks are those of a
one-stage run, so the results are the same. A resource that no worker declares is one
``Error:`` line after ``timeout`` seconds, before anything is written (a ``LocalCluster``'s
workers declare none: refused at once); a run whose last worker with the resource leaves ends
with one line (:class:`game.errors.ExecutorLost`) once none has come back for ``timeout``
seconds.

Failures: a worker that dies mid-task costs only its tasks, which the scheduler runs again on
another worker (Dask's own retry of tasks whose worker died); evaluation is deterministic, so
the results do not change. A task that kills every worker it runs on (Dask's
``KilledWorker``), or a scheduler that goes away, ends the run with one line
(:class:`game.errors.ExecutorLost`); the run store keeps everything up to the last
checkpoint, and ``game run --resume DIR --executor dask --scheduler ...`` continues it.

``--scheduler`` is checked before anything is written: an address must have a scheme Dask
speaks (``tcp://``, ``tls://``, ...; ``HOST:PORT`` means ``tcp://``), a file must exist and
be a scheduler file (JSON with an ``address``); a scheduler that does not answer, or has no
worker, within ``timeout`` seconds (``--scheduler-timeout``, 30 by default) is one
``Error:`` line too.
"""

from __future__ import annotations

import contextlib
import json
import logging
import re
import signal
import threading
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import CancelledError
from pathlib import Path
from typing import Any

from .errors import ConfigError, EvaluatorError, ExecutorLost, GameError
from .executors import EvaluationJob, _quote, available_cpus, limit_threads, split
from .model import Matchup, Outcome

PLUGIN_NAME = "game-evaluation-job"
#: a scheduler without a dashboard whose HTTP server (it always starts one) takes a free
#: loopback port: by default it takes 8787, and a second run at once warned on stderr
QUIET_SCHEDULER = {"dashboard": False, "dashboard_address": "127.0.0.1:0"}

try:  # the worker plugin's base; the module must import without Dask for a clear error
    from distributed import WorkerPlugin as _PluginBase
except ImportError:  # pragma: no cover - exercised only without the extra
    _PluginBase = object  # type: ignore[assignment,misc]

_job: EvaluationJob | None = None


def _install(job: EvaluationJob) -> None:
    global _job
    limit_threads()
    _job = job


def _installed() -> EvaluationJob:
    if _job is None:
        raise RuntimeError("this Dask worker has no GAME evaluation job installed")
    return _job


def _run_chunk(matchups: Sequence[Matchup]) -> list[Outcome]:
    return _installed()(matchups)


def _simulate_chunk(matchups: Sequence[Matchup]) -> list[Outcome]:
    """The first stage of a two-stage batch: play and render (frames kept, for the second)."""
    return _installed().simulate(matchups)


def _describe_chunk(outcomes: Sequence[Outcome]) -> list[Outcome]:
    """The second stage, on a worker with the resource: behaviours instead of frames."""
    return _installed().describe(outcomes)


@contextlib.contextmanager
def _signals_deferred() -> Iterator[None]:
    """SIGINT and SIGTERM received meanwhile are raised again when the block ends.

    Dask cannot close a LocalCluster interrupted while it starts (its exit handler then
    fails on a worker still starting, with a traceback); deferred, the interruption comes
    once the cluster exists, and the executor closes it. SIGINT is held back by the signal
    mask, SIGTERM by a handler that notes it (the mask would reach the worker processes,
    and Dask stops them with SIGTERM).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received: list[int] = []
    before = signal.signal(signal.SIGTERM, lambda signum, frame: received.append(signum))
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL if before is None else before)
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)  # a Ctrl-C meanwhile arrives now
        if received:
            signal.raise_signal(signal.SIGTERM)


def _import_distributed():
    try:
        import distributed
    except ImportError:
        raise ConfigError(
            "the dask executor needs Dask: pip install 'game-core[dask]'"
        ) from None
    return distributed


def _schemes() -> list[str]:
    """The address schemes this Dask speaks (tcp, tls, inproc, ws, wss, ucx, ...)."""
    from distributed.comm.registry import backends

    return sorted(backends)


def _check_address(address: str, where: str) -> str:
    """``address`` when Dask can connect to it, else a one-line :class:`ConfigError`."""
    scheme = address.split("://", 1)[0] if "://" in address else None
    if scheme is not None and scheme not in _schemes():
        hint = (" (that is a web address: give the scheduler's own port, tcp://HOST:8786, not "
                "its dashboard)" if scheme in ("http", "https") else "")
        raise ConfigError(
            f"{where} {address!r} is not a Dask scheduler address: unknown scheme {scheme!r}; "
            f"choose from: {', '.join(_schemes())}{hint}"
        )
    return address


def scheduler_address(scheduler: str) -> str:
    """The address that ``--scheduler`` names: an address, or the one a scheduler file holds.

    Raises a one-line :class:`ConfigError` for a file that does not exist or is not a Dask
    scheduler file, and for an address whose scheme Dask does not speak; nothing connects.
    """
    if "://" in scheduler:
        return _check_address(scheduler, "--scheduler")
    path = Path(scheduler)
    if not path.exists():
        if re.fullmatch(r"\[?[\w.:-]+\]?:\d+", scheduler) and not scheduler.endswith(".json"):
            return f"tcp://{scheduler}"  # HOST:PORT, as Dask reads it
        raise ConfigError(
            f"--scheduler {scheduler!r}: no such scheduler file (give the file that "
            "`dask scheduler --scheduler-file FILE` writes, or tcp://HOST:PORT)"
        )
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else "not JSON"
        raise ConfigError(
            f"--scheduler {scheduler!r} is not a Dask scheduler file ({reason})"
        ) from None
    address = data.get("address") if isinstance(data, dict) else None
    if not isinstance(address, str) or not address:
        raise ConfigError(
            f"--scheduler {scheduler!r} is not a Dask scheduler file (no \"address\" in it)"
        )
    return _check_address(address, f"the scheduler file {scheduler!r} holds")


class DaskExecutor:
    """Evaluates batches on a Dask cluster (a new ``LocalCluster`` unless ``scheduler`` is given).

    Args:
        job: the evaluation job, installed once on every worker.
        workers: LocalCluster size (default: one worker per core this process may use);
            ignored with ``scheduler``.
        scheduler: a scheduler address (``tcp://host:port``) or a scheduler file path,
            checked by :func:`scheduler_address` before anything connects.
        timeout: seconds to wait for the scheduler and for at least one worker.
    """

    def __init__(self, job: EvaluationJob, workers: int | None = None,
                 scheduler: str | None = None, timeout: float = 30.0):
        distributed = _import_distributed()
        # Dask's client logs tracebacks while it reconnects; GAME reports a lost scheduler in
        # one line instead. The scheduler's and workers' own logs are untouched.
        for name in ["distributed", *logging.root.manager.loggerDict]:
            if name.startswith("distributed"):
                logging.getLogger(name).setLevel(logging.CRITICAL)
        self._cluster = None
        self._lost = False
        self.job = job
        self.client: Any = None
        self.timeout = timeout
        address = None if scheduler is None else scheduler_address(scheduler)
        if address is None and self.resource:
            raise ConfigError(
                f"describe_resources is {self.resource!r}, but the workers of a new "
                "LocalCluster declare no resources; start a cluster whose embedding workers "
                f"do (`dask worker ... --resources {self.resource}=1`) and give --scheduler, "
                "or drop describe_resources"
            )
        self.address = scheduler or "a new LocalCluster"
        if address is not None and address != scheduler:
            self.address = f"{address} ({scheduler})"
        try:
            if address is None:
                with _signals_deferred():  # a half-started LocalCluster cannot be closed
                    self._cluster = distributed.LocalCluster(
                        n_workers=max(1, workers or available_cpus()), threads_per_worker=1,
                        processes=True, host="127.0.0.1", dashboard_address=None,
                        scheduler_kwargs=QUIET_SCHEDULER, silence_logs=logging.ERROR,
                    )
                self.client = distributed.Client(self._cluster, timeout=timeout)
            else:
                self.client = distributed.Client(address, timeout=timeout)
            self.client.register_plugin(_JobPlugin(job), name=PLUGIN_NAME)
        except BaseException as exc:
            self.close()
            if not isinstance(exc, OSError | TimeoutError | ValueError):
                raise  # interrupted (Ctrl-C, SIGTERM), with the cluster stopped
            raise ConfigError(
                f"cannot reach the Dask scheduler at {self.address} within {timeout:g} s "
                f"({_quote(exc)}); check the address, or wait longer with --scheduler-timeout"
            ) from None
        try:
            self.client.wait_for_workers(1, timeout=timeout)
        except (OSError, TimeoutError) as exc:
            self.close()
            raise ConfigError(
                f"the Dask scheduler at {self.address} has no worker after {timeout:g} s "
                f"({type(exc).__name__}); start some with `dask worker ...`, or wait longer "
                "with --scheduler-timeout"
            ) from None
        if self.resource and not self._with_resource(wait=timeout):
            self.close()
            raise ConfigError(
                f"no worker of the Dask scheduler at {self.address} declares resource "
                f"{self.resource!r} (describe_resources) after {timeout:g} s; start one with "
                f"`dask worker ... --resources {self.resource}=1`, or wait longer with "
                "--scheduler-timeout"
            )

    @property
    def resource(self) -> str:
        """The worker resource that describing requires (``describe_resources`` with the
        descriptor on the workers), or ``""``: then each chunk is one task on any worker."""
        return self.job.resources if self.job.descriptor is not None else ""

    def _workers_info(self) -> dict[str, Any]:
        return dict(self.client.scheduler_info(n_workers=-1)["workers"])

    def _declares(self, info: dict[str, Any]) -> bool:
        """Whether a worker (its scheduler info) declares :attr:`resource`."""
        return (info.get("resources") or {}).get(self.resource, 0) >= 1

    def _with_resource(self, wait: float = 0.0) -> list[str]:
        """The workers that declare :attr:`resource`, waiting up to ``wait`` s for one."""
        deadline = time.monotonic() + wait
        while True:
            found = [address for address, info in self._workers_info().items()
                     if self._declares(info)]
            if found or time.monotonic() >= deadline:
                return found
            time.sleep(0.1)

    @property
    def workers(self) -> int:
        """How many workers the cluster has now."""
        return max(1, len(self._workers_info()))

    def _submit(self, chunks: Sequence[Sequence[Matchup]]) -> list[Any]:
        """One task per chunk; with :attr:`resource`, two: the chunk is played and rendered on
        a worker without the resource (on any worker when every one has it, or none without
        it is left), and described on one with it. The frames go from worker to worker,
        never through this process."""
        if not self.resource:
            return [self.client.submit(_run_chunk, chunk, pure=False) for chunk in chunks]
        everyone = self._workers_info()
        without = [address for address, info in everyone.items() if not self._declares(info)]
        # loose: a listed worker while one is alive, else any
        where = ({"workers": without, "allow_other_workers": True}
                 if without and len(without) < len(everyone) else {})
        simulated = [self.client.submit(_simulate_chunk, chunk, pure=False, **where)
                     for chunk in chunks]
        return [self.client.submit(_describe_chunk, future, pure=False,
                                   resources={self.resource: 1})
                for future in simulated]

    def _gather(self, futures: list[Any]) -> list[Any]:
        """The futures' results; with :attr:`resource`, an :class:`ExecutorLost` when no
        worker with it has been left for ``timeout`` seconds (its tasks could never run)."""
        if not self.resource:
            return self.client.gather(futures)
        distributed = _import_distributed()
        gone_since: float | None = None
        while True:
            try:
                # wait() runs on the current client: a script's own client would not see these
                # futures finish, and wait the whole second
                with self.client.as_current():
                    distributed.wait(futures, timeout=1.0)
                return self.client.gather(futures)
            except TimeoutError:  # not all done within the second: is a worker left?
                pass
            if self._with_resource():
                gone_since = None
            elif gone_since is None:
                gone_since = time.monotonic()
            elif time.monotonic() - gone_since > self.timeout:
                raise ExecutorLost(
                    f"no worker of the Dask scheduler at {self.address} with resource "
                    f"{self.resource!r} (describe_resources) has been left for "
                    f"{self.timeout:g} s, so the batch cannot be described; start one "
                    f"(`dask worker ... --resources {self.resource}=1`)"
                )

    def map(self, matchups: Sequence[Matchup]) -> list[Outcome]:
        """The outcomes of ``matchups`` in order."""
        if not matchups:
            return []
        chunks = split(list(matchups), 2 * self.workers, self.job.split_unit)
        try:
            results = self._gather(self._submit(chunks))
        except GameError:
            raise  # the job's own one-line errors (EvaluatorError), raised on a worker
        except Exception as exc:  # noqa: BLE001 - turned into one line below
            who = self.job.evaluator_label
            if type(exc).__name__ == "KilledWorker":
                task = str(getattr(exc, "task", ""))
                if task.startswith(_describe_chunk.__name__):  # the second stage's
                    who = f"{self.job.descriptor_label} (describing)"
                raise ExecutorLost(
                    f"a batch of {who} killed every Dask worker that ran it (a crash in native "
                    "code, out of memory, or the process ended)"
                ) from None
            if self._scheduler_gone(exc):
                self._lost = True
                raise ExecutorLost(
                    f"the Dask scheduler at {self.address} went away ({type(exc).__name__})"
                ) from None
            raise EvaluatorError(f"a Dask task of {who} failed: {_quote(exc)}") from None
        except BaseException:  # interrupted (Ctrl-C, SIGTERM): close quietly
            # the client's pending gather then fails in its own thread, which asyncio would log
            # as a traceback ("Task exception was never retrieved") at exit
            logging.getLogger("asyncio").setLevel(logging.CRITICAL)
            raise
        return [outcome for chunk in results for outcome in chunk]

    def _scheduler_gone(self, exc: Exception) -> bool:

        from distributed.comm.core import CommClosedError

        if isinstance(exc, CommClosedError | OSError | TimeoutError):
            return True
        if isinstance(exc, CancelledError) and "scheduler-connection-lost" in str(exc):
            return True
        return self.client.status not in ("running", "connecting")

    def close(self) -> None:
        """Disconnect, and stop the LocalCluster if this executor started one."""
        try:
            if self.client is not None:
                self.client.close(timeout=1 if self._lost else 5)
        except Exception:  # noqa: BLE001 - closing a client whose scheduler is gone
            pass
        if self._cluster is not None:
            cluster, self._cluster = self._cluster, None
            for _attempt in range(3):
                try:
                    cluster.close(timeout=10)
                    break
                except Exception:  # noqa: BLE001 - Dask's close races a nanny that is
                    # restarting a killed worker ("can only join a started process"), and
                    # leaves the cluster "closing" with its scheduler up; marked failed, a
                    # second close goes through its steps again, the restart done
                    time.sleep(0.5)
                    with contextlib.suppress(Exception):
                        from distributed.core import Status

                        cluster.status = Status.failed

    def __enter__(self) -> DaskExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class _JobPlugin(_PluginBase):
    """A Dask worker plugin that installs the evaluation job when a worker starts."""

    def __init__(self, job: EvaluationJob):
        self.job = job

    def setup(self, worker: Any) -> None:
        """Install the job in the worker process."""
        _install(self.job)

    def teardown(self, worker: Any) -> None:
        """Nothing to release."""
