"""The conformance suite fails, in words, on the plugin bugs it must catch: features that
depend on the batch, a duel seed taken from ``hash()`` of a string (salted per process), a
fitness that is rarely off. The checks are called directly on a subclass whose evaluator is
swapped for a broken one; the evaluators live in a module written to ``tmp_path`` so that the
``spawn`` child of the fresh-process check can import them (it gets this process's
``sys.path``)."""

import importlib
import textwrap

import attrs
import numpy as np
import pytest
from game.testing import DomainConformance, explain, outcome_differences

BROKEN = '''
import attrs
import numpy as np
from game_blotto import Duel


class BatchDependent(Duel):
    """Margins centred on the batch's mean margin: right for a batch of one only."""

    def evaluate(self, matchups):
        out = super().evaluate(matchups)
        mean = np.mean([o.features["margins"] for o in out], axis=0)
        for o in out:
            o.features["margins"] = o.features["margins"] - mean
        return out


class RarelyOff(Duel):
    """Fitness (only) off by a little on every 20th duel this evaluator plays: a leak that
    8 matchups played twice (16 duels) never shows."""

    def __init__(self, **options):
        super().__init__(**options)
        self.played = 0

    def evaluate(self, matchups):
        out = super().evaluate(matchups)
        for i, o in enumerate(out):
            self.played += 1
            if self.played % 20 == 0:
                out[i] = attrs.evolve(o, fitness_red=o.fitness_red + 1e-9)
        return out


class HashSeeded(Duel):
    """Noise seeded from hash() of a string: a different salt in every process."""

    def evaluate(self, matchups):
        return [self._duel(m.__class__(m.red, m.blue, hash(f"duel-{m.seed}") % 2**32))
                for m in matchups]
'''


@pytest.fixture
def broken(tmp_path, monkeypatch):
    (tmp_path / "broken_evaluators.py").write_text(textwrap.dedent(BROKEN))
    monkeypatch.syspath_prepend(str(tmp_path))
    return importlib.import_module("broken_evaluators")


def conformance(evaluator):
    class Check(DomainConformance):
        domain = "blotto"
        plugins = "game-blotto"

        def _components(self, descriptor=None):
            return attrs.evolve(super()._components(descriptor), evaluator=evaluator)

    return Check()


def test_a_feature_that_depends_on_the_batch_fails_the_batch_check(broken):
    check = conformance(broken.BatchDependent())
    check.test_evaluation_is_deterministic()  # the same batch twice: no difference to see
    with pytest.raises(AssertionError) as e:
        check.test_evaluation_is_the_same_in_a_batch_as_one_at_a_time()
    message = str(e.value)
    assert message.startswith("evaluating 8 matchups in one batch and one at a time gave "
                              "different results (8 differences):")
    assert "matchup 0: feature 'margins' differs by up to" in message
    assert "nor on the batch size" in message


def test_a_rare_fitness_only_difference_needs_the_32_matchups(broken):
    check = conformance(broken.RarelyOff())
    check.n_determinism = 8  # the old count: duels 1-16, none a 20th
    check.test_evaluation_is_deterministic()
    check = conformance(broken.RarelyOff())
    with pytest.raises(AssertionError) as e:  # 32 matchups twice: duels 20, 40 and 60 are off
        check.test_evaluation_is_deterministic()
    message = str(e.value)
    assert message.startswith("evaluating the same 32 matchups twice (same genomes, same seed) "
                              "gave different results (3 differences):")
    assert "matchup 19: red fitness" in message and "matchup 7: red fitness" in message


def test_a_seed_from_hash_of_a_string_fails_the_fresh_process_check(broken):
    check = conformance(broken.HashSeeded())
    check.test_evaluation_is_deterministic()  # stable within one process
    check.test_evaluation_is_the_same_in_a_batch_as_one_at_a_time()
    with pytest.raises(AssertionError) as e:
        check.test_evaluation_is_the_same_in_a_fresh_process()
    message = str(e.value)
    assert message.startswith("evaluating the same 4 matchups here and in a fresh spawn "
                              "process (PYTHONHASHSEED=")
    assert "matchup 0: feature 'margins' differs by up to" in message
    assert "no seed from hash() of a str" in message


def test_the_blotto_evaluator_passes_the_fresh_process_check():
    from game_blotto import Duel

    conformance(Duel()).test_evaluation_is_the_same_in_a_fresh_process()


def test_differences_name_the_matchup_the_value_and_both_values():
    from game.model import Outcome

    a = [Outcome(0.5, 0.5, features={"x": np.array([1.0, 2.0])}), Outcome(1.0, 0.0)]
    b = [Outcome(0.5, 0.25, features={"x": np.array([1.0, 2.5])}),
         Outcome.invalid("blew up")]
    diffs = outcome_differences(a, b)
    assert diffs == [
        "matchup 0: blue fitness 0.5 vs 0.25",
        "matchup 0: feature 'x' differs by up to 0.5: [1. 2.] vs [1.  2.5]",
        "matchup 1: valid True ('') vs False ('blew up')",
        "matchup 1: red fitness 1.0 vs 0.0",
    ]
    assert outcome_differences(a, a) == [] and outcome_differences(a, a[:1]) == [
        "2 outcomes vs 1"]
    text = explain("evaluating the same matchup twice", diffs, "hint", limit=2)
    assert text.splitlines() == [
        "evaluating the same matchup twice gave different results (4 differences):",
        "  matchup 0: blue fitness 0.5 vs 0.25",
        "  matchup 0: feature 'x' differs by up to 0.5: [1. 2.] vs [1.  2.5]",
        "  ... and 2 more", "hint"]
