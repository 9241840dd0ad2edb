"""The handcrafted (both variants) and positions descriptors declare [0, 1] in every
dimension, with named axes for handcrafted: they hold on seeded battles."""

import numpy as np
import pytest
from game.components import axis_labels, bounds_array
from game.config import build, resolve
from game.executors import EvaluationJob
from game.model import Matchup
from game_parabellum import parse

DESCRIPTORS = [("handcrafted", {}, ("mean health (Red)", "time to decision",
                                    "mean health (Blue)", "time to decision")),
               ("handcrafted", {"variant": "ours"}, ("remaining health", "time to decision")),
               ("positions", {}, None)]


#: the battles: 8 units per type and side close together (they meet and fight), 100 steps
SHAPE = {"units": 8, "batch": 4, "geometry": "near", "probes": 3, "frame_size": 64}
#: attack the closest enemy in reach, else go for one in sight, else spread out (and so meet)
ATTACKER = ("F(A(attack closest any), A(move toward closest enemy any), "
            "A(move away closest ally any))")


@pytest.fixture(scope="module")
def battles():
    """Seeded battles, their outcomes, played once: the domain's hand-written trees and an
    attacker against one another (health and time spread: a standing side is wiped out)."""
    with pytest.MonkeyPatch.context() as mp:
        from game import plugins

        mp.setenv("GAME_LOAD_PLUGINS", "game-parabellum")
        plugins.reset()
        comps = build(resolve("parabellum", overrides={"domain": dict(SHAPE)}))
        space = comps.search_space
        stand, *classic = space.named_genomes("red")["classic"]
        attacker = parse(ATTACKER)
        pairs = [(attacker, stand), (classic[0], classic[2]), (attacker, attacker),
                 (classic[1], attacker)]
        matchups = [Matchup(space.express(r, "red"), space.express(b, "blue"), seed)
                    for seed in (0, 1) for r, b in pairs]
        outcomes = [o for o in EvaluationJob(comps.evaluator, None, ())(matchups) if o.valid]
        plugins.reset()
    assert len(outcomes) == 8
    return outcomes


@pytest.mark.parametrize(("name", "options", "labels"), DESCRIPTORS)
def test_every_behaviour_of_seeded_battles_is_within_0_1(parabellum, battles, name, options,
                                                        labels):
    d = build(resolve("parabellum", overrides={
        "domain": dict(SHAPE), "components": {"descriptor": name},
        "descriptor": options})).descriptor
    np.testing.assert_array_equal(bounds_array(d), [[0, 1]] * d.dim)
    if labels is not None:
        assert axis_labels(d) == labels
    b = d.describe(battles, None)
    assert b.shape == (len(battles), d.dim)
    assert ((b >= 0) & (b <= 1)).all(), b
    if name == "handcrafted":  # the battles do spread over the bounds, not pinned to an edge
        assert b.min() < 0.7 and len(np.unique(b)) > 4
