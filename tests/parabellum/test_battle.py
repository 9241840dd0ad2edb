"""The battle's rules, as a user would see them: damage, healing, blasts, sight, determinism."""

import numpy as np
import pytest
from game.model import Matchup
from game_parabellum import Battle, parse
from game_parabellum import battle as B
from game_parabellum.variation import Trees

from .conftest import MAX_HEALTH, parked, play, unit

STAND = "A(stand)"
#: attack the closest enemy in reach, else go for one in sight, else spread out (and so meet)
ATTACKER = ("F(A(attack closest any), A(move toward closest enemy any), "
            "A(move away closest ally any))")
#: the same, but its grenadiers never throw: all the damage it deals is its own
NO_GRENADES = ("F(S(C(is_type grenadier), A(stand)), A(attack closest any), "
               "A(move toward closest enemy any), A(move away closest ally any))")


def m(red, blue, seed=0):
    return Matchup(parse(red), parse(blue), seed)


# -- whole battles -----------------------------------------------------------------------------

def test_standing_deals_no_damage_and_attacking_beats_standing(full):
    stand, beaten, attack_wins, mirrored = full.evaluate(
        [m(STAND, STAND), m(STAND, NO_GRENADES), m(ATTACKER, STAND), m(STAND, ATTACKER)])
    assert (stand.fitness_red, stand.fitness_blue) == (0.0, 0.0)
    assert stand.features["remaining_health"].tolist() == [1.0, 1.0]
    # a side that only stands depletes nothing: Blue's losses are zero
    assert beaten.fitness_red == 0.0 and beaten.features["remaining_health"][1] == 1.0
    assert beaten.fitness_blue > 0.5
    # attack-closest beats stand, as Red and as Blue
    assert attack_wins.fitness_red > 0.9 > 0.3 > attack_wins.fitness_blue
    assert mirrored.fitness_blue > 0.9 > 0.3 > mirrored.fitness_red
    # the standing side's only "fitness" is the attacker's own grenades hitting its units
    assert attack_wins.features["actions_blue"][1:].sum() == 0
    assert attack_wins.features["end_step"][0] < full.n_steps  # Blue is wiped out


def test_fitness_is_one_minus_the_opponents_mean_health_fraction(full):
    (o,) = full.evaluate([m(ATTACKER, NO_GRENADES)])
    h = o.trajectory.health.astype(float)
    half = full.n_units // 2
    share = h[-1] / h[0]
    assert o.fitness_red == pytest.approx(1 - share[half:].mean())
    assert o.fitness_blue == pytest.approx(1 - share[:half].mean())
    assert 0 <= o.fitness_red <= 1 and 0 <= o.fitness_blue <= 1


def test_the_fitness_options_on_hand_made_health():
    ref, health = Battle(units=1, steps=2, fitness="reference"), Battle(units=1, steps=2,
                                                                        fitness="health")
    # Red untouched; Blue: spearman at 12 of 24, archer dead (0 of 2), the rest full
    h = np.array([24, 2, 12, 2, 2, 12, 0, 12, 2, 2], float)
    assert ref.fitnesses(h) == pytest.approx(((0.5 + 1) / 5, 0.0))  # each unit alike
    assert health.fitnesses(h) == pytest.approx((14 / 42, 0.0))  # by health points
    with pytest.raises(ValueError, match="domain.fitness must be one of reference, health"):
        Battle(fitness="sum")


def test_the_health_fitness_is_the_opponents_depleted_share_of_health():
    ev = Battle(batch=4, fitness="health")
    (o,) = ev.evaluate([m(ATTACKER, NO_GRENADES)])
    h = o.trajectory.health.astype(float)
    half = ev.n_units // 2
    assert o.fitness_red == pytest.approx(1 - h[-1, half:].sum() / h[0, half:].sum())
    assert o.fitness_blue == pytest.approx(1 - h[-1, :half].sum() / h[0, :half].sum())
    assert 0 <= o.fitness_red <= 1 and 0 <= o.fitness_blue <= 1
    assert o.features["remaining_health"].tolist() == pytest.approx(
        [1 - o.fitness_blue, 1 - o.fitness_red])


def test_actions_are_counted_once_per_living_unit_and_step(full):
    (o,) = full.evaluate([m(ATTACKER, NO_GRENADES)])
    alive = o.trajectory.health[:-1] > 0  # alive when deciding, steps 1..100
    half = full.n_units // 2
    assert o.features["actions_red"].sum() == alive[:, :half].sum()
    assert o.features["actions_blue"].sum() == alive[:, half:].sum()
    kinds = dict(zip(B.ACTION_KINDS, o.features["actions_red"], strict=True))
    assert kinds["attack"] > 0 and kinds["move_away"] > 0 and kinds["heal"] == 0
    # per unit: each unit acted once per step it was alive, and the sides add up
    per_unit = o.features["unit_actions"].reshape(full.n_units, len(B.ACTION_KINDS))
    np.testing.assert_array_equal(per_unit.sum(1), alive.sum(0))
    np.testing.assert_array_equal(per_unit[:half].sum(0), o.features["actions_red"])


