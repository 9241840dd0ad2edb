"""The VEM's robustness to the number of frames: how much the task selection changes when the
behaviours come from fewer (or more) frames of each duel.

The paper (Wrestling, "VEM's robustness to the number of frames") "picked one final archive
from GAME [...], recomputes the behaviors for different numbers of frames [...], and applied
the elites selection process [...], and evaluate the overlap of the set of 50 selected elites
compared to 50 elites used in the main comparison. As a sanity check, we also evaluate this
overlap for randomly sampled behaviors. Because the selection process (h) uses k-means, which
is stochastic, we performed 20 replications." Its figure draws the median and the first and
third quartiles over the replications.

Here, for any descriptor with a ``frames`` option (``clip``, ``efficientnet-lite0``,
``pixels``):

1. the archive is a generation's final elites (default: the run's last evolved generation),
   each with the task it was evaluated against (that generation's opponents, the previous
   generation's tasks);
2. each elite's duel against its task is replayed once with the run's settings and duel seed
   on the report's executor, its frames rendered at every timestep any of the frame counts
   reads (:func:`game.components.frame_timesteps`), and described by the run's descriptor
   built with ``frames = N`` for each N, from exactly the frames it reads (so the run's own N
   reproduces the stored behaviours: :attr:`FrameRobustness.max_abs_difference`);
3. the run's task selection (:func:`game.coevolution.select_tasks`, the code the run used:
   K-means into ``n_task`` clusters, the fittest elite of each) is applied to each N's
   behaviours with K-means seeds ``seed .. seed + replications - 1``;
4. :func:`overlap`: the share of the run's own tasks of that generation (the selection the
   run made, "the elites used in the main comparison") that the new selection also picks;
5. the sanity check: the same selection on random behaviours (:func:`random_behaviours`) of
   the same elites, one draw per replication.

With the run's own N and the run's own K-means seed the selection is the run's
(:attr:`FrameRobustness.own_seed_overlap` is 1 when the replay reproduces the stored
behaviours); other seeds show how much K-means alone changes it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import attrs
import numpy as np

from ..analysis.tournament import run_config
from ..archives.base import Elites
from ..coevolution import select_tasks
from ..components import describe_valid, frame_timesteps, side_part
from ..config import build
from ..errors import AnalysisError
from ..evaluation import executor_for
from ..executors import screened
from ..model import RED, Matchup, other
from ..plugins import registry
from ..search import KMEANS
from ..store import RunStore
from .context import StudyContext, StudyRun

#: duels replayed (and their frames held) at once
CHUNK = 64


def overlap(selected: Sequence[int], reference: Sequence[int]) -> float:
    """The share of ``reference`` (distinct ids) that ``selected`` also holds:
    ``|selected ∩ reference| / |reference|`` (NaN for an empty reference)."""
    ref = set(int(i) for i in reference)
    if not ref:
        return float("nan")
    return len(ref & set(int(i) for i in selected)) / len(ref)


def random_behaviours(rng: np.random.Generator, n: int, dim: int, metric: str) -> np.ndarray:
    """``(n, dim)`` float32 random behaviours: standard normal under cosine (directions
    uniform on the sphere, what cosine compares), uniform in [0, 1) otherwise."""
    if metric == "cosine":
        return rng.standard_normal((n, dim)).astype(np.float32)
    return rng.random((n, dim)).astype(np.float32)


def selection_overlaps(elites: Elites, behaviour: np.ndarray, reference: Sequence[int],
                       n_task: int, metric: str, fitness: str, seeds: Sequence[int]
                       ) -> list[float]:
    """Steps 3-4: for each K-means seed, the run's task selection on ``elites`` with their
    behaviours replaced by ``behaviour`` ``(N, dim)``, and its :func:`overlap` with
    ``reference``."""
    if len(behaviour) != len(elites):
        raise ValueError(f"{len(behaviour)} behaviours for {len(elites)} elites")
    chosen = attrs.evolve(elites, behaviour=np.asarray(behaviour, dtype=np.float32))
    return [overlap(select_tasks(chosen, n_task, metric, fitness, int(s))[0], reference)
            for s in seeds]


def kmeans_seed(seed: int, generation: int) -> int:
    """The K-means seed a run of seed ``seed`` selected ``generation``'s tasks with."""
    return int(np.random.SeedSequence(seed, spawn_key=(generation, KMEANS)).generate_state(1)[0])


