"""Which generations a run has: the one mechanism behind GAME and its one-sided baselines.

A run is a sequence of generations, numbered from 0, each a row of the run store's
``generations`` table. A generation either

- **makes opponents** (``evolve`` false): ``n_task`` random genomes of its side, or the list
  the search space names for ``init_tasks`` (:meth:`SearchSpace.named_genomes`), stored as
  its tasks; no search, no elites, no tournament, phase ``done`` at once (generation 0 of
  every run); or
- **evolves** its side with MTMB-ME (:mod:`game.search`) against the tasks of the generation
  just before it, spending ``budget`` new evaluations, then selects its tasks and plays its
  tournament against those opponents. It bootstraps from the previous generation's tournament
  only when that generation evolved too (and the ``bootstrap`` setting is on).

The core key ``sides`` picks the sequence (configuration, not a code path per variant):

==============  ==============================================================================
``alternate``   GAME: 0 makes Blue opponents; 1..n_gen evolve Red, Blue, Red, ... each with
                ``budget`` (the paper's Algorithm 1).
``each-once``   the one-sided baselines (presets ``mtmb-me``, and ``me`` with one task): 0
                makes Blue opponents, 1 evolves Red against them, 2 makes Red opponents, 3
                evolves Blue against them. Each evolved generation spends
                ``n_gen * budget // 2`` evaluations (at least 1), so ``n_gen`` and ``budget``
                keep their meaning, those of the GAME run it is compared with: both runs spend
                the same total (an odd ``n_gen * budget`` leaves one evaluation unspent).
                Blue never meets Red's evolved tasks, and neither side bootstraps.
``red``         the Red half of ``each-once`` alone: generations 0 and 1.
``blue``        the Blue half alone: 0 makes Red opponents, 1 evolves Blue against them.
==============  ==============================================================================

Seeds come from the generation number (``SeedSequence(seed, spawn_key=(generation, ...))``),
so the Red half of ``each-once`` is exactly the ``red`` run (the ``blue`` run's generations are
numbered 0 and 1, so it is a Blue baseline of its own, not the same draws as ``each-once``'s).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import attrs

from .model import BLUE, RED, Side


@attrs.frozen
class Step:
    """One generation of a run's schedule."""

    generation: int
    side: Side
    #: False: the generation makes opponents like generation 0 (no search)
    evolve: bool
    #: new evaluations of its search (0 when it does not evolve)
    budget: int = 0
    #: whether its archives are bootstrapped with the previous generation's tournament
    bootstrap: bool = False


def _core(config: Any) -> Mapping[str, Any]:
    return config.core if hasattr(config, "core") else config


def side_budget(config: Any) -> int:
    """The budget of each evolved side under the one-sided schedules: the GAME run's total
    ``n_gen * budget`` split evenly between the two sides (rounded down, at least 1)."""
    core = _core(config)
    return max(1, core["n_gen"] * core["budget"] // 2)


def schedule(config: Any) -> list[Step]:
    """The generations of a run (a :class:`~game.config.RunConfig` or its core settings)."""
    core = _core(config)
    sides = core.get("sides", "alternate")
    if sides == "alternate":
        return [Step(0, BLUE, False)] + [
            Step(g, RED if g % 2 else BLUE, True, core["budget"],
                 bool(core["bootstrap"]) and g >= 2)
            for g in range(1, core["n_gen"] + 1)
        ]
    budget = side_budget(core)
    red = [Step(0, BLUE, False), Step(1, RED, True, budget)]
    if sides == "red":
        return red
    if sides == "blue":
        return [Step(0, RED, False), Step(1, BLUE, True, budget)]
    if sides == "each-once":
        return [*red, Step(2, RED, False), Step(3, BLUE, True, budget)]
    raise ValueError(f"unknown sides {sides!r}")


def evolved_generations(config: Any) -> list[int]:
    """The generations that evolve a side (what the analysis measures by default)."""
    return [s.generation for s in schedule(config) if s.evolve]


def last_generation(config: Any) -> int:
    """The number of the run's last generation."""
    return schedule(config)[-1].generation


def default_generations(config: Any) -> list[int]:
    """The generations an analysis takes by default: every evolved one, when they hold both
    sides; else (one evolved side: ``n_gen = 1``, ``sides = red|blue``) also the opponents
    it was evolved against, so that the tournament has both sides."""
    steps = schedule(config)
    evolved = [s for s in steps if s.evolve]
    if len({s.side for s in evolved}) == 2:
        return [s.generation for s in evolved]
    return sorted({g for s in evolved for g in (s.generation - 1, s.generation)})
