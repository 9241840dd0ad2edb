"""Evaluation executors and their contract.

An executor plays batches of matchups through an :class:`EvaluationJob` (the evaluator, the
renderer when the descriptor needs frames, and the descriptor itself when it runs on the
workers: core key ``describe_where``) and returns the outcomes in order. The job is
sent to each worker once, when the worker starts, never with every batch. Executors follow
``concurrent.futures``: a batch is split into a few contiguous chunks (never single duels),
submitted, and gathered in submission order, so results never depend on timing or on the
number of workers. When the job describes (:attr:`EvaluationJob.split_unit` above 1), a
batch is cut only at multiples of that unit (``split(matchups, n, job.split_unit)``), so every
chunk of ``describe_chunk`` duels is described by one call, whatever the number of workers.

Contract for executor plugins (``register_executors``): ``factory(job=job, workers=n,
**options)`` (options such as ``scheduler`` come from the command line) returns an object
with ``map(matchups) -> list[Outcome]`` and ``close()``; it is used as a context manager if it
has ``__enter__``. It cuts batches with :func:`split` and ``job.split_unit``.

Failures end the run in one line that names the plugin (``evaluator 'blotto' (game-blotto)``):

- the evaluation contract is checked where the duels are played, by :class:`EvaluationJob`
  (on the worker): an evaluator that raises (unless it sets ``raises_invalid``), calls
  ``sys.exit`` or ``os._exit``, returns the wrong number of outcomes, something that is not
  an :class:`Outcome`, a non-numeric fitness, or a valid outcome without a feature it declares
  (or with another length) raises :class:`~game.errors.EvaluatorError`; the bug is the
  plugin's, so resuming the run meets it again until the plugin is fixed;
- a worker process that dies (killed by a signal, out of memory, a crash in native code)
  raises :class:`~game.errors.ExecutorLost`: the run is saved up to its last checkpoint and
  ``game run --resume DIR`` continues it. In a serial run nothing survives a crash in native
  code (a segfault, a C library's ``exit``): the process ends with the signal's status and no
  message, and the run store is resumable as after any kill.

Process-pool workers ignore SIGINT (a Ctrl-C reaches the whole process group; the main
process stops them), are killed by the main process when a run is interrupted, and exit by
themselves within a second when the main process is gone (even after ``SIGKILL``): each
watches its parent.
"""

from __future__ import annotations

import contextlib
import logging
import multiprocessing
import numbers
import os
import signal
import sys
import threading
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any, NoReturn

import attrs
import numpy as np
from threadpoolctl import threadpool_limits

from .components import Evaluator, Renderer, describe_valid
from .errors import EvaluatorError, ExecutorLost, GameError, one_line
from .model import MAX_STORED_FEATURE, Matchup, Outcome

#: where a worker says how long it took to make its descriptor (once per process)
worker_log = logging.getLogger("game.workers")

THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS")


#: the historical name of :class:`~game.errors.EvaluatorError`
EvaluationError = EvaluatorError

#: the real ``os._exit``: the parent watch must exit even while a job guards ``os._exit``
_os_exit = os._exit
#: longest part of a plugin's exception message quoted in an error or an invalid reason
MESSAGE_CHARS = 200
#: the sentence that ends every contract error: resuming does not help
AGAIN = "it will happen again, on resume too, until the plugin is fixed"


class _ProcessExit(BaseException):
    """``os._exit(code)`` called by a plugin inside a job (see :func:`_guard_exit`)."""

    def __init__(self, code: int):
        super().__init__(code)
        self.code = code


