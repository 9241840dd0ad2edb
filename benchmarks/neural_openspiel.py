"""Duels per second of the openspiel adapter (batched MLP policies) against the bare pyspiel
loop with a uniform random policy, on the same games, side by side in one process.

The adapter plays a batch of random-genome duels in lockstep (one ``MLP.forward`` per side
per step for the whole batch, observation tensors read through an OpenSpiel observer,
legal-action masking, chance from each duel's own generator). The bare loop plays the same
number of games one after the other: ``new_initial_state``, chance outcomes drawn from their
probabilities, ``random.choice(legal_actions())``, ``returns()``; no observation is read.
Both are timed alternately, ``--repeats`` times each, and the medians compared (issue #18's
target: the adapter at >= 80 % of the bare loop).

    python benchmarks/neural_openspiel.py [--games connect_four,kuhn_poker] [--duels N]
                                          [--batch N] [--repeats R] [--hidden 32]
"""

from __future__ import annotations

import argparse
import os
import random
import statistics
import time

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import numpy as np  # noqa: E402
import pyspiel  # noqa: E402
from game.model import Matchup  # noqa: E402
from game_openspiel import Duel, games, policies  # noqa: E402


def bare(game, n: int, seed: int, observe: str = "") -> tuple[float, int]:
    """Seconds and moves for ``n`` games of uniform random play, the plain pyspiel loop;
    with ``observe`` (``"observation"`` or ``"information_state"``) the mover's tensor is
    also read before each move, through an observer as the adapter does (what any policy
    that looks at the game must pay)."""
    rng = random.Random(seed)
    observer = games.observer(game, observe) if observe else None
    moves = 0
    t = time.perf_counter()
    for _ in range(n):
        state = game.new_initial_state()
        while not state.is_terminal():
            if state.is_chance_node():
                actions, probs = zip(*state.chance_outcomes(), strict=True)
                state.apply_action(rng.choices(actions, probs)[0])
            else:
                if observer is not None:
                    observer.set_from(state, state.current_player())
                state.apply_action(rng.choice(state.legal_actions()))
                moves += 1
        state.returns()
    return time.perf_counter() - t, moves


def adapter(duel: Duel, matchups: list[Matchup], batch: int) -> tuple[float, int]:
    """Seconds and moves for the adapter to play ``matchups`` in batches of ``batch``."""
    moves = 0
    t = time.perf_counter()
    for start in range(0, len(matchups), batch):
        for o in duel.evaluate(matchups[start:start + batch]):
            moves += round(float(o.features["length"][0]) * duel.max_length * duel.rounds)
    return time.perf_counter() - t, moves


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--games", default="connect_four,tic_tac_toe,kuhn_poker,leduc_poker")
    parser.add_argument("--duels", type=int, default=1000, help="duels per timing")
    parser.add_argument("--batch", type=int, default=64, help="duels per evaluate() call")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--hidden", default="32")
    args = parser.parse_args()
    print(f"openspiel adapter vs bare pyspiel loop: {args.duels} duels per timing, batches of "
          f"{args.batch}, MLP hidden {args.hidden!r}, median of {args.repeats}; pyspiel "
          f"{pyspiel.__version__ if hasattr(pyspiel, '__version__') else '?'}, "
          f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}")
    print(f"{'game':<14} {'sampling':<8} {'bare duels/s':>13} {'adapter duels/s':>16} "
          f"{'bare moves/s':>13} {'+observe':>10} {'adapter moves/s':>16} {'ratio':>6} "
          f"{'vs +observe':>11}")
    for name in args.games.split(","):
        game = pyspiel.load_game(name)
        sampling = "sample" if "poker" in name else "greedy"
        space = policies(name, hidden=args.hidden)
        duel = Duel(name, sampling=sampling, hidden=args.hidden)
        rng = np.random.default_rng(0)
        matchups = [Matchup(space.sample(rng, "red"), space.sample(rng, "blue"), i)
                    for i in range(args.duels)]
        adapter(duel, matchups[:args.batch], args.batch)  # warm: observer, imports
        bare(game, 50, 0)
        runs: dict[str, list[tuple[float, int]]] = {"bare": [], "observe": [], "adapter": []}
        for r in range(args.repeats):
            runs["bare"].append(bare(game, args.duels, r))
            runs["observe"].append(bare(game, args.duels, r, duel.input))
            runs["adapter"].append(adapter(duel, matchups, args.batch))
        duels = {k: args.duels / statistics.median(t for t, _ in v) for k, v in runs.items()}
        moves = {k: statistics.median(m / t for t, m in v) for k, v in runs.items()}
        print(f"{name:<14} {sampling:<8} {duels['bare']:13.0f} {duels['adapter']:16.0f} "
              f"{moves['bare']:13.0f} {moves['observe']:10.0f} {moves['adapter']:16.0f} "
              f"{moves['adapter'] / moves['bare']:6.0%} "
              f"{moves['adapter'] / moves['observe']:11.0%}")
    print("ratio: the adapter's moves/s over the bare loop's (greedy networks play shorter "
          "or longer games than uniform random play, so duels/s alone misleads); "
          "'+observe': the bare loop also reading the mover's tensor. Target (issue #18): "
          "adapter >= 80 % of the bare loop")


if __name__ == "__main__":
    main()
