"""Hearthbreaker engine speed, one evaluation, process scaling, and worker start time.

Plays duels of random valid decks (two Trade agents, the paper's match-up Warrior against
Warlock unless told otherwise) and prints:

1. the median milliseconds per duel (CPU time of this thread, so a busy machine inflates it
   less, and wall time); target <= 3 ms. For comparison only, the figure quoted (not
   measured by this script) for the original Hearthbreaker simulator with greedy agents: ~290
   ms per duel (the project's FACTS notes, "Simulation and rendering speeds seen", December
   2026, on this kind of 2-core machine under load, +-50 %);
2. one evaluation (50 duels of one matchup, as a run evaluates a candidate), the median wall
   time of several; target <= 0.15 s;
3. the ``process`` executor on 1 and on 2 workers, the same batch of matchups, measured side
   by side in this run, wall time after the pools have started; target >= 1.7x;
4. worker start: a fresh interpreter importing the plugin and constructing the evaluator
   (what a spawned worker does), wall time, median of a few.

``--compare DIR`` measures instead the duel time and the card pool's parse time of the
installed package ("after") and of another copy of it ("before", e.g. the last commit's:
``git worktree add /tmp/hb_old HEAD`` then ``--compare
/tmp/hb_old/plugins/hearthbreaker/src/game_hearthbreaker``), side by side in this process:
``--repeats`` rounds, each timing ``--duels`` duels of each (the same decks and seeds, the
order of the two alternating from round to round so that a busy spell hurts both alike); it
prints the median over rounds of each round's median CPU ms per duel, both figures and the
ratio after / before, and checks that both played every duel alike.

    python benchmarks/hearthbreaker.py [--duels N] [--batch N] [--repeats R] [--seed S]
                                       [--red CLASS] [--blue CLASS] [--compare DIR]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")

import numpy as np  # noqa: E402
from common import process_scaling  # noqa: E402
from game.model import Matchup  # noqa: E402
from game_hearthbreaker import Duels  # noqa: E402
from game_hearthbreaker.decks import random_deck  # noqa: E402
from game_hearthbreaker.duel import play_duel  # noqa: E402


def duel_times(n: int, seed: int, red: str, blue: str) -> tuple[list[float], list[float]]:
    """CPU and wall milliseconds of ``n`` single duels of fresh random decks."""
    rng = np.random.default_rng(seed)
    cpu, wall = [], []
    for i in range(n):
        r, b = random_deck(rng, red), random_deck(rng, blue)
        w, c = time.perf_counter(), time.thread_time()
        play_duel(r, b, seed * 1_000_003 + i, i % 2 == 0)
        cpu.append((time.thread_time() - c) * 1e3)
        wall.append((time.perf_counter() - w) * 1e3)
    return cpu, wall


def evaluation_times(repeats: int, seed: int, red: str, blue: str) -> list[float]:
    """Wall seconds of ``repeats`` evaluations (50 duels each) of random matchups."""
    rng = np.random.default_rng(seed + 1)
    duels = Duels()
    out = []
    for _ in range(repeats):
        m = Matchup(random_deck(rng, red), random_deck(rng, blue), seed)
        t = time.perf_counter()
        (o,) = duels.evaluate([m])
        out.append(time.perf_counter() - t)
        assert o.valid, o.reason
    return out


def scaling(batch: int, repeats: int, seed: int, red: str, blue: str) -> dict[int, float]:
    """Best wall time of ``repeats`` maps of one batch of random matchups on 1 and 2 workers."""
    rng = np.random.default_rng(seed + 2)
    matchups = [Matchup(random_deck(rng, red), random_deck(rng, blue), seed)
                for _ in range(batch)]
    return process_scaling(Duels(), matchups, repeats)


#: the original simulator's speed as the project's FACTS notes quote it (not measured here)
HEARTHBREAKER_QUOTED = ("the original Hearthbreaker simulator (Python, greedy agents) took "
                        "~290 ms per duel (FACTS notes, December 2026, +-50 %)")

WORKER = ("import time; t = time.perf_counter(); import game_hearthbreaker as h; "
          "h.Duels(); print(time.perf_counter() - t)")


def worker_start(repeats: int) -> tuple[list[float], list[float]]:
    """Seconds a fresh interpreter takes to start, import the plugin and build the evaluator
    (whole process), and the import + construction alone (inside it)."""
    whole, inside = [], []
    for _ in range(repeats):
        t = time.perf_counter()
        out = subprocess.run([sys.executable, "-c", WORKER], capture_output=True, text=True,
                             check=True)
        whole.append(time.perf_counter() - t)
        inside.append(float(out.stdout))
    return whole, inside


def load_copy(path: str, name: str = "hb_before"):
    """The package copy in directory ``path``, imported as ``name`` (its relative imports
    resolve inside it, so it runs its own engine and card data)."""
    init = Path(path) / "__init__.py"
    spec = importlib.util.spec_from_file_location(name, init, submodule_search_locations=[path])
    if spec is None or spec.loader is None:
        raise SystemExit(f"Error: no package at {path}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _duel_round(duel, decks, n: int, seed: int, red: str, blue: str) -> tuple[list, list]:
    """CPU milliseconds of ``n`` duels of one package, and what each ended in."""
    rng = np.random.default_rng(seed)
    cpu, ends = [], []
    for i in range(n):
        r, b = decks.random_deck(rng, red), decks.random_deck(rng, blue)
        c = time.thread_time()
        g = duel.play_duel(r, b, seed * 1_000_003 + i, i % 2 == 0)
        cpu.append((time.thread_time() - c) * 1e3)
        ends.append((g.turn, [(q.hp, q.armor, len(q.board), len(q.hand)) for q in g.players]))
    return cpu, ends


def _parse_ms(cards_module, repeats: int) -> float:
    """Median milliseconds to parse the whole card pool (what an import does once)."""
    with open(cards_module.DATA, encoding="utf-8") as fh:
        data = json.load(fh)
    out = []
    for _ in range(repeats):
        t = time.perf_counter()
        cards_module.Pool(data)
        out.append((time.perf_counter() - t) * 1e3)
    return statistics.median(out)


def compare(path: str, duels: int, repeats: int, seed: int, red: str, blue: str) -> None:
    """Before (the copy at ``path``) and after (the installed package), side by side."""
    import game_hearthbreaker.cards as after_cards
    import game_hearthbreaker.decks as after_decks
    import game_hearthbreaker.duel as after_duel

    load_copy(path)
    import hb_before.cards as before_cards
    import hb_before.decks as before_decks
    import hb_before.duel as before_duel

    sides = {"before": (before_duel, before_decks), "after": (after_duel, after_decks)}
    for duel, decks in sides.values():  # warm the caches
        _duel_round(duel, decks, 5, seed + 9, red, blue)
    rounds: dict[str, list[float]] = {"before": [], "after": []}
    for k in range(repeats):
        ends = {}
        for label in (("before", "after") if k % 2 == 0 else ("after", "before")):
            cpu, ends[label] = _duel_round(*sides[label], duels, seed + k, red, blue)
            rounds[label].append(statistics.median(cpu))
        if ends["before"] != ends["after"]:
            raise SystemExit(f"Error: round {k}: the two packages played the duels differently")
    b, a = statistics.median(rounds["before"]), statistics.median(rounds["after"])
    print(f"duel, Trade vs Trade, random valid decks ({red} vs {blue}), {repeats} rounds of "
          f"{duels} duels each, median of the rounds' median CPU ms per duel:")
    print(f"  before ({path}): {b:.3f} ms   rounds: "
          + " ".join(f"{x:.3f}" for x in rounds["before"]))
    print(f"  after (installed):  {a:.3f} ms   rounds: "
          + " ".join(f"{x:.3f}" for x in rounds["after"]))
    print(f"  after / before: {a / b:.3f}; every duel ended alike in both")
    pb, pa = _parse_ms(before_cards, 15), _parse_ms(after_cards, 15)
    print(f"card pool parse (median of 15): before {pb:.1f} ms, after {pa:.1f} ms, "
          f"after / before {pa / pb:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duels", type=int, default=1000, help="single duels to time")
    parser.add_argument("--batch", type=int, default=64, help="matchups in the scaling batch")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--red", default="warrior")
    parser.add_argument("--blue", default="warlock")
    parser.add_argument("--compare", metavar="DIR",
                        help="time this copy of the package against the installed one")
    a = parser.parse_args()
    if a.compare:
        compare(a.compare, a.duels, a.repeats, a.seed, a.red, a.blue)
        return

    play_duel(random_deck(np.random.default_rng(9), a.red),
              random_deck(np.random.default_rng(8), a.blue), 0, True)  # warm the caches
    cpu, wall = duel_times(a.duels, a.seed, a.red, a.blue)
    print(f"duel, Trade vs Trade, random valid decks ({a.red} vs {a.blue}, {a.duels} duels): "
          f"median {statistics.median(cpu):.2f} ms CPU, {statistics.median(wall):.2f} ms wall "
          f"(mean {statistics.mean(wall):.2f}, p95 {np.percentile(wall, 95):.2f}); "
          "target <= 3 ms")
    print(f"  for comparison, quoted, not measured here: {HEARTHBREAKER_QUOTED}")
    ev = evaluation_times(max(a.repeats, 5), a.seed, a.red, a.blue)
    print(f"one evaluation (50 duels): median {statistics.median(ev):.3f} s wall "
          f"(min {min(ev):.3f}, max {max(ev):.3f}); target <= 0.15 s")
    s = scaling(a.batch, a.repeats, a.seed, a.red, a.blue)
    print(f"process executor, {a.batch} evaluations: 1 worker {s[1]:.2f} s, 2 workers "
          f"{s[2]:.2f} s, scaling {s[1] / s[2]:.2f}x on {os.cpu_count()} cores; target >= 1.7x")
    whole, inside = worker_start(a.repeats)
    print(f"worker start (fresh interpreter, import game_hearthbreaker, Duels()): median "
          f"{statistics.median(whole):.2f} s in all, of which import + evaluator "
          f"{statistics.median(inside) * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
