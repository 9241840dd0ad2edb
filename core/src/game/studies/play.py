"""Duels a study's report plays beyond each run's own analysis: joint round-robins between
solutions of several runs, and solutions against fixed opponents (a starting deck).

Every duel is played with one reference run's settings and duel seed (duels are
deterministic: the same pairs give the same numbers), on the report's executor, and the
result is cached by :meth:`~game.studies.context.StudyContext.cached`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import attrs
import numpy as np

from ..analysis.elo import elo_ratings
from ..analysis.tournament import run_config, sides
from ..config import build
from ..evaluation import Reporter, executor_for
from ..executors import screened
from ..model import BLUE, RED, Matchup
from ..plugins import registry
from .context import StudyContext, StudyRun

#: duels per call of the executor
CHUNK = 256


@attrs.frozen
class Duels:
    """Red-versus-Blue duels, pairwise.

    Attributes:
        fitness_red, fitness_blue: ``(n,)`` (NaN where invalid).
        valid: ``(n,)`` bool.
        score: ``(n,)`` Red's score in [0, 1] by the domain's mapping (NaN where invalid).
    """

    fitness_red: np.ndarray
    fitness_blue: np.ndarray
    valid: np.ndarray
    score: np.ndarray


@attrs.frozen
class RoundRobin:
    """Every Red pick against every Blue pick.

    Attributes:
        red, blue: the picks, as (run name, solution id).
        duels: ``(R, B)`` matrices (fields as :class:`Duels`).
        elo_red, elo_blue: each pick's Elo over the round-robin (batch Elo, mean 1500).
    """

    red: tuple[tuple[str, int], ...]
    blue: tuple[tuple[str, int], ...]
    duels: Duels
    elo_red: np.ndarray
    elo_blue: np.ndarray

    def elo_of(self, run: str) -> list[float]:
        """The Elo values of one run's picks, Red's then Blue's."""
        return ([float(v) for (r, _), v in zip(self.red, self.elo_red, strict=True) if r == run]
                + [float(v) for (r, _), v in zip(self.blue, self.elo_blue, strict=True)
                   if r == run])

    def side_elo_of(self, run: str, side: str) -> list[float]:
        """The Elo values of one run's picks of one side."""
        picks, elo = (self.red, self.elo_red) if side == RED else (self.blue, self.elo_blue)
        return [float(v) for (r, _), v in zip(picks, elo, strict=True) if r == run]


def play_pairs(ctx: StudyContext, reference: StudyRun, reds: Sequence[Any],
               blues: Sequence[Any], *, key: str, inputs: Any) -> Duels:
    """Play ``reds[i]`` against ``blues[i]`` (genomes) with ``reference``'s settings and duel
    seed, cached under ``key`` for ``inputs`` (what decides the genomes: run names and
    solution ids, or the genomes themselves)."""
    if len(reds) != len(blues):
        raise ValueError("play_pairs needs as many Red genomes as Blue ones")
    assert reference.store is not None
    config = run_config(reference.store)
    stamp = {"inputs": inputs, "config": config.to_dict(), "n": len(reds)}

    def compute() -> dict[str, list[Any]]:
        comps = build(config)
        domain = registry().get("domains", config.plugin)
        space = comps.search_space
        # the duels' fitness only: played by the evaluator, never rendered or described
        engine = executor_for(comps.evaluator, ctx.executor, ctx.workers,
                              evaluator_name=config.components["evaluator"] or "",
                              **ctx.executor_options)
        reporter = ctx.reporter or Reporter()
        out: dict[str, list[Any]] = {"fitness_red": [], "fitness_blue": [], "valid": [],
                                     "score": []}
        seed = config.duel_seed
        try:
            reporter.start_tournament(0, len(reds), 0)
            for start in range(0, len(reds), CHUNK):
                matchups = [Matchup(space.express(r, RED), space.express(b, BLUE), seed)
                            for r, b in zip(reds[start:start + CHUNK],
                                            blues[start:start + CHUNK], strict=True)]
                for o in (screened(o) for o in engine.map(matchups)):
                    out["valid"].append(bool(o.valid))
                    out["fitness_red"].append(float(o.fitness_red) if o.valid else None)
                    out["fitness_blue"].append(float(o.fitness_blue) if o.valid else None)
                    out["score"].append(float(domain.red_score(o.fitness_red, o.fitness_blue))
                                        if o.valid else None)
                reporter.update_tournament(min(len(reds), start + CHUNK))
        finally:
            engine.close()
        return out

    value = ctx.cached(key, stamp, compute)

    def arr(name: str) -> np.ndarray:
        return np.array([np.nan if v is None else v for v in value[name]], dtype=float)

    return Duels(arr("fitness_red"), arr("fitness_blue"),
                 np.array(value["valid"], dtype=bool), arr("score"))


def genomes_of(runs: Sequence[StudyRun], picks: Sequence[tuple[str, int]], space: Any
               ) -> list[Any]:
    """The genomes of ``picks`` (run name, solution id), decoded with ``space``."""
    by_name = {r.name: r for r in runs}
    wanted: dict[str, list[int]] = {}
    for run, sid in picks:
        wanted.setdefault(run, []).append(sid)
    decoded: dict[tuple[str, int], Any] = {}
    for run, ids in wanted.items():
        store = by_name[run].store
        assert store is not None
        for sid, g in store.decode_genomes(space, ids, what="a picked solution").items():
            decoded[(run, sid)] = g
    return [decoded[p] for p in picks]


def round_robin(ctx: StudyContext, runs: Sequence[StudyRun], red: Sequence[tuple[str, int]],
                blue: Sequence[tuple[str, int]], *, key: str) -> RoundRobin:
    """Every Red pick against every Blue pick (picks as (run name, solution id) of ``runs``),
    with the first run's settings; each pick's Elo over the round-robin."""
    reference = runs[0]
    assert reference.store is not None
    space = build(run_config(reference.store)).search_space
    red_g = genomes_of(runs, red, space)
    blue_g = genomes_of(runs, blue, space)
    n_b = len(blue)
    duels = play_pairs(ctx, reference, [red_g[i] for i in range(len(red)) for _ in range(n_b)],
                       [blue_g[j] for _ in range(len(red)) for j in range(n_b)], key=key,
                       inputs={"red": list(red), "blue": list(blue)})
    shape = (len(red), n_b)
    m = Duels(duels.fitness_red.reshape(shape), duels.fitness_blue.reshape(shape),
              duels.valid.reshape(shape), duels.score.reshape(shape))
    elo_red, elo_blue = elo_ratings(np.nan_to_num(m.score), mask=m.valid)
    return RoundRobin(tuple(red), tuple(blue), m, np.asarray(elo_red), np.asarray(elo_blue))


def top_tasks(run: StudyRun, side: str, k: int) -> list[int]:
    """The ``k`` best distinct tasks of one side of a run by their Elo in its own analysed
    tournament (the paper's picks: "the best 10 solutions from each side for each run")."""
    assert run.analysis is not None and run.store is not None
    a = run.analysis
    red, blue = sides(run.store, sorted({*a.generations.red, *a.generations.blue}))
    gens = red if side == RED else blue
    ids = sorted({i for ids in gens.values() for i in ids},
                 key=lambda i: (-a.ratings.get(i, -np.inf), i))
    return ids[:k]
