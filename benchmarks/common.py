"""What several benchmarks measure the same way (imported by the scripts in this folder)."""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

from game.executors import EvaluationJob, ProcessExecutor
from game.model import Matchup


def process_scaling(evaluator: Any, matchups: Sequence[Matchup], repeats: int,
                    warm: int = 4) -> dict[int, float]:
    """Best wall time of ``repeats`` maps of ``matchups`` on 1 and on 2 worker processes.

    Both pools are started and warmed first (``warm`` matchups each), then timed alternately,
    so that a busy spell on the shared machine hurts both alike.
    """
    seconds = {1: float("inf"), 2: float("inf")}
    pools = {w: ProcessExecutor(EvaluationJob(evaluator), workers=w) for w in seconds}
    try:
        for pool in pools.values():
            pool.map(list(matchups[:warm]))
        for _ in range(repeats):
            for w, pool in pools.items():
                t = time.perf_counter()
                pool.map(list(matchups))
                seconds[w] = min(seconds[w], time.perf_counter() - t)
    finally:
        for pool in pools.values():
            pool.close()
    return seconds
