"""The neural controller (domain.controller=neural): same rules as the trees, deterministic."""

import numpy as np
import pytest
from game.config import ConfigError, build, resolve
from game.model import Matchup
from game.testing import DomainConformance, outcome_differences
from game_parabellum import ACTIONS, Battle, Mutation, Trees, make_search_space, parse
from game_parabellum import atomics as A

from .conftest import MAX_HEALTH

STEPS = 12
#: attack the closest enemy in reach, else walk toward the closest one in sight: as a tree,
#: and as a network's preference order over its action head (higher logit first)
CHASER_TREE = "F(A(attack closest any), A(move toward closest enemy any), A(stand))"
CHASER = {"attack closest any": 3.0, "move toward closest enemy any": 2.0, "stand": 1.0}


@pytest.fixture(scope="module")
def net():
    """Linear networks (no hidden layer), one unit per type per side, 12 steps."""
    return Battle(units=1, steps=STEPS, batch=4, geometry="near", controller="neural",
                  hidden="")


def prefer(ev, logits: dict[str, float]) -> np.ndarray:
    """A network whose logits ignore the observation: only the output biases are set."""
    w = np.zeros(ev.mlp.n_params, np.float32)
    bias = w[-len(ACTIONS):]  # the last layer's biases come last in the flat layout
    for action, value in logits.items():
        bias[ACTIONS.index(action)] = value
    return w


def facing() -> np.ndarray:
    """``(10, 2)``: Red's five units on a row at y = 50, Blue's 5 m above: all in sight
    (15 m), the archers and grenadiers in reach, the others not."""
    x = 30.0 + 10.0 * np.arange(5)
    return np.concatenate([np.stack([x, np.full(5, 50.0)], 1),
                           np.stack([x, np.full(5, 55.0)], 1)]).astype(np.float32)


def play(ev, red, blue, seed=0):
    ps, hs, acts, start, atoms = ev.play_raw([(red, blue)], [seed], facing()[None])
    return ps[0], hs[0], acts[0], atoms[0]


def test_a_network_that_prefers_standing_leaves_every_unit_in_place(net):
    stand = prefer(net, {"stand": 5.0})
    ps, hs, acts, atoms = play(net, stand, stand)
    assert np.array_equal(ps, np.broadcast_to(facing(), ps.shape))  # nobody moved
    assert np.array_equal(hs[-1], MAX_HEALTH)  # nobody was hurt
    assert acts[:, 0].tolist() == [STEPS] * 10  # every unit stood at every step
    # the activation record counts stand (atomic 150) for each side's 5 units x 12 steps
    assert atoms[0, A.STAND] == atoms[1, A.STAND] == 5 * STEPS
    assert atoms.sum() == 2 * 5 * STEPS


def test_an_invalid_preferred_action_falls_to_the_next_valid_one(net):
    # a healer's heal needs a damaged ally in reach: nobody is damaged, so the next best
    # action (stand) is played, never the invalid one
    ev = net
    w = prefer(ev, {"heal weakest any": 9.0, "stand": 1.0})
    ps, hs, acts, atoms = play(ev, w, w)
    assert acts[:, 2].sum() == 0 and acts[:, 0].tolist() == [STEPS] * 10
    assert np.array_equal(hs[-1], MAX_HEALTH)


def test_a_network_that_prefers_attacking_plays_exactly_as_the_tree(net):
    chaser = prefer(net, CHASER)
    stand = prefer(net, {"stand": 5.0})
    ps, hs, acts, atoms = play(net, chaser, stand)
    assert hs[-1, 5:].sum() < MAX_HEALTH[5:].sum()  # Blue was hurt
    assert acts[5:, 1:].sum() == 0  # Blue only stood (while alive)
    assert acts[:5, 1].sum() > 0 and acts[:5, 3].sum() > 0  # Red attacked and walked
    # the same preferences written as a tree, in the tree battle: the same battle
    tree = Battle(units=1, steps=STEPS, batch=4, geometry="near")
    t_ps, t_hs, t_acts, _, t_atoms = tree.play_raw([(parse(CHASER_TREE), parse("A(stand)"))],
                                                   [0], facing()[None])
    assert np.array_equal(ps, t_ps[0]) and np.array_equal(hs, t_hs[0])
    assert np.array_equal(acts, t_acts[0]) and np.array_equal(atoms, t_atoms[0])


