"""MTMB-ME: one generation of GAME (Algorithm 2 of the paper, steps c to g).

One side evolves against a fixed set of tasks (solutions of the other side). Each task owns an
archive in one multi-task archive. The generation:

1. makes the archives; bootstraps them with the previous tournament's duels (step d): the
   previous tasks of this side are inserted, with that duel's fitness and behaviour, into the
   archive of the opponent they met (unless ``bootstrap = false``); no budget is spent;
2. spends ``budget`` new evaluations (steps e to g; the one-sided baselines give each side
   the GAME run's total instead, see :mod:`game.schedule`): for each candidate a task is drawn
   uniformly; while the whole multi-task archive holds fewer than ``n_init`` elites the
   candidate is a random solution, else the variation of ``n_parents`` (two) elites drawn
   uniformly from all elites of all archives; it is evaluated against its task and inserted
   into that task's archive. Invalid outcomes count against the budget, are counted and
   reported, and are never inserted.

Batching (a departure made for parallel evaluation): candidates are made ``batch_size`` at a
time from the archive state at the start of the batch, evaluated together, then inserted in
order. ``batch_size = 1`` is the paper's strictly sequential loop. Results depend on
``batch_size`` but never on the executor or the number of workers.

Checkpoints hold the random generator's state and counters, plus the log of the inserts the
archive accepted since the generation began (bootstrap included). A rejected insert leaves an
archive unchanged (part of the archive contract), so replaying the accepted inserts in order
rebuilds the archive exactly; this costs one behaviour per accepted insert, written once,
instead of a snapshot of every centroid and elite at every checkpoint (40 MB at n_task 50,
n_cell 20, 2560-D). The log is deleted when the generation's search ends.

Randomness: one ``numpy`` Generator per generation from ``SeedSequence(seed,
spawn_key=(generation, SEARCH))`` draws tasks, random solutions, parents and variations, in
a fixed order; its state is part of every checkpoint, so a resumed generation continues the
same stream.
"""

from __future__ import annotations

import time
from collections import Counter
from typing import TYPE_CHECKING, Any

import numpy as np

from .components import archive_dim, side_behaviours
from .model import Side
from .rows import EliteRow, EvaluationRow, InsertRow, SolutionRow
from .store import StoreError, damaged

if TYPE_CHECKING:
    from .evaluation import Context

# spawn-key components of SeedSequence(seed, spawn_key=(generation, component))
INIT, SEARCH, ARCHIVE, KMEANS = 0, 1, 2, 3


