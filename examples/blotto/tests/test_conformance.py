"""The example domain passes the conformance suite every domain plugin runs."""

import numpy as np
from game import Matchup
from game.testing import DomainConformance


class TestBlottoConformance(DomainConformance):
    domain = "blotto"
    plugins = "game-blotto"


class TestBlottoThreeFields(DomainConformance):
    domain = "blotto"
    plugins = "game-blotto"
    options = {"fields": 3, "steps": 5}  # at least the pixels descriptor's 5 frames


def test_blotto_is_zero_sum_and_rewards_the_stronger_allocation():
    from game_blotto import Duel

    duel = Duel(fields=3, steps=5, noise=0.0)
    strong = np.array([0.34, 0.33, 0.33])
    weak = np.array([1.0, 0.0, 0.0])
    (o,) = duel.evaluate([Matchup(strong, weak, 0)])
    assert o.fitness_red + o.fitness_blue == 1.0
    assert o.fitness_red == 2 / 3  # wins two fields of three


def test_blotto_is_intransitive():
    from game_blotto import Duel

    duel = Duel(fields=3, steps=5, noise=0.0)
    a, b, c = (np.array(x) for x in ([0.5, 0.3, 0.2], [0.2, 0.5, 0.3], [0.3, 0.2, 0.5]))
    wins = [duel.evaluate([Matchup(x, y, 0)])[0].fitness_red for x, y in ((b, a), (c, b), (a, c))]
    assert wins == [2 / 3] * 3  # b beats a, c beats b, a beats c: no best allocation
