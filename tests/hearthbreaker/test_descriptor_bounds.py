"""The mana descriptor's declared bounds and labels: they hold for every legal deck and on
sampled duels."""

import numpy as np
from game.components import axis_labels, bounds_array
from game.config import build, resolve
from game.executors import EvaluationJob
from game.model import Matchup
from game_hearthbreaker.cards import CLASSES, pool
from game_hearthbreaker.decks import DECK_SIZE, limit

SEEDS = (0, 1, 2)


def test_mana_declares_0_1_with_named_axes(hearthbreaker):
    d = build(resolve("hearthbreaker")).descriptor
    np.testing.assert_array_equal(bounds_array(d), [[0, 1]] * 4)
    assert axis_labels(d) == ("mean mana cost / 10 (Red)", "std of mana cost / 10 (Red)",
                              "mean mana cost / 10 (Blue)", "std of mana cost / 10 (Blue)")
    assert d.out_of_bounds == "invalid"


def test_no_legal_deck_has_a_mean_cost_above_ten_nor_a_spread_above_ten():
    by_class = {}
    for hero in CLASSES:
        costs = sorted(c.cost for c in pool().by_id.values() if c.supported
                       and c.cls in ("neutral", hero) for _ in range(limit(c)))
        by_class[hero] = costs
    # the costliest deck a class may build: its 30 costliest allowed copies (8.8 mana for a
    # druid), and no cost is outside [0, 20], so no standard deviation is above 10
    assert max(np.mean(c[-DECK_SIZE:]) for c in by_class.values()) <= 10
    assert 0 <= min(min(c) for c in by_class.values())
    assert max(max(c) for c in by_class.values()) <= 20


def test_every_behaviour_of_seeded_duels_is_within_the_bounds(hearthbreaker):
    comps = build(resolve("hearthbreaker", overrides={"domain": {"n_duels": 2}}))
    d, space = comps.descriptor, comps.search_space
    job = EvaluationJob(comps.evaluator, None, ())
    bounds = bounds_array(d).astype(np.float32)
    for seed in SEEDS:
        rng = np.random.default_rng(seed)
        matchups = [Matchup(space.express(space.sample(rng, "red"), "red"),
                            space.express(space.sample(rng, "blue"), "blue"), seed)
                    for _ in range(3)]
        outcomes = [o for o in job(matchups) if o.valid]
        assert outcomes
        b = d.describe(outcomes, None)
        assert ((b >= bounds[:, 0]) & (b <= bounds[:, 1])).all(), b
