"""Evaluation executors and their contract.

An executor plays batches of matchups through an :class:`EvaluationJob` (the evaluator, and
the renderer when the descriptor needs frames) and returns the outcomes in order. The job is
sent to each worker once, when the worker starts, never with every batch. Executors follow
``concurrent.futures``: a batch is split into a few contiguous chunks (never single duels),
submitted, and gathered in submission order, so results never depend on timing or on the
number of workers.

Contract for executor plugins (``register_executors``): ``factory(job=job, workers=n,
**options)`` (options such as ``scheduler`` come from the command line) returns an object
with ``map(matchups) -> list[Outcome]`` and ``close()``; it is used as a context manager if it
has ``__enter__``.
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import attrs

from .components import Evaluator, Renderer
from .model import Matchup, Outcome

THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS")


class ExecutorLost(RuntimeError):
    """The executor lost its engine (e.g. a cluster's scheduler); the run can be resumed."""


class EvaluationError(RuntimeError):
    """An evaluator broke its contract (raised, or returned the wrong number of outcomes)."""


@attrs.frozen
class EvaluationJob:
    """What a worker runs: evaluate a batch, then render the frames descriptors need."""

    evaluator: Evaluator
    renderer: Renderer | None = None
    timesteps: tuple[int, ...] = ()

    def __call__(self, matchups: Sequence[Matchup]) -> list[Outcome]:
        """Outcomes of ``matchups`` in order, with frames attached to the valid ones."""
        outcomes = list(self.evaluator.evaluate(matchups))
        if len(outcomes) != len(matchups):
            raise EvaluationError(
                f"evaluator returned {len(outcomes)} outcomes for {len(matchups)} matchups"
            )
        if self.timesteps and self.renderer is not None:
            outcomes = [
                attrs.evolve(o, frames=self.renderer.render(o, self.timesteps)) if o.valid else o
                for o in outcomes
            ]
        return outcomes


def split(items: Sequence[Any], n_chunks: int) -> list[Sequence[Any]]:
    """``items`` cut into at most ``n_chunks`` contiguous, nearly equal chunks."""
    n = len(items)
    n_chunks = max(1, min(n_chunks, n))
    bounds = [round(i * n / n_chunks) for i in range(n_chunks + 1)]
    return [items[a:b] for a, b in zip(bounds, bounds[1:], strict=False) if b > a]


class SerialExecutor:
    """Evaluates in the calling process: for tests and debugging."""

    def __init__(self, job: EvaluationJob, workers: int | None = None):
        self.job = job
        self.workers = 1

    def map(self, matchups: Sequence[Matchup]) -> list[Outcome]:
        """The outcomes of ``matchups`` in order."""
        return self.job(list(matchups)) if matchups else []

    def close(self) -> None:
        """Nothing to release."""

    def __enter__(self) -> SerialExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


_worker_job: EvaluationJob | None = None


def limit_threads() -> None:
    """One BLAS/OpenMP thread in this process: workers must not fight over the cores."""
    for var in THREAD_ENV:
        os.environ[var] = "1"
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    from threadpoolctl import threadpool_limits

    threadpool_limits(1)
    import sys

    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(1)


def _init_worker(job: EvaluationJob) -> None:
    global _worker_job
    limit_threads()
    _worker_job = job


def _run_chunk(matchups: Sequence[Matchup]) -> list[Outcome]:
    assert _worker_job is not None, "worker not initialised"
    return _worker_job(matchups)


class ProcessExecutor:
    """A pool of ``workers`` spawned processes (default: one per core), one BLAS thread each.

    Processes are spawned, not forked, so that a parent that runs torch or JAX threads is
    safe. Each batch is cut into ``2 * workers`` chunks for load balance.
    """

    def __init__(self, job: EvaluationJob, workers: int | None = None):
        self.workers = max(1, workers or os.cpu_count() or 1)
        self._pool = ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_init_worker,
            initargs=(job,),
        )

    def map(self, matchups: Sequence[Matchup]) -> list[Outcome]:
        """The outcomes of ``matchups`` in order."""
        chunks = split(list(matchups), 2 * self.workers)
        futures = [self._pool.submit(_run_chunk, chunk) for chunk in chunks]
        return [outcome for future in futures for outcome in future.result()]

    def close(self) -> None:
        """Shut the pool down."""
        self._pool.shutdown(wait=True, cancel_futures=True)

    def __enter__(self) -> ProcessExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
