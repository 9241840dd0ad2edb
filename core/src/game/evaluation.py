"""The evaluation step, below both the search (:mod:`game.search`) and the loop
(:mod:`game.coevolution`): make the executor of a run, play a batch of matchups on it, describe
the valid outcomes, and turn duels into the rows the store keeps.

:class:`Context` is what every phase of a run shares (config, components, store, executor,
progress, the genomes in memory); the search, the loop and the analysis's tournaments all
evaluate through :meth:`Context.play`, so a duel is played and described the same way
everywhere (non-finite fitness or behaviour, or a behaviour outside the descriptor's
``bounds``, turns an outcome invalid with that reason), whether the descriptor ran in the main
process or on the workers (core key ``describe_where``, :func:`make_executor`).
"""

from __future__ import annotations

import sys
import time
from collections.abc import Sequence
from typing import Any

import attrs
import numpy as np

from .components import axis_labels, bounds_array, describe_valid
from .config import Components, RunConfig
from .errors import ConfigError
from .executors import EvaluationJob, WorkerDescriptor, available_cpus, screened
from .model import (
    MAX_STORED_FEATURE,
    RED,
    Matchup,
    Outcome,
    Side,
    digest,
    other,
    to_jsonable,
)
from .plugins import registry
from .rows import DuelRow, SolutionRow
from .store import RunStore


class Reporter:
    """Receives progress; the CLI's shows Rich progress bars. The base class ignores it all."""

    def start_search(self, generation: int, side: Side, budget: int, capacity: int,
                     done: int) -> None:
        """A generation's search starts (``done`` evaluations already made when resuming)."""

    def update_search(self, evaluations: int, elites: int, invalid: int) -> None:
        """After each batch of the search."""

    def start_tournament(self, generation: int, total: int, done: int) -> None:
        """A tournament of ``total`` duels starts."""

    def update_tournament(self, done: int) -> None:
        """After each batch of the tournament."""

    def log(self, message: str) -> None:
        """A line worth telling the user."""


def make_executor(comps: Components, name: str = "process", workers: int | None = None,
                  **options: Any) -> Any:
    """The executor ``name`` for a run's components (its job: evaluator, renderer, frames,
    and the descriptor when it runs on the workers: :func:`describe_on_workers`).

    Raises :class:`ConfigError` (one line) for an unknown executor, an option it does not
    take, or ``describe_where = "workers"`` with a descriptor that cannot go there.
    """
    reg = registry()
    names = getattr(comps, "names", {}) or {}
    descriptor = None
    if describe_on_workers(comps, name, workers, options.get("scheduler") is not None):
        descriptor = WorkerDescriptor(reg.get("descriptors", names["descriptor"]).factory,
                                      comps.descriptor_options, names["descriptor"],
                                      built=comps.descriptor)
    return executor_for(
        comps.evaluator, name, workers,
        renderer=comps.renderer if comps.timesteps else None, timesteps=comps.timesteps,
        evaluator_name=reg.label("evaluators", names["evaluator"]) if names.get("evaluator")
        else "",
        renderer_name=reg.label("renderers", names["renderer"]) if names.get("renderer") else "",
        descriptor=descriptor, describe_chunk=getattr(comps, "describe_chunk", 16),
        descriptor_name=reg.label("descriptors", names["descriptor"]) if descriptor else "",
        resources=getattr(comps, "describe_resources", ""),
        **options,
    )


def describe_on_workers(comps: Components, executor: str, workers: int | None,
                        scheduler: bool = False) -> bool:
    """Whether the run's descriptor runs on the executor's workers (core key
    ``describe_where``): ``main`` never; ``workers`` always (a one-line :class:`ConfigError`
    when the descriptor declares ``workers_ok = False`` or its factory cannot be sent to a
    worker); ``auto`` when both allow it, the descriptor reads frames (``n_frames > 0``: a
    descriptor of features gains nothing there, and batches cut at ``describe_chunk`` would
    only leave workers idle), and the executor has more than one worker (not ``serial``,
    and ``--workers``, or else the cores this process may use, above 1; with
    ``--scheduler`` the cluster is taken to have several).
    """
    where = getattr(comps, "describe_where", "main")
    names = getattr(comps, "names", {}) or {}
    if where == "main" or not names.get("descriptor"):
        return False
    if where == "auto" and (executor == "serial" or not getattr(comps.descriptor, "n_frames", 0)
                            or (not scheduler and (workers or available_cpus()) <= 1)):
        return False
    reason = None
    if not getattr(comps.descriptor, "workers_ok", True):
        reason = "it declares workers_ok = False"
    else:
        factory = registry().get("descriptors", names["descriptor"]).factory
        if not by_reference(factory):
            reason = (f"its factory {getattr(factory, '__qualname__', factory)!r} is not a "
                      "module-level function or class, so a worker cannot import it")
    if reason is None:
        return True
    if where == "auto":
        return False
    raise ConfigError(f"describe_where is workers, but descriptor {names['descriptor']!r} "
                      f"cannot run on the workers: {reason}; use describe_where=main or auto")