@attrs.frozen
class FrameRobustness:
    """The overlaps of :func:`frame_robustness`.

    Attributes:
        generation: the archive's generation; ``side`` the side it evolved.
        frames: the frame counts, as given; ``own`` the run's.
        n_elites: elites in the archive (replayed and described); ``n_task`` the tasks the
            run selected from them (the reference).
        seeds: the K-means seeds of the replications.
        overlaps: per frame count, one overlap per replication.
        random: the random behaviours' overlap, one per replication.
        own_seed_overlap: the overlap with the run's own frame count and K-means seed (1
            when the replay reproduces the run's selection); None when ``own`` is not among
            ``frames``.
        max_abs_difference: the largest difference between the replayed behaviours at the
            run's own frame count and the stored ones (0 for a deterministic descriptor);
            None when ``own`` is not among ``frames``.
    """

    generation: int
    side: str
    frames: tuple[int, ...]
    own: int
    n_elites: int
    n_task: int
    seeds: tuple[int, ...]
    overlaps: dict[int, tuple[float, ...]]
    random: tuple[float, ...]
    own_seed_overlap: float | None
    max_abs_difference: float | None

    def to_json(self) -> dict[str, Any]:
        data = attrs.asdict(self)
        data["overlaps"] = {str(n): list(v) for n, v in self.overlaps.items()}
        return data

    @staticmethod
    def from_json(data: dict[str, Any]) -> FrameRobustness:
        return FrameRobustness(
            int(data["generation"]), str(data["side"]), tuple(int(n) for n in data["frames"]),
            int(data["own"]), int(data["n_elites"]), int(data["n_task"]),
            tuple(int(s) for s in data["seeds"]),
            {int(n): tuple(float(x) for x in v) for n, v in data["overlaps"].items()},
            tuple(float(x) for x in data["random"]),
            None if data["own_seed_overlap"] is None else float(data["own_seed_overlap"]),
            None if data["max_abs_difference"] is None else float(data["max_abs_difference"]))


def quartiles(values: Sequence[float]) -> dict[str, float]:
    """The median and first and third quartiles (the paper's band) of ``values``."""
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v)]
    if not len(v):
        return {"median": float("nan"), "q1": float("nan"), "q3": float("nan"), "n": 0}
    q1, med, q3 = np.percentile(v, [25, 50, 75])
    return {"median": float(med), "q1": float(q1), "q3": float(q3), "n": int(len(v))}


def last_generation(store: RunStore) -> int:
    """The run's last generation that evolved (holds elites)."""
    gens = [r.generation for r in store.generation_rows()
            if r.generation > 0 and r.phase != "search" and store.elites(r.generation)]
    if not gens:
        raise AnalysisError("the run has no finished generation with elites")
    return max(gens)


def frame_robustness(ctx: StudyContext, run: StudyRun, *, frames: Sequence[int] = (1, 2, 3, 4, 5),
                     replications: int = 20, generation: int | None = None, seed: int = 0
                     ) -> FrameRobustness:
    """Steps 1-5 of the module docstring on one run (cached in the study's cache).

    Args:
        ctx: the study's report context (its executor plays the replays).
        run: the run whose archive is re-described.
        frames: the frame counts (each at least 1, at most the duel's steps).
        replications: K-means seeds (and random draws).
        generation: the archive's generation (default: the last that evolved).
        seed: the first K-means seed; random behaviours are drawn from it too.

    Raises:
        AnalysisError: the run's descriptor has no ``frames`` option, the generation has no
            elites, or a frame count is out of range.
    """
    store = run.store
    if store is None:
        raise AnalysisError(f"run {run.name} has no readable store")
    config = run_config(store)
    name = str(config.components["descriptor"])
    component = registry().get("descriptors", name)
    if "frames" not in component.options:
        raise AnalysisError(f"descriptor {name!r} has no frames option; the frame-count "
                            "robustness needs a VEM (clip, efficientnet-lite0 or pixels)")
    frames = tuple(int(n) for n in frames)
    if not frames or min(frames) < 1:
        raise AnalysisError(f"frame counts must be at least 1, got {list(frames)}")
    if isinstance(replications, bool) or int(replications) < 1:
        raise AnalysisError(f"replications must be at least 1, got {replications!r}")
    gen = last_generation(store) if generation is None else int(generation)
    rows = store.elites(gen)
    if not rows:
        raise AnalysisError(f"generation {gen} of run {run.name} has no elites")
    inputs = {"config": config.to_dict(), "generation": gen, "frames": list(frames),
              "replications": int(replications), "seed": int(seed),
              "elites": [r.solution_id for r in rows]}

    def compute() -> dict[str, Any]:
        return _compute(ctx, store, config, gen, frames, int(replications), int(seed)).to_json()

    value = ctx.cached(f"frame-robustness--{run.name}", inputs, compute)
    return FrameRobustness.from_json(value)


