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

Failures: a worker that dies mid-task costs only its tasks, which the scheduler runs again on
another worker (Dask's own retry of tasks whose worker died); evaluation is deterministic, so
the results do not change. A scheduler that goes away ends the run with one line
(:class:`game.executors.ExecutorLost`); the run store keeps everything up to the last
checkpoint, and ``game run --resume DIR --executor dask --scheduler ...`` continues it.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Sequence
from typing import Any

from .executors import EvaluationJob, ExecutorLost, limit_threads, split
from .model import Matchup, Outcome

PLUGIN_NAME = "game-evaluation-job"

try:  # the worker plugin's base; the module must import without Dask for a clear error
    from distributed import WorkerPlugin as _PluginBase
except ImportError:  # pragma: no cover - exercised only without the extra
    _PluginBase = object  # type: ignore[assignment,misc]

_job: EvaluationJob | None = None


def _install(job: EvaluationJob) -> None:
    global _job
    limit_threads()
    _job = job


def _run_chunk(matchups: Sequence[Matchup]) -> list[Outcome]:
    if _job is None:
        raise RuntimeError("this Dask worker has no GAME evaluation job installed")
    return _job(matchups)


def _import_distributed():
    try:
        import distributed
    except ImportError:
        from .config import ConfigError

        raise ConfigError(
            "the dask executor needs Dask: pip install 'game-core[dask]'"
        ) from None
    return distributed


class DaskExecutor:
    """Evaluates batches on a Dask cluster (a new ``LocalCluster`` unless ``scheduler`` is given).

    Args:
        job: the evaluation job, installed once on every worker.
        workers: LocalCluster size (default: one worker per core); ignored with ``scheduler``.
        scheduler: a scheduler address (``tcp://host:port``) or a scheduler file path.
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
        self.address = scheduler or "a new LocalCluster"
        try:
            if scheduler is None:
                self._cluster = distributed.LocalCluster(
                    n_workers=max(1, workers or os.cpu_count() or 1), threads_per_worker=1,
                    processes=True, host="127.0.0.1", dashboard_address=None,
                    silence_logs=logging.ERROR,
                )
                self.client = distributed.Client(self._cluster, timeout=timeout)
            elif scheduler.startswith(("tcp://", "tls://", "inproc://", "ws://", "wss://")):
                self.client = distributed.Client(scheduler, timeout=timeout)
            else:
                self.client = distributed.Client(scheduler_file=scheduler, timeout=timeout)
        except (OSError, TimeoutError, ValueError) as exc:
            from .config import ConfigError

            raise ConfigError(f"cannot reach the Dask scheduler at {self.address}: {exc}") from None
        self.client.register_plugin(_JobPlugin(job), name=PLUGIN_NAME)
        self.client.wait_for_workers(1, timeout=timeout)

    @property
    def workers(self) -> int:
        """How many workers the cluster has now."""
        return max(1, len(self.client.scheduler_info(n_workers=-1)["workers"]))

    def map(self, matchups: Sequence[Matchup]) -> list[Outcome]:
        """The outcomes of ``matchups`` in order."""
        if not matchups:
            return []
        chunks = split(list(matchups), 2 * self.workers)
        try:
            futures = [self.client.submit(_run_chunk, chunk, pure=False) for chunk in chunks]
            results = self.client.gather(futures)
        except Exception as exc:
            if self._scheduler_gone(exc):
                self._lost = True
                raise ExecutorLost(
                    f"the Dask scheduler at {self.address} went away ({type(exc).__name__})"
                ) from None
            raise
        return [outcome for chunk in results for outcome in chunk]

    def _scheduler_gone(self, exc: Exception) -> bool:
        from concurrent.futures import CancelledError

        from distributed.comm.core import CommClosedError

        if isinstance(exc, CommClosedError | OSError | TimeoutError):
            return True
        if isinstance(exc, CancelledError) and "scheduler-connection-lost" in str(exc):
            return True
        return self.client.status not in ("running", "connecting")

    def close(self) -> None:
        """Disconnect, and stop the LocalCluster if this executor started one."""
        try:
            self.client.close(timeout=1 if self._lost else 5)
        except Exception:  # noqa: BLE001 - closing a client whose scheduler is gone
            pass
        if self._cluster is not None:
            self._cluster.close(timeout=10)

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