def by_reference(obj: Any) -> bool:
    """Whether ``obj`` can be sent to a worker by name, as pickle sends a function or class:
    its module's attribute of its qualified name is ``obj`` (not a lambda or a local one)."""
    module = sys.modules.get(getattr(obj, "__module__", None) or "")
    target: Any = module
    for part in str(getattr(obj, "__qualname__", "<none>")).split("."):
        target = getattr(target, part, None)
    return module is not None and target is obj


def executor_for(evaluator: Any, name: str = "process", workers: int | None = None, *,
                 renderer: Any = None, timesteps: Sequence[int] = (), evaluator_name: str = "",
                 renderer_name: str = "", descriptor: WorkerDescriptor | None = None,
                 describe_chunk: int = 16, descriptor_name: str = "", resources: str = "",
                 **options: Any) -> Any:
    """A registered executor (``serial``, ``process``, ``dask`` or a plugin's) that plays
    matchups with ``evaluator``: ``executor.map(matchups) -> outcomes``; close it when done.

    ``renderer`` and ``timesteps`` attach frames to valid outcomes (for a VEM descriptor);
    with ``descriptor`` the workers describe the valid outcomes in chunks of
    ``describe_chunk`` duels and return their behaviours instead of frames
    (:class:`~game.executors.EvaluationJob`; ``resources``: the Dask worker resource those
    tasks need). ``evaluator_name``/``renderer_name``/``descriptor_name`` are how its errors
    name the components. Raises :class:`~game.errors.UnknownComponent` for an unknown
    executor name and :class:`ConfigError` (one line) for an option it does not take.
    """
    factory = registry().get("executors", name).factory
    job = EvaluationJob(evaluator, renderer, tuple(timesteps), evaluator_name=evaluator_name,
                        renderer_name=renderer_name, descriptor=descriptor,
                        describe_chunk=int(describe_chunk), descriptor_name=descriptor_name,
                        resources=resources)
    try:
        return factory(job=job, workers=workers, **options)
    except TypeError as exc:
        flags = {"timeout": "scheduler-timeout"}  # the command line's names of the options
        given = ", ".join(f"--{flags.get(k, k.replace('_', '-'))}" for k in options)
        given = given or "these options"
        raise ConfigError(f"executor {name!r} does not take {given} ({exc})") from None


@attrs.define
class Context:
    """What every phase of a run shares."""

    config: RunConfig
    comps: Components
    store: RunStore
    executor: Any
    reporter: Reporter
    genomes: dict[int, Any] = attrs.field(factory=dict)
    next_id: int = 0

    def seed_sequence(self, generation: int, component: int) -> np.random.SeedSequence:
        """The seed sequence of one component of one generation."""
        return np.random.SeedSequence(self.config.seed, spawn_key=(generation, component))

    def solution_row(self, sid: int, side: Side, generation: int, genome: Any,
                     parents: Sequence[int]) -> SolutionRow:
        """The stored form of a solution (its genome serialised by the search space)."""
        space = self.comps.search_space
        data = space.to_json(genome)
        return SolutionRow(int(sid), side, int(generation), data,
                           tuple(int(p) for p in parents), float(space.size(genome)),
                           digest(data))

    def play(self, side: Side, candidates: Sequence[Any], opponents: Sequence[Any],
             timings: dict[str, float]) -> tuple[list[Outcome], np.ndarray, np.ndarray]:
        """Play ``candidates`` (of ``side``) against ``opponents``, pairwise.

        Returns:
            outcomes (n,), valid mask (n,) bool, and behaviours ``(n_valid, dim)`` float32
            of the valid outcomes. Outcomes with a non-finite fitness or behaviour, or a
            behaviour outside the descriptor's ``bounds``, are turned invalid with that reason
            (:func:`checked_behaviours`; clipped instead under ``out_of_bounds="clip"``).
        """
        space, descriptor = self.comps.search_space, self.comps.descriptor
        seed = self.config.duel_seed
        mine = [space.express(g, side) for g in candidates]
        theirs = [space.express(g, other(side)) for g in opponents]
        pairs = zip(mine, theirs, strict=True) if side == RED else zip(theirs, mine, strict=True)
        matchups = [Matchup(r, b, seed) for r, b in pairs]
        t0 = time.perf_counter()
        outcomes = self.executor.map(matchups)
        t1 = time.perf_counter()
        timings["evaluate"] = timings.get("evaluate", 0.0) + t1 - t0
        outcomes = [screened(o) for o in outcomes]
        valid = np.array([o.valid for o in outcomes], dtype=bool)
        idx = np.flatnonzero(valid)
        behaviours = np.zeros((0, descriptor.dim), dtype=np.float32)
        if len(idx):
            if all(outcomes[i].behaviour is not None for i in idx):  # described on the workers
                behaviours = np.asarray([outcomes[i].behaviour for i in idx], dtype=np.float32)
                if behaviours.shape != (len(idx), descriptor.dim):
                    raise ValueError(
                        f"descriptor returned behaviours of shape {behaviours.shape}, expected "
                        f"{(len(idx), descriptor.dim)}"
                    )
            else:
                behaviours = describe_valid(descriptor, outcomes, self.comps.describe_chunk)
            behaviours, reasons = checked_behaviours(descriptor, behaviours)
            bad = np.array([r is not None for r in reasons], dtype=bool)
            if bad.any():
                for i, reason in zip(idx[bad], [r for r in reasons if r is not None],
                                     strict=True):
                    outcomes[i] = Outcome.invalid(reason)
                valid[idx[bad]] = False
                behaviours = behaviours[~bad]
        timings["describe"] = timings.get("describe", 0.0) + time.perf_counter() - t1
        # frames and behaviours are transient: drop them so they are not kept alive by the
        # caller (the behaviours are returned checked)
        outcomes = [attrs.evolve(o, frames=None, behaviour=None)
                    if o.frames is not None or o.behaviour is not None else o for o in outcomes]
        return outcomes, valid, behaviours