def test_a_duel_is_a_function_of_the_two_trees_and_the_seed(full):
    rng = np.random.default_rng(11)
    space = Trees()
    others = [Matchup(space.sample(rng, "red"), space.sample(rng, "blue"), 0)
              for _ in range(3)]
    duel = m(ATTACKER, NO_GRENADES)
    alone = full.evaluate([duel])[0]
    in_a_batch = full.evaluate([others[0], duel, others[1]])[1]
    again = full.evaluate([others[2], duel])[1]
    for o in (in_a_batch, again):
        assert (o.fitness_red, o.fitness_blue) == (alone.fitness_red, alone.fitness_blue)
        np.testing.assert_array_equal(o.trajectory.positions, alone.trajectory.positions)
        np.testing.assert_array_equal(o.trajectory.health, alone.trajectory.health)
    # another seed is another start (and battle); the same seed, the same
    other_seed = full.evaluate([m(ATTACKER, NO_GRENADES, seed=1)])[0]
    assert not np.array_equal(other_seed.trajectory.positions[0], alone.trajectory.positions[0])


def test_random_targets_come_from_the_seed(full):
    tree = "F(A(attack random any), A(move toward random enemy any), A(move away random ally any))"
    a, b = full.evaluate([m(tree, tree, 5), m(tree, tree, 5)])
    np.testing.assert_array_equal(a.trajectory.positions, b.trajectory.positions)


def test_evolution_never_recompiles(full):
    rng = np.random.default_rng(12)
    space = Trees(init_depth=5)
    full.evaluate([Matchup(space.sample(rng, "red"), space.sample(rng, "blue"), 0)
                   for _ in range(4)])
    traces = B.TRACES["count"]
    for n in (4, 3, 2):  # new trees, other batch sizes padded to the same compiled size
        full.evaluate([Matchup(space.sample(rng, "red"), space.sample(rng, "blue"), 0)
                       for _ in range(n)])
    big = parse("F(" + ", ".join(["A(attack weakest archer)"] * 99) + ", A(stand))")
    full.evaluate([Matchup(big, big, 0)])
    assert B.TRACES["count"] == traces


def test_the_start_hides_each_side_from_the_other():
    pos = B.start_positions(0, 32)
    red, blue = pos[:160], pos[160:]
    gap = np.sqrt(((red[:, None] - blue[None]) ** 2).sum(-1)).min()
    assert 15 < gap < 20  # nobody sees an enemy, a step forward does
    np.testing.assert_allclose(red, blue * [1, -1] + [0, 100])  # Red mirrors Blue
    assert (pos >= 0).all() and (pos <= 100).all()


# -- rules, with hand-placed units (one per type and side) -------------------------------------

def placed(**where):
    """Parked positions with some units moved: ``red_archer=(x, y)``."""
    pos = parked()
    for name, xy in where.items():
        side, type_ = name.split("_")
        pos[unit(side, type_)] = xy
    return pos


@pytest.mark.parametrize("distance, seen", [(14.9, True), (15.1, False)])
def test_units_never_see_beyond_their_sight(rules, distance, seen):
    pos = placed(red_archer=(50, 50), blue_spearman=(50, 50 + distance))
    ps, _, _ = play(rules, "F(S(C(in_sight enemy any), A(move toward closest enemy any)), "
                    "A(stand))", STAND, pos)
    moved = ps[0, unit("red", "archer")] - pos[unit("red", "archer")]
    assert np.allclose(moved, [0, 2]) if seen else np.allclose(moved, [0, 0])
    # archers reach as far as they see: 15 m
    _, hs, _ = play(rules, "A(attack closest any)", STAND, pos)
    assert hs[0, unit("blue", "spearman")] == (21 if seen else 24)


def test_healers_restore_health_but_never_above_the_maximum(rules):
    pos = placed(red_spearman=(50, 50), red_healer=(50.5, 50), blue_archer=(50, 62))
    # Blue's archer shoots the spearman until it is below 75 %, marks it, then walks away
    blue = ("F(S(C(is_set_target t0), A(move away closest enemy any)), "
            "S(C(is_dying enemy 75), A(set_target t0 closest enemy any)), "
            "A(attack closest spearman))")
    s = unit("red", "spearman")
    _, healed, _ = play(rules, "F(A(heal weakest any), A(stand))", blue, pos)
    _, unhealed, _ = play(rules, STAND, blue, pos)
    assert unhealed[:, s].min() < 18 and unhealed[-1, s] < 24  # it was hurt
    assert healed[:, s].min() < 24 and healed[-1, s] == 24  # ... and healed back to full
    assert (healed <= MAX_HEALTH).all() and (unhealed <= MAX_HEALTH).all()
    gains = np.diff(healed[:, s])
    assert 2 in gains and 1 in gains  # 2 a step, and only 1 to reach the maximum


