"""Executors: order, chunking, worker setup, contract errors."""

import os

import numpy as np
import pytest
from game.executors import (
    EvaluationError,
    EvaluationJob,
    ProcessExecutor,
    SerialExecutor,
    split,
)
from game.model import Matchup, Outcome


class ThreadReport:
    """An evaluator that reports, per duel, its process id and its BLAS thread count."""

    phenotype = "number"
    features = {"pid": 1, "blas": 1}
    trajectory = ""
    n_steps = 1

    def evaluate(self, matchups):
        from threadpoolctl import threadpool_info

        blas = max((p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"),
                   default=1)
        return [Outcome(float(m.red), float(m.blue), features={"pid": os.getpid(), "blas": blas})
                for m in matchups]


class Short:
    phenotype = "number"

    def evaluate(self, matchups):
        return []


def test_split_keeps_order_and_sizes():
    items = list(range(10))
    chunks = split(items, 4)
    assert [x for c in chunks for x in c] == items
    assert len(chunks) == 4 and {len(c) for c in chunks} == {2, 3}
    assert split(items[:2], 8) == [[0], [1]]
    assert split([], 3) == []


@pytest.mark.slow
def test_process_executor_keeps_order_and_pins_one_blas_thread_per_worker():
    matchups = [Matchup(i, -i, 0) for i in range(40)]
    with ProcessExecutor(EvaluationJob(ThreadReport()), workers=2) as ex:
        outcomes = ex.map(matchups)
        again = ex.map(matchups[:3])
    assert [o.fitness_red for o in outcomes] == list(range(40))
    assert [o.fitness_red for o in again] == [0, 1, 2]
    pids = {o.features["pid"] for o in outcomes}
    assert os.getpid() not in pids and 1 <= len(pids) <= 2
    assert {o.features["blas"] for o in outcomes} == {1}


def test_serial_executor_evaluates_in_process():
    outcomes = SerialExecutor(EvaluationJob(ThreadReport())).map([Matchup(3, 4, 0)])
    assert outcomes[0].features["pid"] == os.getpid()
    assert SerialExecutor(EvaluationJob(ThreadReport())).map([]) == []


def test_an_evaluator_that_loses_outcomes_is_an_error():
    with pytest.raises(EvaluationError, match="returned 0 outcomes for 2 matchups"):
        SerialExecutor(EvaluationJob(Short())).map([Matchup(1, 2, 0), Matchup(3, 4, 0)])


def test_job_attaches_frames_to_valid_outcomes_only():
    class Frames:
        trajectory = ""
        frame_shape = (4, 4, 3)

        def render(self, outcome, timesteps):
            return np.full((len(timesteps), 4, 4, 3), 7, np.uint8)

    class Mixed(ThreadReport):
        def evaluate(self, matchups):
            return [Outcome.invalid("boom"), *super().evaluate(matchups[1:])]

    out = EvaluationJob(Mixed(), Frames(), (1, 2))([Matchup(1, 2, 0), Matchup(3, 4, 0)])
    assert out[0].frames is None and not out[0].valid
    assert out[1].frames.shape == (2, 4, 4, 3)