class GenerationSearch:
    """Runs (or resumes) the search phase of one generation and returns its elites."""

    def __init__(self, ctx: Context, generation: int, side: Side, task_ids: list[int], *,
                 budget: int | None = None, bootstrap: bool | None = None):
        """``budget``: new evaluations (default: the ``budget`` setting); ``bootstrap``:
        whether to bootstrap from the previous generation's tournament (default: the
        ``bootstrap`` setting, from generation 2 on); :func:`game.schedule.schedule` gives
        both."""
        self.ctx = ctx
        self.generation = generation
        self.side = side
        self.task_ids = task_ids
        cfg = ctx.config
        self.budget = cfg.budget if budget is None else int(budget)
        self.do_bootstrap = (cfg.bootstrap and generation >= 2) if bootstrap is None \
            else bool(bootstrap)
        comps = ctx.comps
        self.dim = archive_dim(comps.descriptor)
        self.archive = comps.archive_factory(
            n_task=len(task_ids),
            n_cell=cfg.n_cell,
            dim=self.dim,
            metric=comps.descriptor.metric,
            fitness=cfg.fitness,
            # the run's archive seed, the same for every generation (generation 0 has no
            # archive): the CVT archive's uniform centroids are made once per run
            seed=int(ctx.seed_sequence(0, ARCHIVE).generate_state(1)[0]),
        )
        self.pending: list[SolutionRow] = []
        self.pending_evals: list[EvaluationRow] = []
        self.pending_inserts: list[InsertRow] = []

    # -- state -----------------------------------------------------------------------------

    def _state(self) -> dict[str, Any]:
        return {"rng": self.rng.bit_generator.state, **self.counters}

    def _log_inserts(self, status, task, sid, fitness, size, behaviour) -> None:
        """Remember the accepted inserts for the next checkpoint's replay log."""
        seq = self.counters["inserts"]
        for j in np.flatnonzero(status > 0):
            # a copy: a view would keep the whole batch's behaviours until the checkpoint
            self.pending_inserts.append(InsertRow(
                self.generation, seq, int(task[j]), int(sid[j]), float(fitness[j]),
                float(size[j]), np.array(behaviour[j], dtype=np.float32)))
            seq += 1
        self.counters["inserts"] = seq

    def _checkpoint(self) -> None:
        t0 = time.perf_counter()
        self.ctx.store.checkpoint(self.generation, self._state(), self.pending,
                                  self.pending_evals, self.pending_inserts)
        self.pending, self.pending_evals, self.pending_inserts = [], [], []
        self.last_checkpoint = self.counters["evaluations"]
        self.counters["timings"]["checkpoint"] += time.perf_counter() - t0

    def _start(self) -> None:
        ctx = self.ctx
        state = ctx.store.load_checkpoint(self.generation)
        self.rng = np.random.default_rng(ctx.seed_sequence(self.generation, SEARCH))
        if state is not None:
            self._replay()
            self.rng.bit_generator.state = state["rng"]
            self.counters = {k: v for k, v in state.items() if k != "rng"}
            ctx.reporter.log(
                f"generation {self.generation}: resumed at {self.counters['evaluations']} "
                "evaluations"
            )
        else:
            self.counters = {
                "evaluations": 0,
                "invalid": 0,
                "invalid_reasons": {},
                "bootstrap": 0,
                "inserts": 0,
                "next_id": ctx.next_id,
                "timings": {k: 0.0 for k in ("evaluate", "describe", "archive", "variation",
                                             "checkpoint", "search")},
            }
            self._bootstrap()
            ctx.store.begin_generation(self.generation, self.side, self._state(),
                                       self.pending_inserts)
            self.pending_inserts = []
        self.last_checkpoint = self.counters["evaluations"]

    def _replay(self) -> None:
        """Rebuild the archive from the checkpointed log of accepted inserts."""
        store = self.ctx.store
        rows = store.inserts(self.generation)
        n_task = len(self.task_ids)
        for seq, row in enumerate(rows):
            if not (0 <= row.task < n_task and len(row.behaviour) == self.dim
                    and np.isfinite([row.fitness, row.size]).all()
                    and np.isfinite(row.behaviour).all()):
                raise damaged(store.path, f"checkpointed insert {seq} of generation "
                              f"{self.generation} does not fit its archive of {n_task} tasks "
                              f"and {self.dim}-D behaviours")
        for start in range(0, len(rows), 1024):
            chunk = rows[start : start + 1024]
            status = self.archive.add(
                np.array([r.task for r in chunk], dtype=np.int64),
                np.array([r.solution_id for r in chunk], dtype=np.int64),
                np.array([r.fitness for r in chunk], dtype=np.float64),
                np.array([r.size for r in chunk], dtype=np.float64),
                np.stack([r.behaviour for r in chunk]),
            )
            if not (status > 0).all():
                raise StoreError(
                    f"{store.path}: generation {self.generation}: replaying the checkpoint "
                    "diverged (the archive rejected an insert it had accepted): the store's "
                    "insert log was changed, or the archive breaks the contract that a rejected "
                    "insert changes nothing"
                )

    def _bootstrap(self) -> None:
        """Step d: insert the previous tasks of this side with the previous tournament's duels."""
        ctx = self.ctx
        if not self.do_bootstrap:
            return
        where = {sid: i for i, sid in enumerate(self.task_ids)}
        red = self.side == "red"
        rows = [
            d for d in ctx.store.duels(self.generation - 1)
            if d.valid and d.behaviour is not None and (d.blue_id if red else d.red_id) in where
        ]
        if not rows:
            return
        space = ctx.comps.search_space
        mine = [d.red_id if red else d.blue_id for d in rows]
        args = (
            np.array([where[d.blue_id if red else d.red_id] for d in rows], dtype=np.int64),
            np.array(mine, dtype=np.int64),
            np.array([d.fitness_red if red else d.fitness_blue for d in rows], dtype=np.float64),
            np.array([space.size(ctx.genomes[sid]) for sid in mine], dtype=np.float64),
            side_behaviours(ctx.comps.descriptor,
                            np.stack([d.behaviour for d in rows]),  # type: ignore[misc]  # valid duels
                            self.side),
        )
        status = self.archive.add(*args)
        self._log_inserts(status, *args)
        self.counters["bootstrap"] = int(np.count_nonzero(status))

    # -- the loop --------------------------------------------------------------------------

    def run(self) -> Any:
        """Spend the remaining budget (checkpointing) and return the archive's final elites."""
        ctx = self.ctx
        cfg = ctx.config
        self._start()
        space, variation = ctx.comps.search_space, ctx.comps.variation
        timings = self.counters["timings"]
        tasks = [ctx.genomes[t] for t in self.task_ids]
        n_task = len(tasks)
        budget = self.budget
        ctx.reporter.start_search(self.generation, self.side, budget,
                                  n_task * cfg.n_cell, self.counters["evaluations"])
        start = time.perf_counter()
        while self.counters["evaluations"] < budget:
            t0 = time.perf_counter()
            b = min(cfg.batch_size, budget - self.counters["evaluations"])
            task_idx = self.rng.integers(n_task, size=b)
            if self.archive.num_elites < cfg.n_init:
                genomes = [space.sample(self.rng, self.side) for _ in range(b)]
                parents: list[tuple[int, ...]] = [()] * b
            else:
                ids = self.archive.elite_ids()
                picks = self.rng.integers(len(ids), size=(b, variation.n_parents))
                parents = [tuple(int(ids[p]) for p in row) for row in picks]
                genomes = [
                    variation.vary([ctx.genomes[p] for p in ps], self.rng, self.side, space)
                    for ps in parents
                ]
            first = self.counters["next_id"]
            sids = np.arange(first, first + b, dtype=np.int64)
            self.counters["next_id"] = first + b
            sizes = np.array([space.size(g) for g in genomes], dtype=np.float64)
            timings["variation"] += time.perf_counter() - t0

            outcomes, valid, behaviours = ctx.play(
                self.side, genomes, [tasks[t] for t in task_idx], timings
            )

            t0 = time.perf_counter()
            status = np.zeros(b, dtype=np.int8)
            if valid.any():
                fitness = np.array([o.fitness(self.side) for o in outcomes], dtype=np.float64)
                args = (task_idx[valid], sids[valid], fitness[valid], sizes[valid],
                        side_behaviours(ctx.comps.descriptor, behaviours, self.side))
                status[valid] = self.archive.add(*args)
                self._log_inserts(status[valid], *args)
            for j in np.flatnonzero(status > 0) if not cfg.store_all else range(b):
                sid = int(sids[j])
                ctx.genomes[sid] = genomes[j]
                self.pending.append(ctx.solution_row(sid, self.side, self.generation,
                                                     genomes[j], parents[j]))
            if cfg.store_all:
                self.pending_evals.extend(
                    EvaluationRow(self.generation, int(sids[j]), int(task_idx[j]),
                                  float(outcomes[j].fitness(self.side)), bool(valid[j]),
                                  outcomes[j].reason, int(status[j]))
                    for j in range(b)
                )
            n_invalid = int(b - valid.sum())
            if n_invalid:
                self.counters["invalid"] += n_invalid
                reasons = Counter(self.counters["invalid_reasons"])
                reasons.update(o.reason for o in outcomes if not o.valid)
                self.counters["invalid_reasons"] = dict(reasons)
            self.counters["evaluations"] += b
            timings["archive"] += time.perf_counter() - t0
            ctx.reporter.update_search(self.counters["evaluations"], self.archive.num_elites,
                                       self.counters["invalid"])
            if (self.counters["evaluations"] - self.last_checkpoint >= cfg.checkpoint_every
                    and self.counters["evaluations"] < budget):
                self._checkpoint()
        timings["search"] += time.perf_counter() - start
        self.archive.flush()  # rows the archive held back (cvt-data's) go in before reading
        ctx.next_id = self.counters["next_id"]
        return self.archive.elites()

    def finish(self, elites: Any, tasks: list[int], messages: list[str]) -> None:
        """Store the generation's elites, its selected tasks and its summary, atomically."""
        ctx = self.ctx
        stats = self.archive.stats()
        summary = {
            "num_elites": int(stats.num_elites),
            "coverage": float(stats.coverage),
            "best_fitness": None if stats.num_elites == 0 else float(stats.obj_max),
            "mean_fitness": None if stats.num_elites == 0 else float(stats.obj_mean),
            "invalid_reasons": self.counters["invalid_reasons"],
            "selection": messages,
        }
        rows = [
            EliteRow(self.generation, int(t), int(c), int(s), float(f), float(z), b)
            for t, c, s, f, z, b in zip(elites.task, elites.cell, elites.solution_id,
                                        elites.fitness, elites.size, elites.behaviour,
                                        strict=True)
        ]
        counters = {**self.counters, "summary": summary}
        counters["timings"] = {k: round(v, 6) for k, v in self.counters["timings"].items()}
        ctx.store.end_search(
            self.generation, elites=rows, tasks=tasks, solutions=self.pending,
            evaluations=self.pending_evals, counters=counters, next_id=ctx.next_id,
        )
        self.pending, self.pending_evals = [], []
        for message in messages:
            ctx.reporter.log(f"generation {self.generation}: {message}")
            ctx.store.log(self.generation, message)
