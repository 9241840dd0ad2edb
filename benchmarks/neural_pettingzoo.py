"""Throughput of the PettingZoo adapter (neural policies, a batch in lockstep) against the
bare PettingZoo loop with a random policy, on the same games and episode caps.

For each shipped game (connect-four: AEC, Discrete with an action mask; simple-push: parallel,
continuous Box actions) the benchmark times, in one process and interleaved (bare, adapter,
bare, ...; ``--repeats`` pairs, so both see the same load):

- **bare**: ``--duels`` episodes of the environment the adapter makes (same constructor
  arguments, same cap), one environment reused and reset with each seed, every agent's action
  ``action_space(agent).sample(mask)``: the loop of PettingZoo's documentation;
- **adapter**: ``Duel.evaluate`` of the same number of matchups in one batch (random MLP
  genomes of the domain's default architecture, 32 tanh units), which plays them in lockstep
  with one ``MLP.forward`` per side per step.

Networks and uniformly random moves do not make Connect Four games of the same length, so the
figure compared is environment steps per second (moves, or cycles for the parallel API), with
duels/s beside it; simple-push's episodes always last the cap (25 cycles), so there both agree.
Each figure is the median over the repeats; ``ratio`` is adapter over bare steps/s (the
issue's target: >= 80 %).

    python benchmarks/neural_pettingzoo.py [--duels 64] [--repeats 5]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np
from game import Matchup
from game_pettingzoo import Duel, policies

TARGET = 0.80
GAMES = ("connect-four", "simple-push")


def bare(duel: Duel, seeds: list[int]) -> tuple[float, int]:
    """Seconds and steps of the bare loop with random actions over ``seeds``."""
    game = duel.game
    env = game.make()
    steps = 0
    t = time.perf_counter()
    if game.environment.api == "aec":
        for s in seeds:
            env.reset(seed=s)
            for agent in game.agents:
                env.action_space(agent).seed(s)
            moves = 0
            for agent in env.agent_iter():
                obs, _, term, trunc, _ = env.last()
                if term or trunc:
                    env.step(None)
                    continue
                if moves >= game.max_steps:
                    break
                mask = obs["action_mask"] if isinstance(obs, dict) else None
                env.step(env.action_space(agent).sample(mask))
                moves += 1
            steps += moves
    else:
        for s in seeds:
            env.reset(seed=s)
            for agent in game.agents:
                env.action_space(agent).seed(s)
            cycles = 0
            while env.agents and cycles < game.max_steps:
                env.step({a: env.action_space(a).sample() for a in env.agents})
                cycles += 1
            steps += cycles
    return time.perf_counter() - t, steps


def adapter(duel: Duel, matchups: list[Matchup]) -> tuple[float, int]:
    """Seconds and steps of the adapter's batched evaluation of ``matchups``."""
    t = time.perf_counter()
    outs = duel.evaluate(matchups)
    seconds = time.perf_counter() - t
    return seconds, int(sum(len(o.trajectory["actions"]) for o in outs))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duels", type=int, default=64)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    print(f"python {platform.python_version()}, numpy {np.__version__}, "
          f"{os.cpu_count()} cores; {args.duels} duels per call, median of {args.repeats}")
    print(f"{'game':14} {'bare duels/s':>13} {'adapter duels/s':>16} {'bare steps/s':>13} "
          f"{'adapter steps/s':>16} {'ratio':>7}")
    for name in GAMES:
        duel = Duel(env=name)
        space = policies(env=name)
        rng = np.random.default_rng(0)
        seeds = list(range(args.duels))
        matchups = [Matchup(space.sample(rng, "red"), space.sample(rng, "blue"), s)
                    for s in seeds]
        adapter(duel, matchups[:4])  # warm: the environments of the pool are made
        bare(duel, seeds[:4])
        rows = {"bare": [], "adapter": []}
        for _ in range(args.repeats):
            rows["bare"].append(bare(duel, seeds))
            rows["adapter"].append(adapter(duel, matchups))
        med = {k: (statistics.median(args.duels / s for s, _ in v),
                   statistics.median(n / s for s, n in v)) for k, v in rows.items()}
        ratio = med["adapter"][1] / med["bare"][1]
        print(f"{name:14} {med['bare'][0]:13.1f} {med['adapter'][0]:16.1f} "
              f"{med['bare'][1]:13.0f} {med['adapter'][1]:16.0f} {ratio:6.0%}"
              f"{'' if ratio >= TARGET else '  (below the 80 % target)'}")


if __name__ == "__main__":
    main()
