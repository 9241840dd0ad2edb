"""The evaluator as a user sees it: fifty duels, fitness, determinism, invalid outcomes."""

import numpy as np
import pytest
from game.executors import EvaluationJob, ProcessExecutor
from game.model import Matchup
from game_hearthbreaker import Duels, Mana, starting_deck
from game_hearthbreaker.decks import Deck, random_deck
from game_hearthbreaker.duel import deck_stats, play_duel


def pairs(n, seed=0, red="warrior", blue="warlock"):
    rng = np.random.default_rng(seed)
    return [(random_deck(rng, red), random_deck(rng, blue)) for _ in range(n)]


def test_fitness_is_the_mean_life_difference_zero_sum_and_bounded():
    duels = Duels(n_duels=10)
    (red, blue), = pairs(1)
    (o,) = duels.evaluate([Matchup(red, blue, 3)])
    diffs = []
    for i in range(10):
        g = play_duel(red, blue, 3 * 1_000_003 + i, i % 2 == 0)
        r, b = g.players if i % 2 == 0 else g.players[::-1]
        diffs.append(max(r.hp, 0) - max(b.hp, 0))
    assert o.valid and o.fitness_red == pytest.approx(np.mean(diffs))
    assert o.fitness_blue == -o.fitness_red and -30 <= o.fitness_red <= 30
    assert o.features["results"].sum() == pytest.approx(1.0)


def test_each_deck_goes_first_in_half_the_duels():
    (red, blue), = pairs(1, seed=1)
    firsts = [play_duel(red, blue, i, i % 2 == 0).players[0].cls for i in range(4)]
    assert firsts == ["warrior", "warlock", "warrior", "warlock"]


def test_a_deck_against_itself_scores_near_zero_and_better_decks_win():
    deck = starting_deck("mage")
    (o,) = Duels(n_duels=50).evaluate([Matchup(deck, deck, 0)])
    assert abs(o.fitness_red) < 8
    # a curve of sturdy vanilla minions beats a deck of one-drops
    from game_hearthbreaker.cards import pool

    by = {c.name: c.id for c in pool().cards}
    small = ["Wisp", "Murloc Raider", "Stonetusk Boar", "Goldshire Footman", "Young Dragonhawk",
             "Leper Gnome", "Argent Squire", "Shieldbearer", "Worgen Infiltrator",
             "Elven Archer", "Voodoo Doctor", "Abusive Sergeant", "Bluegill Warrior",
             "Arcane Missiles", "Arcane Explosion"]
    big = ["River Crocolisk", "Bloodfen Raptor", "Chillwind Yeti", "Sen'jin Shieldmasta",
           "Boulderfist Ogre", "Ironfur Grizzly", "Razorfen Hunter", "Oasis Snapjaw",
           "Gnomish Inventor", "Booty Bay Bodyguard", "War Golem", "Core Hound",
           "Frostwolf Grunt", "Silverback Patriarch", "Stormpike Commando"]
    ones = Deck.of("mage", [by[name] for name in small for _ in range(2)])
    curve = Deck.of("mage", [by[name] for name in big for _ in range(2)])
    (o,) = Duels().evaluate([Matchup(curve, ones, 0)])
    assert o.valid and o.fitness_red > 3


def test_duels_are_deterministic_across_batches_seeds_and_processes():
    duels = Duels(n_duels=6)
    matchups = [Matchup(r, b, s) for s, (r, b) in enumerate(pairs(4, seed=2))]
    here = duels.evaluate(matchups)
    again = [duels.evaluate([m])[0] for m in matchups]
    with ProcessExecutor(EvaluationJob(Duels(n_duels=6)), workers=2) as pool:
        there = pool.map(matchups)
    for a, b, c in zip(here, again, there, strict=True):
        assert (a.fitness_red, a.valid) == (b.fitness_red, b.valid) == (c.fitness_red, c.valid)
        for key in a.features:
            np.testing.assert_array_equal(a.features[key], c.features[key])
    reseeded = duels.evaluate([Matchup(m.red, m.blue, m.seed + 100) for m in matchups])
    assert [o.fitness_red for o in reseeded] != [o.fitness_red for o in here]