def checked_behaviours(descriptor: Any, behaviours: np.ndarray
                       ) -> tuple[np.ndarray, list[str | None]]:
    """The behaviours ``(n, dim)`` float32 a descriptor made, checked: the same behaviours
    (clipped into the bounds under ``out_of_bounds="clip"``, a copy) and, for each, why it
    makes its duel invalid, None where it does not.

    A non-finite number: ``"non-finite behaviour"``. Outside the descriptor's ``bounds``
    (compared in float32, so a bound and a behaviour equal to it as float32 numbers agree):
    ``"behaviour 1.7 outside [0, 1] in dimension 'mean mana'"`` (its first such dimension).
    """
    finite = np.isfinite(behaviours).all(axis=1)
    reasons: list[str | None] = [None if ok else "non-finite behaviour" for ok in finite]
    bounds = bounds_array(descriptor)
    if bounds is None or not len(behaviours):
        return behaviours, reasons
    lo, hi = bounds[:, 0].astype(np.float32), bounds[:, 1].astype(np.float32)
    if getattr(descriptor, "out_of_bounds", "invalid") == "clip":
        return np.clip(behaviours, lo, hi).astype(np.float32), reasons
    outside = ((behaviours < lo) | (behaviours > hi)) & finite[:, None]
    if outside.any():
        labels = axis_labels(descriptor)
        for i in np.flatnonzero(outside.any(axis=1)):
            d = int(np.argmax(outside[i]))
            reasons[i] = (f"behaviour {float(behaviours[i, d]):.4g} outside "
                          f"[{bounds[d, 0]:g}, {bounds[d, 1]:g}] in dimension {labels[d]!r}")
    return behaviours, reasons


def stored_features(features: Any) -> dict[str, Any]:
    """The features a duel row stores: every feature of at most :data:`MAX_STORED_FEATURE`
    numbers, as JSON data (longer ones, e.g. trajectories, are left out)."""
    small = {}
    for key, value in features.items():
        if np.size(value) <= MAX_STORED_FEATURE:
            small[key] = to_jsonable(value)
    return small


def duel_rows(pairs: Sequence[tuple[int, int]], outcomes: Sequence[Outcome], valid: np.ndarray,
              behaviours: np.ndarray) -> list[DuelRow]:
    """The stored form of played duels, one per ``(red_id, blue_id)`` pair, in order.

    ``valid`` and ``behaviours`` are :meth:`Context.play`'s: the behaviour of the k-th valid
    outcome is ``behaviours[k]`` (``(dim,)`` float32); an invalid duel has none.
    """
    rows: list[DuelRow] = []
    k = 0
    for n, ((red, blue), o) in enumerate(zip(pairs, outcomes, strict=True)):
        behaviour = None
        if valid[n]:
            behaviour = behaviours[k]
            k += 1
        rows.append(DuelRow(int(red), int(blue), float(o.fitness_red), float(o.fitness_blue),
                            bool(valid[n]), o.reason, stored_features(o.features), behaviour))
    return rows
