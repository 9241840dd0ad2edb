"""Core overhead per evaluation of whole GAME generations, the domain's evaluation subtracted.

Runs GAME on the example domain (blotto) at the issue's scale (n_task 50, n_cell 20,
2560-D behaviours from the generic `pixels` descriptor: 10 frames, 16x16, grey) with the
serial executor, so every second of evaluation is measured where it is spent. The overhead
is the whole run's wall time minus the evaluation and descriptor time (of the search and of
the tournaments), divided by the budget's evaluations, with the part each phase takes:

- the search loop: candidate generation (task draw, random sampling or variation), archive
  inserts, checkpoints written to the SQLite store, the rest (matchups, bookkeeping, the Rich
  progress bars);
- the generation's start: bootstrap (inserting the previous tournament), and the rest of the
  setup (archive, checkpoint lookup, the first store write);
- the archive's flush and final elites; task selection (K-means over every elite's behaviour);
- the end-of-generation writes (elites, tasks, solutions, summary) and the tournament's writes
  (its duels and their behaviours; the tournament's evaluation is not counted);
- whatever else the run does (generation 0, loading genomes, the final status).

The search loop alone (the figure this script used to print) is shown too. Target: <= 100 us
per evaluation (under 1 % of a 10 ms duel).

    python benchmarks/generation.py [--budget N] [--repeats R]
"""

from __future__ import annotations

import argparse
import functools
import os
import statistics
import sys
import tempfile
import time

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")
os.environ.setdefault("GAME_LOAD_PLUGINS", "game-blotto")

import game.coevolution as coevolution  # noqa: E402
from game.coevolution import Game  # noqa: E402
from game.config import resolve  # noqa: E402
from game.progress import RichReporter  # noqa: E402
from game.rows import GenerationRow  # noqa: E402
from game.search import GenerationSearch  # noqa: E402
from game.store import RunStore  # noqa: E402

#: phase -> seconds, summed over one run (filled by the timed wrappers below)
PHASES: dict[str, float] = {}


def _timed(name: str, fn):
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return fn(*args, **kwargs)
        finally:
            PHASES[name] = PHASES.get(name, 0.0) + time.perf_counter() - t0
    return wrapper


# every phase of a generation outside the search loop, timed where the run calls it
coevolution.select_tasks = _timed("select_tasks", coevolution.select_tasks)
for _name in ("_start", "_bootstrap", "run", "finish"):
    setattr(GenerationSearch, _name, _timed(_name, getattr(GenerationSearch, _name)))
Game._tournament = _timed("tournament", Game._tournament)


def one_run(budget: int, seed: int) -> tuple[list[GenerationRow], dict[str, float]]:
    config = resolve("blotto", overrides={
        "n_gen": 2, "n_task": 50, "n_cell": 20, "budget": budget, "seed": seed,
        "components": {"descriptor": "pixels"},
        "descriptor": {"frames": 10, "resolution": 16, "grayscale": True},
    })
    with tempfile.TemporaryDirectory() as tmp:
        store = RunStore.create(os.path.join(tmp, "run"), {"config": config.to_dict()})
        reporter = RichReporter(config.n_gen)
        reporter.console.file = open(os.devnull, "w")  # noqa: SIM115 - the bars still render
        PHASES.clear()
        t0 = time.perf_counter()
        with reporter:
            Game(config, store, executor="serial", reporter=reporter).run()
        phases = {**PHASES, "wall": time.perf_counter() - t0}
        assert config.core and store.meta("status") == "done"
        rows = store.generation_rows()[1:]
        store.close()
    return rows, phases


#: (key, label) of the parts, in the order printed; they add up to the whole overhead
PARTS = (("variation", "search: variation / sampling"), ("archive", "search: archive inserts"),
         ("checkpoint", "search: checkpoints"), ("loop_other", "search: rest of the loop"),
         ("bootstrap", "start: bootstrap"), ("start_other", "start: setup, first write"),
         ("flush", "archive flush + final elites"), ("select_tasks", "task selection (K-means)"),
         ("finish", "end-of-generation writes"), ("tournament_writes", "tournament writes"),
         ("run_other", "rest of the run (gen 0, loads)"))


def overhead_parts(rows: list[GenerationRow], phases: dict[str, float]) -> dict[str, float]:
    """Seconds of each part of the run's overhead (evaluation and descriptors excluded)."""
    t = {k: sum(r.timings.get(k, 0.0) for r in rows)
         for k in ("evaluate", "describe", "variation", "archive", "checkpoint", "search",
                   "tournament_evaluate", "tournament_describe")}
    p = {k: phases.get(k, 0.0) for k in ("_start", "_bootstrap", "run", "finish",
                                         "select_tasks", "tournament", "wall")}
    parts = {
        "variation": t["variation"], "archive": t["archive"], "checkpoint": t["checkpoint"],
        "loop_other": (t["search"] - t["evaluate"] - t["describe"] - t["variation"]
                       - t["archive"] - t["checkpoint"]),
        "bootstrap": p["_bootstrap"], "start_other": p["_start"] - p["_bootstrap"],
        "flush": p["run"] - p["_start"] - t["search"],
        "select_tasks": p["select_tasks"], "finish": p["finish"],
        "tournament_writes": (p["tournament"] - t["tournament_evaluate"]
                              - t["tournament_describe"]),
    }
    evaluation = (t["evaluate"] + t["describe"] + t["tournament_evaluate"]
                  + t["tournament_describe"])
    parts["run_other"] = p["wall"] - evaluation - sum(parts.values())
    parts["evaluation"] = evaluation
    return parts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=5000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    whole, loop = [], []
    parts: dict[str, list[float]] = {}
    for r in range(args.repeats):
        rows, phases = one_run(args.budget, seed=r)
        n = sum(row.evaluations for row in rows)
        got = overhead_parts(rows, phases)
        for key, seconds in got.items():
            parts.setdefault(key, []).append(seconds / n * 1e6)
        whole.append(sum(v for k, v in got.items() if k != "evaluation") / n * 1e6)
        loop.append(sum(got[k] for k in ("variation", "archive", "checkpoint", "loop_other"))
                    / n * 1e6)
    print(f"blotto, n_task 50, n_cell 20, dim 2560 (pixels), budget {args.budget} per "
          f"generation, {args.repeats} runs x 2 generations, serial executor")
    print("median us per evaluation of the budget (share of the whole overhead):")
    total = statistics.median(whole)
    for key, label in PARTS:
        v = statistics.median(parts[key])
        print(f"  {label:<32} {v:9.1f}  ({v / total:5.1%})")
    print(f"  {'evaluation + descriptors':<32} {statistics.median(parts['evaluation']):9.1f}"
          "  (not overhead; search and tournaments)")
    print(f"search loop only: median {statistics.median(loop):.1f} us per evaluation")
    print(f"whole-generation core overhead per evaluation: median {total:.1f} us "
          f"(min {min(whole):.1f}, max {max(whole):.1f}); target <= 100 us: "
          f"{'met' if total <= 100 else 'NOT met'}")
    print(f"as a share of a 10 ms duel: {total / 10000:.2%}")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
