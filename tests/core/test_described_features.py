"""What a described outcome carries back from a worker: no feature the store would drop."""

import numpy as np
from game.executors import EvaluationJob, SerialExecutor, WorkerDescriptor
from game.model import MAX_STORED_FEATURE, Matchup, Outcome


class LongFeature:
    """Each duel: ``short`` (3 numbers) and ``long`` (MAX_STORED_FEATURE + 1 numbers)."""

    phenotype = "number"
    features = {"short": 3, "long": MAX_STORED_FEATURE + 1}
    trajectory = ""
    n_steps = 1

    def evaluate(self, matchups):
        return [Outcome(float(m.red), float(m.blue),
                        features={"short": np.full(3, m.red, np.float32),
                                  "long": np.arange(MAX_STORED_FEATURE + 1, dtype=np.float32)
                                  + m.red})
                for m in matchups]


class LongSum:
    """A descriptor that reads the long feature: its behaviour is its sum."""

    n_frames = 0
    dim = 1

    def bind(self, evaluator, renderer):
        """Nothing to bind."""

    def describe(self, outcomes, frames):
        return np.array([[np.sum(o.features["long"])] for o in outcomes], np.float32)


def _play(descriptor):
    job = EvaluationJob(LongFeature(), descriptor=descriptor, describe_chunk=2)
    return SerialExecutor(job).map([Matchup(r, 0.0, 0) for r in (1.0, 2.0, 3.0)])


def test_a_worker_describes_with_a_long_feature_and_does_not_send_it_back():
    n = MAX_STORED_FEATURE + 1
    outcomes = _play(WorkerDescriptor(LongSum, {}, "long-sum", built=LongSum()))
    # 257 numbers 0..256 plus r each: 32896 + 257 r
    assert [float(o.behaviour[0]) for o in outcomes] == [32896.0 + n * r for r in (1, 2, 3)]
    assert [sorted(o.features) for o in outcomes] == [["short"]] * 3
    assert [o.features["short"].tolist() for o in outcomes] == [[r] * 3 for r in (1, 2, 3)]


def test_without_a_descriptor_on_the_worker_the_long_feature_comes_back():
    # the main process describes: its descriptor needs the long feature
    outcomes = _play(None)
    assert [sorted(o.features) for o in outcomes] == [["long", "short"]] * 3
    assert all(o.behaviour is None for o in outcomes)
