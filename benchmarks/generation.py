"""Core overhead per evaluation of a GAME generation, the domain's evaluation subtracted.

Runs GAME on the example domain (blotto) at the issue's scale (n_task 50, n_cell 20,
2560-D behaviours from the generic `pixels` descriptor: 10 frames, 16x16, grey) with the
serial executor, so every second of evaluation is measured where it is spent. The overhead
is everything else in the search loop: candidate generation (task draw, random sampling or
variation), matchup creation, archive inserts, solution bookkeeping, checkpoints written to
the SQLite store, and the Rich progress bars. Descriptor time is reported but, like the
evaluation, not counted. Target: <= 100 us per evaluation (under 1 % of a 10 ms duel).

    python benchmarks/generation.py [--budget N] [--repeats R]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(var, "1")
os.environ.setdefault("GAME_LOAD_PLUGINS", "game-blotto")

from game.coevolution import Game  # noqa: E402
from game.config import resolve  # noqa: E402
from game.progress import RichReporter  # noqa: E402
from game.store import RunStore  # noqa: E402


def one_run(budget: int, seed: int) -> list[dict]:
    config = resolve("blotto", overrides={
        "n_gen": 2, "n_task": 50, "n_cell": 20, "budget": budget, "seed": seed,
        "components": {"descriptor": "pixels"},
        "descriptor": {"frames": 10, "resolution": 16, "grayscale": True},
    })
    with tempfile.TemporaryDirectory() as tmp:
        store = RunStore.create(os.path.join(tmp, "run"), {"config": config.to_dict()})
        reporter = RichReporter(config.n_gen)
        reporter.console.file = open(os.devnull, "w")  # noqa: SIM115 - the bars still render
        with reporter:
            Game(config, store, executor="serial", reporter=reporter).run()
        assert config.core and store.meta("status") == "done"
        rows = store.generation_rows()[1:]
        store.close()
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--budget", type=int, default=5000)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    per_eval = []
    parts: dict[str, list[float]] = {}
    for r in range(args.repeats):
        for row in one_run(args.budget, seed=r):
            t = row["timings"]
            n = row["evaluations"]
            overhead = t["search"] - t["evaluate"] - t["describe"]
            per_eval.append(overhead / n * 1e6)
            for key in ("evaluate", "describe", "variation", "archive", "checkpoint"):
                parts.setdefault(key, []).append(t[key] / n * 1e6)
            parts.setdefault("other", []).append(
                (overhead - t["variation"] - t["archive"] - t["checkpoint"]) / n * 1e6)
            parts.setdefault("bootstrap", []).append(float(row["bootstrap"]))
    print(f"blotto, n_task 50, n_cell 20, dim 2560 (pixels), budget {args.budget} per "
          f"generation, {args.repeats} runs x 2 generations, serial executor")
    print("median us per evaluation:")
    for key in ("evaluate", "describe", "variation", "archive", "checkpoint", "other"):
        label = "(not overhead)" if key in ("evaluate", "describe") else ""
        print(f"  {key:<11} {statistics.median(parts[key]):9.1f}  {label}")
    median = statistics.median(per_eval)
    print(f"core overhead per evaluation: median {median:.1f} us "
          f"(min {min(per_eval):.1f}, max {max(per_eval):.1f}); target <= 100 us: "
          f"{'met' if median <= 100 else 'NOT met'}")
    print(f"as a share of a 10 ms duel: {median / 10000:.2%}")
    sys.stdout.flush()


if __name__ == "__main__":
    main()