def test_an_engine_error_is_an_invalid_outcome_with_its_reason(monkeypatch):
    from game_hearthbreaker import agents

    def broken(self, g, p):
        raise KeyError("no such minion")

    monkeypatch.setattr(agents.TradeAgent, "take_turn", broken)
    (red, blue), = pairs(1)
    (o,) = Duels(n_duels=4).evaluate([Matchup(red, blue, 0)])
    assert not o.valid
    assert o.reason == "engine error in duel 0 (seed 0): KeyError: 'no such minion'"


def test_a_bad_deck_is_an_invalid_outcome_never_a_zero():
    (red, blue), = pairs(1)
    short = Deck.of("warrior", red.cards[:29])
    o1, o2 = Duels(n_duels=2).evaluate([Matchup(short, blue, 0), Matchup(red, [1, 2], 0)])
    assert not o1.valid and o1.reason == "bad red deck: 29 cards instead of 30"
    assert not o2.valid and o2.reason == "bad blue deck: not a deck: list"


def test_the_mana_descriptor_is_each_decks_cost_mean_and_std():
    (red, blue), = pairs(1, seed=4)
    (o,) = Duels(n_duels=2).evaluate([Matchup(red, blue, 0)])
    b = Mana().describe([o], None)
    assert b.shape == (1, 4) and b.dtype == np.float32
    rm, rs, _ = deck_stats(red)
    bm, bs, _ = deck_stats(blue)
    np.testing.assert_allclose(b[0], np.array([rm, rs, bm, bs]) / 10, rtol=1e-6)  # tens of mana


# a legal Mage deck, two copies of each card, costs as printed on the cards (Classic set)
MAGE_COSTS = {"Arcane Missiles": 1, "Mirror Image": 1, "Goldshire Footman": 1,
              "River Crocolisk": 2, "Arcane Explosion": 2, "Frostbolt": 2,
              "Arcane Intellect": 3, "Magma Rager": 3, "Frost Nova": 3, "Oasis Snapjaw": 4,
              "Water Elemental": 4, "Polymorph": 4, "Fireball": 4, "Stormpike Commando": 5,
              "Flamestrike": 7}
MAGE_MINIONS = {"Goldshire Footman", "River Crocolisk", "Magma Rager", "Oasis Snapjaw",
                "Water Elemental", "Stormpike Commando"}


def _mage_deck():
    from game_hearthbreaker.cards import pool

    ids = {c.name: c.id for c in pool().cards if c.supported and c.cls in ("neutral", "mage")}
    return Deck.of("mage", [ids[name] for name in MAGE_COSTS for _ in range(2)])


def test_deck_stats_are_the_mean_population_std_and_minion_share_by_hand():
    # 15 costs, each twice: 1 1 1 2 2 2 3 3 3 4 4 4 4 5 7
    # mean = 46 / 15 = 3.0667 (the median would be 3); E[x^2] = 180 / 15 = 12, so the
    # population variance is 12 - (46/15)^2 = 2.59556 and the std 1.61107 (ddof=1 would give
    # sqrt(2.59556 * 30 / 29) = 1.63862); minions: 6 of the 15 cards, 0.4
    deck = _mage_deck()
    from game_hearthbreaker.cards import pool

    assert sorted(pool().by_id[c].cost for c in deck.cards) == sorted(
        [c for c in MAGE_COSTS.values() for _ in range(2)])  # the card data agrees
    mean, std, minions = deck_stats(deck)
    assert mean == pytest.approx(46 / 15, abs=1e-12)
    assert std == pytest.approx((12 - (46 / 15) ** 2) ** 0.5, abs=1e-12)
    assert std == pytest.approx(1.61107, abs=1e-5)
    assert minions == pytest.approx(0.4, abs=1e-12)
    # and the Mana descriptor holds the same numbers, in tens of mana
    (_, blue), = pairs(1, seed=4)
    (o,) = Duels(n_duels=2).evaluate([Matchup(deck, blue, 0)])
    np.testing.assert_allclose(Mana().describe([o], None)[0, :2], [0.30667, 0.161107],
                               atol=1e-5)


def test_bad_evaluator_options_are_refused():
    with pytest.raises(ValueError, match="domain.n_duels"):
        Duels(n_duels=0)
    with pytest.raises(ValueError, match="domain.agent must be one of trade, random"):
        Duels(agent="mcts")