@contextlib.contextmanager
def _guard_exit() -> Iterator[None]:
    """While a job runs in the main thread, ``os._exit`` there raises :class:`_ProcessExit`.

    An evaluator that ends the process would otherwise end a serial run with no message (and
    a worker with a broken pool); this turns it into a one-line error naming the plugin.
    Other threads and forked children still exit for real.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    pid, previous = os.getpid(), os._exit

    def guarded(status: int) -> NoReturn:
        if os.getpid() == pid and threading.current_thread() is threading.main_thread():
            raise _ProcessExit(status)
        _os_exit(status)

    os._exit = guarded
    try:
        yield
    finally:
        os._exit = previous


def _quote(exc: BaseException) -> str:
    """``Type: message``, one line, at most :data:`MESSAGE_CHARS` characters of message."""
    text = one_line(exc)
    if len(text) > MESSAGE_CHARS:
        text = text[: MESSAGE_CHARS - 3] + "..."
    return f"{type(exc).__name__}: {text}" if str(exc) else type(exc).__name__


def _where(exc: BaseException) -> str:
    """`` at PACKAGE/FILE.py:LINE in FUNCTION``: where ``exc`` was raised ("" if unknown)."""
    tb = exc.__traceback__
    if tb is None:
        return ""
    while tb.tb_next is not None:
        tb = tb.tb_next
    code = tb.tb_frame.f_code
    path = Path(code.co_filename)
    return f" at {path.parent.name}/{path.name}:{tb.tb_lineno} in {code.co_name}"


def screened(outcome: Outcome) -> Outcome:
    """``outcome``, or ``Outcome.invalid("non-finite fitness")`` when it is valid with a NaN or
    infinite fitness: the one screen, applied before a duel is described (on a worker) and
    again by :meth:`game.evaluation.Context.play` (for executors that return unscreened)."""
    if not outcome.valid or np.isfinite([outcome.fitness_red, outcome.fitness_blue]).all():
        return outcome
    return Outcome.invalid("non-finite fitness")


class WorkerDescriptor:
    """How a worker gets the run's descriptor: its factory and options, never the instance.

    Pickled, it holds only ``factory`` (by reference: a module-level function or class),
    ``options`` and ``name``, so a descriptor that holds a model (game-clip's VEMs) is not sent
    with its weights: each worker process makes its own once, at its first batch, binds it to
    the job's evaluator and renderer, and sets torch and BLAS back to one thread (a VEM's
    factory sets every core). In the process that built it (``built``), the instance is used.
    """

    def __init__(self, factory: Callable[..., Any], options: Mapping[str, Any], name: str = "",
                 built: Any = None):
        self.factory = factory
        self.options = dict(options)
        self.name = name
        self._built = built

    def __getstate__(self) -> dict[str, Any]:
        return {"factory": self.factory, "options": self.options, "name": self.name,
                "_built": None}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)

    def get(self, evaluator: Evaluator, renderer: Renderer | None) -> Any:
        """The descriptor, made and bound here on first use (see the class docstring); a
        worker says once, on its stderr (logger ``game.workers``), how long that took (a
        VEM's model load)."""
        if self._built is None:
            start = time.perf_counter()
            descriptor = self.factory(**self.options)
            descriptor.bind(evaluator, renderer)
            limit_threads()
            self._built = descriptor
            worker_log.warning("game: worker process %d made descriptor %r in %.1f s (once "
                               "per worker: a VEM loads its model then)", os.getpid(),
                               self.name or type(descriptor).__name__,
                               time.perf_counter() - start)
        return self._built


@attrs.frozen
class EvaluationJob:
    """What a worker runs: evaluate a batch, render the frames descriptors need, and, with
    ``descriptor`` (core key ``describe_where``), describe the valid duels there.

    It also checks the evaluation contract, where the duels are played (see the module's
    docstring); ``evaluator_name`` and ``renderer_name`` are how its errors name the
    components (``evaluator 'blotto' (game-blotto)``, from
    :meth:`game.plugins.Registry.label`).

    With a descriptor, a valid outcome leaves the worker with its ``behaviour`` ``(dim,)``
    float32 and without frames (nor its trajectory, when the job renders: the renderer was
    its reader; nor features longer than :data:`~game.model.MAX_STORED_FEATURE`, which only a
    descriptor reads and the store drops) (a duel's 5 frames of 224 x 224 RGB are 750 kB; its
    VEM behaviour a few kB); the behaviours are described by :func:`describe_valid` in chunks of
    ``describe_chunk`` duels counted from the start of the matchups the job gets (the
    executor cuts batches at multiples of it, :attr:`split_unit`). The main process checks
    them as it checks its own (:meth:`game.evaluation.Context.play`). ``resources``: the Dask
    worker resource (``GPU``) that describing requires (core key ``describe_resources``;
    ``""`` none): the Dask executor then runs :meth:`simulate` and :meth:`describe` of a chunk
    as two tasks, on different workers.
    """

    evaluator: Evaluator
    renderer: Renderer | None = None
    timesteps: tuple[int, ...] = ()
    evaluator_name: str = ""
    renderer_name: str = ""
    descriptor: WorkerDescriptor | None = None
    describe_chunk: int = 16
    descriptor_name: str = ""
    resources: str = ""

    @property
    def split_unit(self) -> int:
        """Executors cut a batch only at multiples of this: ``describe_chunk`` when the job
        describes, else 1."""
        return max(1, int(self.describe_chunk)) if self.descriptor is not None else 1

    @property
    def descriptor_label(self) -> str:
        """How errors name the descriptor."""
        return self.descriptor_name or "the descriptor"

    @property
    def evaluator_label(self) -> str:
        """How errors name the evaluator."""
        return self.evaluator_name or f"evaluator {type(self.evaluator).__name__}"

    @property
    def renderer_label(self) -> str:
        """How errors name the renderer."""
        return self.renderer_name or f"renderer {type(self.renderer).__name__}"

    def __call__(self, matchups: Sequence[Matchup]) -> list[Outcome]:
        """Outcomes of ``matchups`` in order (a non-finite fitness made invalid, see
        :func:`screened`), with frames attached to the valid ones, or, with a descriptor,
        their behaviours instead: :meth:`describe` of :meth:`simulate`."""
        return self.describe(self.simulate(matchups))

    def simulate(self, matchups: Sequence[Matchup]) -> list[Outcome]:
        """The first stage: ``matchups`` played, checked and screened, and the valid ones
        rendered (their frames attached), in order. A two-stage executor (Dask with
        ``describe_resources``) runs it on one worker and :meth:`describe` on another."""
        matchups = list(matchups)
        with _guard_exit():
            outcomes = self._evaluate(matchups)
            self._check(outcomes, len(matchups))
            outcomes = [screened(o) for o in outcomes]
            if self.timesteps and self.renderer is not None:
                outcomes = [self._render(o) if o.valid else o for o in outcomes]
        return outcomes

    def describe(self, outcomes: Sequence[Outcome]) -> list[Outcome]:
        """The second stage: the outcomes :meth:`simulate` made for one chunk, each valid one
        with its behaviour instead of its frames (unchanged when the job does not
        describe)."""
        outcomes = list(outcomes)
        if self.descriptor is None:
            return outcomes
        with _guard_exit():
            return self._describe(outcomes)

    def _describe(self, outcomes: list[Outcome]) -> list[Outcome]:
        assert self.descriptor is not None  # only called with a descriptor (see __call__)
        who = self.descriptor_label
        try:
            descriptor = self.descriptor.get(self.evaluator, self.renderer)
            behaviours = describe_valid(descriptor, outcomes, self.describe_chunk)
        except Exception as exc:  # noqa: BLE001 - a plugin's bug, reported in one line
            raise EvaluatorError(
                f"{who} raised {_quote(exc)}{_where(exc)} while describing duels on a worker; "
                f"{AGAIN} (or run it in the main process: --set describe_where=main)"
            ) from None
        except BaseException as exc:
            self._ended(who, exc)
            raise
        rows = iter(behaviours)
        # the trajectory was for the renderer, which has run: it need not travel back either
        drop: dict[str, Any] = {"trajectory": None} if self.renderer is not None else {}
        return [attrs.evolve(o, frames=None, behaviour=next(rows), features=_kept(o.features),
                             **drop) if o.valid else o
                for o in outcomes]

    def _evaluate(self, matchups: list[Matchup]) -> list[Any]:
        ev, who = self.evaluator, self.evaluator_label
        try:
            result = ev.evaluate(matchups)
        except Exception as exc:  # noqa: BLE001 - a plugin's bug, reported in one line
            if not getattr(ev, "raises_invalid", False):
                raise EvaluatorError(
                    f"{who} raised {_quote(exc)}{_where(exc)} while playing "
                    f"{len(matchups)} duels; an "
                    "evaluator returns Outcome.invalid(reason) for a duel it cannot play (or "
                    f"sets raises_invalid = True); {AGAIN}"
                ) from None
            if len(matchups) == 1:
                return [Outcome.invalid(f"evaluator raised {_quote(exc)}")]
            return [self._one(m) for m in matchups]
        except BaseException as exc:
            self._ended(who, exc)
            raise
        try:
            return list(result)
        except TypeError:
            raise EvaluatorError(
                f"{who} returned {type(result).__name__}, not a list of outcomes; {AGAIN}"
            ) from None

    def _one(self, matchup: Matchup) -> Any:
        """One duel played alone (``raises_invalid``): its outcome, or invalid if it raises."""
        try:
            result = list(self.evaluator.evaluate([matchup]))
        except Exception as exc:  # noqa: BLE001 - the evaluator opted in
            return Outcome.invalid(f"evaluator raised {_quote(exc)}")
        except BaseException as exc:
            self._ended(self.evaluator_label, exc)
            raise
        self._check(result, 1)
        return result[0]

    @staticmethod
    def _ended(who: str, exc: BaseException) -> None:
        """A plugin that tried to end the process: one line (KeyboardInterrupt passes)."""
        if isinstance(exc, _ProcessExit):
            call = f"os._exit({exc.code})"
        elif isinstance(exc, SystemExit):
            call = f"sys.exit({exc.code!r})" if exc.code is not None else "sys.exit()"
        else:
            return
        raise EvaluatorError(
            f"{who} called {call} while playing duels; a plugin must never end the process "
            f"(return Outcome.invalid(reason) for a duel it cannot play); {AGAIN}"
        ) from None

    def _check(self, outcomes: list[Any], n: int) -> None:
        """Raise :class:`EvaluatorError` unless ``outcomes`` keeps the evaluation contract."""
        who = self.evaluator_label
        if len(outcomes) != n:
            raise EvaluatorError(
                f"{who} returned {len(outcomes)} outcomes for {n} matchups; {AGAIN}"
            )
        declared = dict(getattr(self.evaluator, "features", {}) or {})
        for i, o in enumerate(outcomes):
            if not isinstance(o, Outcome):
                raise EvaluatorError(
                    f"{who} returned a {type(o).__name__} instead of an Outcome (duel {i} of "
                    f"the batch); {AGAIN}"
                )
            if not o.valid:
                continue
            for side, value in (("red", o.fitness_red), ("blue", o.fitness_blue)):
                if not isinstance(value, numbers.Real):
                    raise EvaluatorError(
                        f"{who} returned a non-numeric fitness_{side} {value!r:.60} (a "
                        f"{type(value).__name__}; duel {i} of the batch); {AGAIN}"
                    )
            for name, length in declared.items():
                if name not in o.features:
                    raise EvaluatorError(
                        f"{who} returned a valid outcome without feature {name!r}, which it "
                        f"declares in Evaluator.features (duel {i} of the batch); {AGAIN}"
                    )
                size = np.size(o.features[name])
                if size != length:
                    raise EvaluatorError(
                        f"{who} returned feature {name!r} with {size} values, but declares "
                        f"{length} in Evaluator.features (duel {i} of the batch); {AGAIN}"
                    )

    def _render(self, outcome: Outcome) -> Outcome:
        assert self.renderer is not None  # only called with a renderer (see __call__)
        who = self.renderer_label
        try:
            frames = self.renderer.render(outcome, self.timesteps)
        except Exception as exc:  # noqa: BLE001 - a plugin's bug, reported in one line
            raise EvaluatorError(
                f"{who} raised {_quote(exc)}{_where(exc)} while drawing frames; {AGAIN}"
            ) from None
        except BaseException as exc:
            self._ended(who, exc)
            raise
        expected = (len(self.timesteps), *self.renderer.frame_shape)
        if np.shape(frames) != expected:
            raise EvaluatorError(
                f"{who} returned frames of shape {np.shape(frames)}, expected {expected} "
                f"(timesteps x frame_shape); {AGAIN}"
            )
        return attrs.evolve(outcome, frames=frames)


def _kept(features: Mapping[str, Any]) -> dict[str, Any]:
    """The features a described outcome takes back to the main process: those of at most
    :data:`~game.model.MAX_STORED_FEATURE` numbers. Once the descriptor has run, the main
    process reads an outcome's features only to store them, and the store drops longer ones
    (:func:`game.evaluation.stored_features`; wrestling's 500-number ``voxel_positions`` is
    2 kB a duel)."""
    return {k: v for k, v in features.items() if np.size(v) <= MAX_STORED_FEATURE}


def split(items: Sequence[Any], n_chunks: int, unit: int = 1) -> list[Sequence[Any]]:
    """``items`` cut into at most ``n_chunks`` contiguous, nearly equal chunks, each starting
    at a multiple of ``unit`` (whole runs of ``unit`` items; the last may be shorter)."""
    n, unit = len(items), max(1, int(unit))
    blocks = -(-n // unit)
    n_chunks = max(1, min(n_chunks, blocks))
    bounds = [min(n, round(i * blocks / n_chunks) * unit) for i in range(n_chunks + 1)]
    return [items[a:b] for a, b in zip(bounds, bounds[1:], strict=False) if b > a]


class SerialExecutor:
    """Evaluates in the calling process: for tests and debugging.

    An evaluator that calls ``os._exit`` or ``sys.exit`` ends the run with one line naming it
    (see :func:`_guard_exit`); a crash in native code (a segfault, a C library's ``exit``)
    ends the process with no message, as nothing in it survives; the run store is resumable
    from its last checkpoint, and ``--executor process`` reports such a crash in one line.
    """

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


def available_cpus() -> int:
    """The cores this process may run on (its CPU affinity: ``taskset -c 0`` gives 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # no affinity API (macOS, Windows)
        return max(1, os.cpu_count() or 1)


def limit_threads() -> None:
    """One BLAS/OpenMP thread in this process: workers must not fight over the cores."""
    for var in THREAD_ENV:
        os.environ[var] = "1"
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")

    threadpool_limits(1)

    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(1)


def watch_parent(parent: int, interval: float = 0.5) -> None:
    """Exit this process (at once, status 1) when ``parent`` is no longer its parent.

    Runs in a daemon thread of every pool worker, so no worker outlives the main process,
    even one killed with ``SIGKILL`` (its orphans are re-parented, and ``getppid`` changes).
    """

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(interval)
        _os_exit(1)

    threading.Thread(target=watch, name="game-watch-parent", daemon=True).start()


@contextlib.contextmanager
def _sigint_blocked() -> Iterator[None]:
    """SIGINT held back in this thread (delivered after): processes it starts ignore it.

    A spawned worker inherits the signal mask, so it ignores Ctrl-C from its first
    instruction (a Ctrl-C while it imports would print its traceback); the main process
    gets a Ctrl-C that arrives meanwhile as soon as the block ends.
    """
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    before = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, before)


def _init_worker(job: EvaluationJob, parent: int | None = None) -> None:
    global _worker_job
    # Ctrl-C reaches the whole process group: the main process stops the workers itself.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if parent is not None:
        watch_parent(parent)
    limit_threads()
    _worker_job = job


def _run_chunk(matchups: Sequence[Matchup]) -> list[Outcome]:
    assert _worker_job is not None, "worker not initialised"
    return _worker_job(matchups)


class ProcessExecutor:
    """A pool of ``workers`` spawned processes (default: one per core this process may use,
    see :func:`available_cpus`), one BLAS thread each.

    Processes are spawned, not forked, so that a parent that runs torch or JAX threads is
    safe. Each batch is cut into ``2 * workers`` chunks for load balance. A worker that dies
    raises :class:`~game.errors.ExecutorLost`; workers watch the main process and exit when it
    is gone; :meth:`close` during a batch (an interrupted run) kills them.
    """

    def __init__(self, job: EvaluationJob, workers: int | None = None):
        self.workers = max(1, workers or available_cpus())
        self.job = job
        self._futures: list[Any] = []
        self._pool = ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=multiprocessing.get_context("spawn"),
            initializer=_init_worker,
            initargs=(job, os.getpid()),
        )

    def map(self, matchups: Sequence[Matchup]) -> list[Outcome]:
        """The outcomes of ``matchups`` in order."""
        chunks = split(list(matchups), 2 * self.workers, self.job.split_unit)
        who = self.job.evaluator_label
        try:
            with _sigint_blocked():  # submit starts the workers
                self._futures = [self._pool.submit(_run_chunk, chunk) for chunk in chunks]
            return [outcome for future in self._futures for outcome in future.result()]
        except BrokenProcessPool:
            raise ExecutorLost(
                f"a worker process died while {who} played a batch (killed by a signal, out "
                "of memory, or a crash in native code)"
            ) from None
        except GameError as exc:  # the job's one-line error: without the remote traceback
            exc.__cause__ = None
            raise
        except Exception as exc:  # noqa: BLE001 - e.g. a batch or job that cannot be pickled
            raise EvaluatorError(
                f"{who}: a batch could not be sent to or received from a worker process "
                f"({_quote(exc)}); use --executor serial to run without worker processes"
            ) from None

    def close(self) -> None:
        """Shut the pool down; workers still playing (the run was interrupted) are killed."""
        if any(not f.done() for f in self._futures):
            for process in list((getattr(self._pool, "_processes", None) or {}).values()):
                with contextlib.suppress(Exception):
                    process.kill()
        self._pool.shutdown(wait=True, cancel_futures=True)
        self._futures = []

    def __enter__(self) -> ProcessExecutor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