def _compute(ctx: StudyContext, store: RunStore, config: Any, gen: int,
             frames: tuple[int, ...], replications: int, seed: int) -> FrameRobustness:
    rows = store.elites(gen)
    side = next(r.side for r in store.generation_rows() if r.generation == gen)
    opponents = store.tasks(gen - 1)
    comps = build(config)
    n_steps = int(comps.evaluator.n_steps)
    if max(frames) > n_steps:
        raise AnalysisError(f"a duel has {n_steps} steps: at most {n_steps} frames, "
                            f"not {max(frames)}")
    own = int(comps.descriptor.n_frames)
    steps = {n: frame_timesteps(n_steps, n) for n in frames}
    union = sorted({s for ts in steps.values() for s in ts})
    where = {n: [union.index(s) for s in ts] for n, ts in steps.items()}
    built = {n: build(attrs.evolve(config, descriptor={**config.descriptor, "frames": n}))
             for n in frames}
    part = side_part(comps.descriptor, side)
    space = comps.search_space
    ids = sorted({r.solution_id for r in rows} | {opponents[r.task] for r in rows})
    genomes = store.decode_genomes(space, ids, what="an elite or its task")
    ctx.say(f"frame robustness: replaying {len(rows)} elites of generation {gen} with "
            f"{len(union)} frames each")
    engine = executor_for(comps.evaluator, ctx.executor, ctx.workers, renderer=comps.renderer,
                          timesteps=tuple(union),
                          evaluator_name=str(config.components["evaluator"] or ""),
                          renderer_name=str(config.components["renderer"] or ""),
                          **ctx.executor_options)
    described: dict[int, list[np.ndarray]] = {n: [] for n in frames}
    valid_all: list[np.ndarray] = []
    try:
        for start in range(0, len(rows), CHUNK):
            chunk = rows[start:start + CHUNK]
            mine = [space.express(genomes[r.solution_id], side) for r in chunk]
            theirs = [space.express(genomes[opponents[r.task]], other(side)) for r in chunk]
            matchups = [Matchup(m, t, config.duel_seed) if side == RED
                        else Matchup(t, m, config.duel_seed) for m, t in zip(mine, theirs,
                                                                              strict=True)]
            outcomes = [screened(o) for o in engine.map(matchups)]
            valid = np.array([o.valid for o in outcomes], dtype=bool)
            valid_all.append(valid)
            for n in frames:
                picked = [attrs.evolve(o, frames=np.asarray(o.frames)[where[n]]) if o.valid
                          else o for o in outcomes]
                b = describe_valid(built[n].descriptor, picked, comps.describe_chunk)
                full = np.full((len(chunk), b.shape[1]), np.nan, dtype=np.float32)
                full[valid] = b
                described[n].append(full)
    finally:
        engine.close()
    valid = np.concatenate(valid_all)
    keep = np.flatnonzero(valid)
    if not len(keep):
        raise AnalysisError(f"no duel of generation {gen}'s elites replays as valid")
    elites = Elites(
        task=np.array([r.task for r in rows], dtype=np.int64)[keep],
        cell=np.array([r.cell for r in rows], dtype=np.int64)[keep],
        solution_id=np.array([r.solution_id for r in rows], dtype=np.int64)[keep],
        fitness=np.array([r.fitness for r in rows], dtype=np.float64)[keep],
        size=np.array([r.size for r in rows], dtype=np.float64)[keep],
        behaviour=np.stack([r.behaviour for r in rows])[keep],
    )
    reference = store.tasks(gen)
    metric, fitness, n_task = comps.descriptor.metric, config.fitness, int(config.n_task)
    seeds = tuple(seed + r for r in range(replications))
    overlaps: dict[int, tuple[float, ...]] = {}
    own_seed = None
    max_diff = None
    for n in frames:
        b = np.concatenate(described[n])[keep][:, part]
        ctx.say(f"frame robustness: {n} frame(s), {replications} K-means seeds")
        overlaps[n] = tuple(selection_overlaps(elites, b, reference, n_task, metric, fitness,
                                               seeds))
        if n == own:
            max_diff = float(np.abs(b.astype(np.float64) - elites.behaviour).max())
            own_seed = selection_overlaps(elites, b, reference, n_task, metric, fitness,
                                          [kmeans_seed(config.seed, gen)])[0]
    rng = np.random.default_rng(seed)
    dim = elites.behaviour.shape[1]
    random = tuple(selection_overlaps(elites, random_behaviours(rng, len(keep), dim, metric),
                                      reference, n_task, metric, fitness, [s])[0]
                   for s in seeds)
    return FrameRobustness(gen, str(side), frames, own, int(len(keep)), len(reference), seeds,
                           overlaps, random, own_seed, max_diff)
