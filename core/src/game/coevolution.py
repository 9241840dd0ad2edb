"""The GAME generation loop (Algorithm 1 of the paper), task selection, and tournaments.

The generations come from :func:`game.schedule.schedule` (the core key ``sides``): GAME
alternates (``sides = alternate``, below); the one-sided baselines MTMB-ME and ME
(``sides = each-once``) evolve Red once against generation 0's opponents (1.), then make Red
opponents the same way (generation 2) and evolve Blue once against them (generation 3), each
side with ``n_gen * budget // 2`` evaluations and no bootstrap (steps 2 to 4 apply to both).

1. Generation 0: ``n_task`` random Blue solutions are the first tasks (step a), or the list of
   genomes the search space names for the ``init_tasks`` setting (a fixed opponent). A
   generation that makes opponents has phase ``done`` at once: no search, no elites, no
   tournament.
2. Generations 1..n_gen alternate sides, Red first (step b). Each runs MTMB-ME
   (:mod:`game.search`) against the previous generation's tasks (steps c to g), bootstrapped
   from the previous generation's tournament when that generation evolved too.
3. Task selection (step h): the elites of all archives are aggregated, their behaviours
   clustered by K-means (scikit-learn, seeded from the run seed; unit-normalised first for
   the cosine metric) into ``n_task`` clusters, and the fittest elite of each cluster becomes a
   task. Fittest means highest fitness, then (``fitness = mo``) smaller size, then lower
   solution id; under ``fitness = diversity`` fitness is not read: the elite closest to the
   cluster's centroid. A solution already chosen is skipped. When a cluster comes out empty, or
   holds only chosen solutions, the task set is filled back up to ``n_task`` from the best
   remaining elites, and the log says so; only when there are fewer distinct elites than
   ``n_task`` does the next generation run with fewer tasks (logged too).
4. Tournament (step i): every new task against every previous task (``n_task²`` duels, not
   counted in the budget), stored, and used to bootstrap the next generation.

Every phase checkpoints into the run store, so ``game run --resume`` continues a killed run
and ends with exactly the result of an uninterrupted one.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np

from .config import Components, RunConfig, build
from .errors import RunError
from .evaluation import Context, Reporter, duel_rows, make_executor
from .model import BLUE, RED, Side
from .plugins import registry
from .schedule import schedule
from .search import INIT, KMEANS, GenerationSearch
from .store import RunStore


def select_tasks(elites: Any, n_task: int, metric: str, fitness: str,
                 seed: int) -> tuple[list[int], list[str]]:
    """Step h: K-means over the elites' behaviours, the fittest elite of each cluster.

    Under ``fitness = "diversity"`` fitness is never read (the paper's "do not use fitness",
    as the reference does): each cluster's task is the elite closest to the cluster's
    centroid (Euclidean, in the clustering space: unit-normalised under cosine; ties: lower
    solution id), and the fill-up takes the remaining elites closest to their nearest
    centroid. The reference picks the best ``[fitness, -size]`` even under SO; here SO ranks
    by fitness then solution id (size only breaks ties under MO).

    Args:
        elites: an archive's ``Elites`` (arrays ``solution_id``, ``fitness``, ``size``,
            ``behaviour (N, dim)``).
        n_task: how many tasks to select.
        metric: "cosine" (behaviours are unit-normalised before clustering) or "euclidean".
        fitness: the fitness mode ("mo" breaks fitness ties by smaller size; "diversity"
            ranks by distance to the centroid instead of fitness).
        seed: the K-means seed.

    Returns:
        The selected solution ids (distinct, at most ``n_task``) and log messages.
    """

    n = len(elites.solution_id)
    messages: list[str] = []
    if n == 0:
        return [], ["no elites: no tasks could be selected"]
    x = np.asarray(elites.behaviour, dtype=np.float64)
    if metric == "cosine":
        x = x / np.maximum(np.linalg.norm(x, axis=1, keepdims=True), 1e-12)
    from sklearn.cluster import KMeans  # heavy: imported on first use
    from sklearn.exceptions import ConvergenceWarning

    k = min(n_task, n)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        km = KMeans(n_clusters=k, random_state=seed, n_init=1).fit(x)
    labels = km.labels_
    if fitness == "diversity":
        # never fitness: closest to its cluster's centroid first (the centroid nearest to it,
        # Euclidean in the clustering space), then lower solution id
        near = np.linalg.norm(x - km.cluster_centers_[labels], axis=1)
        order = np.lexsort((elites.solution_id, near))
    else:
        # fittest first: higher fitness, then (mo) smaller size, then lower solution id
        size_key = elites.size if fitness == "mo" else np.zeros(n)
        order = np.lexsort((elites.solution_id, size_key, -elites.fitness))
    rank = np.empty(n, dtype=np.int64)
    rank[order] = np.arange(n)
    chosen: list[int] = []
    taken: set[int] = set()
    empty = 0
    for cluster in range(k):
        members = np.flatnonzero(labels == cluster)
        members = members[np.argsort(rank[members])]
        pick = next((int(elites.solution_id[m]) for m in members
                     if int(elites.solution_id[m]) not in taken), None)
        if pick is None:
            empty += 1
            continue
        chosen.append(pick)
        taken.add(pick)
    if empty or len(chosen) < n_task:
        before = len(chosen)
        for m in order:
            if len(chosen) >= n_task:
                break
            sid = int(elites.solution_id[m])
            if sid not in taken:
                chosen.append(sid)
                taken.add(sid)
        if empty:
            messages.append(f"{empty} of {k} K-means clusters were empty or held only chosen "
                            "solutions")
        if len(chosen) > before:
            best = ("remaining elites closest to a centroid" if fitness == "diversity"
                    else "best remaining elites")
            messages.append(f"filled the task set with {len(chosen) - before} {best}")
        if len(chosen) < n_task:
            messages.append(f"only {len(chosen)} distinct elites: the next generation has "
                            f"{len(chosen)} tasks instead of {n_task}")
    return chosen, messages


def side_of(generation: int) -> Side:
    """The side that evolves in ``generation`` (generation 0 holds the random Blue tasks)."""
    return BLUE if generation % 2 == 0 else RED


class Game:
    """One GAME run over a run store: starts it, or resumes it where it stopped.

    ``executor`` is a registered executor name (made with ``workers`` and
    ``executor_options`` when the run starts) or an executor object made by
    :func:`make_executor`; either way the run closes it when it ends.
    """

    def __init__(self, config: RunConfig, store: RunStore, *, executor: Any = "process",
                 workers: int | None = None, reporter: Reporter | None = None,
                 comps: Components | None = None, executor_options: dict[str, Any] | None = None):
        self.config = config
        self.store = store
        self.executor = executor
        self.workers = workers
        self.executor_options = dict(executor_options or {})
        self.reporter = reporter or Reporter()
        self.comps = comps or build(config)
        if isinstance(executor, str):
            registry().get("executors", executor)  # unknown names fail before anything runs

    def run(self) -> None:
        """Run every remaining phase of every generation."""
        executor = self.executor
        if isinstance(executor, str):
            executor = make_executor(self.comps, executor, self.workers, **self.executor_options)
        try:
            ctx = Context(self.config, self.comps, self.store, executor, self.reporter)
            self._run(ctx)
        finally:
            executor.close()

    def _load_genomes(self, ctx: Context, ids: Sequence[int]) -> None:
        space = ctx.comps.search_space
        missing = [i for i in ids if i not in ctx.genomes]
        ctx.genomes.update(self.store.decode_genomes(space, missing, what="a task"))

    def _run(self, ctx: Context) -> None:
        cfg, store = self.config, self.store
        rows = {r.generation: r for r in store.generation_rows()}
        try:
            ctx.next_id = store.meta("next_id")
        except KeyError:
            ctx.next_id = 0
        for step in schedule(cfg):
            generation, side = step.generation, step.side
            row = rows.get(generation)
            if row is not None and row.phase == "done":
                continue
            if not step.evolve:
                self._opponents(ctx, generation, side)
                continue
            previous = store.tasks(generation - 1)
            if not previous:
                raise RunError(
                    f"generation {generation - 1} produced no valid elites, so no tasks for "
                    "the next one; see its invalid outcomes with `game show`"
                )
            # genomes every phase may need: tasks of the last two generations
            self._load_genomes(ctx, previous)
            if generation >= 2:
                self._load_genomes(ctx, store.tasks(generation - 2))
            if row is None or row.phase == "search":
                if row is not None:  # resuming inside the search: its solutions so far
                    space = ctx.comps.search_space
                    for sid, genome in store.decode_genomes(space,
                                                            generation=generation).items():
                        ctx.genomes.setdefault(sid, genome)
                search = GenerationSearch(ctx, generation, side, previous,
                                          budget=step.budget, bootstrap=step.bootstrap)
                elites = search.run()
                seed = int(ctx.seed_sequence(generation, KMEANS).generate_state(1)[0])
                tasks, messages = select_tasks(elites, cfg.n_task, ctx.comps.descriptor.metric,
                                               cfg.fitness, seed)
                search.finish(elites, tasks, messages)
            self._tournament(ctx, generation, side, store.tasks(generation), previous)
            # keep only what later generations can need
            keep = set(store.tasks(generation)) | set(previous)
            ctx.genomes = {k: v for k, v in ctx.genomes.items() if k in keep}
        store.set_meta("status", "done")

    def _opponents(self, ctx: Context, generation: int, side: Side) -> None:
        """A generation that makes opponents of ``side`` like generation 0's (step a): ``n_task``
        random genomes, or the ``init_tasks`` list the search space names; stored as its
        tasks (no parents), with no search and no tournament."""
        cfg = self.config
        rng = np.random.default_rng(ctx.seed_sequence(generation, INIT))
        space = ctx.comps.search_space
        if cfg.init_tasks == "random":
            genomes = [space.sample(rng, side) for _ in range(cfg.n_task)]
        else:  # checked by config.build
            genomes = list(space.named_genomes(side)[cfg.init_tasks])
        ids = list(range(ctx.next_id, ctx.next_id + len(genomes)))
        ctx.genomes.update(zip(ids, genomes, strict=True))
        ctx.next_id += len(genomes)
        self.store.initial_tasks(
            side, [ctx.solution_row(i, side, generation, g, ()) for i, g in zip(ids, genomes,
                                                                                 strict=True)],
            ids, ctx.next_id, generation=generation,
        )

    def _tournament(self, ctx: Context, generation: int, side: Side, new: list[int],
                    previous: list[int]) -> None:
        """Step i: every new task (of ``side``) against every previous task, stored in batches."""
        store = self.store
        self._load_genomes(ctx, new)
        pairs = [(i, j) for i in new for j in previous]
        done = store.tournament_count(generation)
        self.reporter.start_tournament(generation, len(pairs), done)
        timings: dict[str, float] = {}
        chunk = max(ctx.config.batch_size, 4 * getattr(ctx.executor, "workers", 1))
        t_start = time.perf_counter()
        for start in range(done, len(pairs), chunk):
            batch = pairs[start : start + chunk]
            outcomes, valid, behaviours = ctx.play(
                side, [ctx.genomes[i] for i, _ in batch], [ctx.genomes[j] for _, j in batch],
                timings,
            )
            ordered = [(mine, theirs) if side == RED else (theirs, mine) for mine, theirs in batch]
            store.add_duels(generation, duel_rows(ordered, outcomes, valid, behaviours),
                            start=start)
            self.reporter.update_tournament(start + len(batch))
        timings["tournament"] = time.perf_counter() - t_start
        store.finish_generation(generation, {f"tournament_{k}" if k != "tournament" else k:
                                             round(v, 6) for k, v in timings.items()})