@pytest.mark.parametrize("thrower_y, self_hit", [(42.0, False), (46.0, True)])
def test_grenades_hit_every_unit_within_5_m_of_the_target(rules, thrower_y, self_hit):
    pos = placed(blue_spearman=(50, 50), blue_cavalry=(53, 50), blue_archer=(55.5, 50),
                 red_spearman=(50, 54.5), red_grenadier=(50, thrower_y))
    _, hs, _ = play(rules, "A(attack closest spearman)", STAND, pos)
    lost = MAX_HEALTH - hs[0]
    assert lost[unit("blue", "spearman")] == 1  # the target
    assert lost[unit("blue", "cavalry")] == 1  # 3 m from it
    assert lost[unit("blue", "archer")] == 0  # 5.5 m: outside the blast
    assert lost[unit("red", "spearman")] == 1  # allies are hit too (4.5 m)
    assert lost[unit("red", "grenadier")] == (1 if self_hit else 0)  # and the thrower, 4 m
    assert lost.sum() == 3 + self_hit
    # one throw every 3 steps (cooldown): steps 1, 4, 7, 10 of 12
    if not self_hit:
        assert MAX_HEALTH[unit("blue", "spearman")] - hs[-1, unit("blue", "spearman")] == 4


def test_melee_needs_reach_and_healers_do_not_attack(rules):
    pos = placed(red_spearman=(50, 50), red_healer=(50, 49.5), blue_cavalry=(50, 50.9),
                 blue_healer=(40, 50))
    _, hs, acts = play(rules, "A(attack closest any)", STAND, pos)
    assert hs[0, unit("blue", "cavalry")] == 11  # the spearman (1 m reach) hits; the healer not
    assert acts[0, B.ATTACK] == 12 and hs[0, unit("blue", "healer")] == 2
    far = placed(red_spearman=(50, 50), blue_cavalry=(50, 51.1))
    _, hs, _ = play(rules, "A(attack closest any)", STAND, far)
    assert hs[-1, unit("blue", "cavalry")] == 12


def test_set_target_and_go_to_stop_at_the_margin(rules):
    pos = placed(red_archer=(50, 50), red_spearman=(50, 60))
    tree = "F(S(C(is_set_target t0), A(go_to t0 25)), A(set_target t0 closest ally spearman))"
    ps, _, acts = play(rules, tree, STAND, pos)
    archer = ps[:, unit("red", "archer")]
    np.testing.assert_allclose(archer[0], [50, 50])  # step 1: the archer marks the spearman
    np.testing.assert_allclose(archer[1], [50, 52])  # then walks, 2 m a step
    # ... and stops 25 % of its sight (3.75 m) from the mark
    np.testing.assert_allclose(archer[-1], [50, 60 - 3.75], atol=1e-4)
    # units that never saw the spearman walk to the mark too: it is the side's
    cavalry = ps[-1, unit("red", "cavalry")]
    assert np.hypot(*(cavalry - [50, 60])) == pytest.approx(3.75, abs=1e-3)
    assert acts[0, B.GO_TO] > 0 and acts[0, B.SET_TARGET] > 0


def test_is_dying_reads_own_health(rules):
    pos = placed(red_spearman=(50, 50), blue_archer=(50, 60))
    red = "F(S(C(is_dying self 75), A(move away closest enemy any)), A(stand))"
    ps, hs, _ = play(rules, red, "A(attack closest spearman)", pos)
    s = unit("red", "spearman")
    first_move = int(np.argmax(ps[:, s, 1] != 50))
    # 24 -> 21 -> 18 -> 15: below 75 % after step 3, so it steps away at step 4
    assert hs[2, s] == 15 and first_move == 3


def test_a_bad_tree_is_an_invalid_outcome_with_its_reason(full):
    (o,) = full.evaluate([Matchup("F(A(stand)", parse(STAND), 0)])
    assert not o.valid and o.reason.startswith("bad red tree: ")
    (odd,) = full.evaluate([Matchup(parse(STAND), ["A", ["stand"]], 0)])
    assert not odd.valid and odd.reason == "bad blue tree: not a tree: list"
    (text,) = full.evaluate([Matchup(STAND, ATTACKER, 0)])  # text phenotypes are parsed
    assert text.valid and text.fitness_blue > 0.9


@pytest.mark.parametrize(("source", "steps", "true"), [
    ("them_from_me", 0, False),  # cavalry range 1 < 5 m
    ("them_from_me", 1, True),  # 1 + 1 x 6 m/step
    ("me_from_them", 0, True),  # the archer's range 15
])
def test_in_reach_measures_from_either_side_with_steps(rules, source, steps, true):
    pos = parked()
    pos[unit("red", "cavalry")] = [50, 50]
    pos[unit("blue", "archer")] = [50, 55]
    mark = "A(set_target t0 closest enemy any)"
    tree = f"F(S(C(in_reach enemy {source} {steps} any), {mark}), A(stand))"
    *_, atoms = rules.play_raw([(parse(tree), parse(STAND))], [0], pos[None])
    from game_parabellum import atomics as A

    marked = atoms[0, 0, A.IDS[("set_target", ("A", "closest", "foe", "any"))]]
    assert marked == (rules.n_steps if true else 0)