def test_a_tree_meets_a_network_in_one_battle(net):
    """What a study's joint round-robin plays: Red's tree against Blue's network."""
    stand = prefer(net, {"stand": 5.0})
    ps, hs, acts, atoms = play(net, parse(CHASER_TREE), stand)
    n_ps, n_hs, *_ = play(net, prefer(net, CHASER), stand)
    assert np.array_equal(ps, n_ps) and np.array_equal(hs, n_hs)
    assert acts[5:, 1:].sum() == 0  # Blue's network only stood


def test_a_duel_does_not_depend_on_its_batch_or_its_batch_mates(net):
    space = make_search_space(controller="neural", hidden="")
    rng = np.random.default_rng(1)
    red, blue = space.sample(rng, "red"), space.sample(rng, "blue")
    alone = net.evaluate([Matchup(red, blue, 3)])
    mates = [Matchup(space.sample(rng, "red"), space.sample(rng, "blue"), 3) for _ in range(2)]
    tree = Matchup(parse(CHASER_TREE), blue, 3)
    mixed = net.evaluate([mates[0], tree, Matchup(red, blue, 3), mates[1]])
    assert not outcome_differences(alone, mixed[2:3])
    assert not outcome_differences(net.evaluate([tree]), mixed[1:2])
    assert alone[0].valid and alone[0].features["actions_red"][1:].sum() > 0  # it acted


def test_bad_weights_are_an_invalid_outcome_of_one_line(net):
    good = prefer(net, {"stand": 1.0})
    short, nan = good[:-1], good.copy()
    nan[3] = np.nan
    out = net.evaluate([Matchup(short, good, 0), Matchup(good, nan, 0), Matchup(good, good, 0)])
    assert not out[0].valid and "bad red network: expected 858 weights" in out[0].reason
    assert not out[1].valid and "finite" in out[1].reason
    assert out[2].valid


def test_the_option_and_the_networks_options_refuse_bad_values_in_one_line(parabellum):
    with pytest.raises(ConfigError, match=r"domain.controller.*bt.*neural") as info:
        resolve("parabellum", overrides={"domain": {"controller": "nn"}})
    assert "\n" not in str(info.value)
    with pytest.raises(ConfigError) as info:
        build(resolve("parabellum", overrides={"domain": {"controller": "neural",
                                                          "hidden": "32,x"}}))
    assert "\n" not in str(info.value) and "hidden" in str(info.value)


def test_the_controller_picks_every_component_and_bt_stays_the_trees(parabellum):
    bt = build(resolve("parabellum"))
    assert isinstance(bt.search_space, Trees) and isinstance(bt.variation, Mutation)
    assert bt.evaluator.phenotype == "parabellum-tree" and bt.evaluator.controller == "bt"
    nn = build(resolve("parabellum", overrides={"domain": {"controller": "neural",
                                                           "hidden": "16"}}))
    assert nn.search_space.encoding == nn.search_space.phenotype == "neural-mlp"
    assert nn.variation.encoding == "neural-mlp" and nn.variation.n_parents == 2
    assert nn.evaluator.phenotype == "neural-mlp"
    # 38 observations -> 16 -> 22 actions: weights and biases
    assert nn.search_space.mlp("red").n_params == 38 * 16 + 16 + 16 * 22 + 22
    genome = nn.search_space.sample(np.random.default_rng(0), "red")
    assert nn.search_space.size(genome) == 38 * 16 + 16 * 22  # non-zero connections


class TestNeuralParabellumConformance(DomainConformance):
    domain = "parabellum"
    plugins = "game-parabellum"
    options = {"units": 1, "steps": 10, "probes": 2, "batch": 4, "frame_size": 32,
               "controller": "neural", "hidden": "8"}
    n_determinism = 8
