"""The handcrafted descriptor's bounds, from the arena a valid duel stays in, and its labels:
they hold on seeded duels (the descriptor's own numbers, before any clipping)."""

import math

import numpy as np
import pytest
from game.components import axis_labels, bounds_array
from game.config import build, resolve
from game.executors import EvaluationJob
from game.model import Matchup
from game_wrestling.descriptors import handcrafted_bounds

SEEDS = (0, 1, 2)


def test_the_bounds_follow_the_arena_and_the_duel_length(wrestling):
    d = build(resolve("wrestling", overrides={
        "components": {"descriptor": "handcrafted"}, "domain": {"steps": 60}})).descriptor
    # points within 15 + 1 voxels of the centre and above -1.3: a centre of mass moves at
    # most 32 voxels in 60 steps of 1/30 s (16 voxels/s), and sits no lower than -1.3 / 2
    speed = 32 / (60 / 30)
    one = [[-speed, speed], [-0.65, math.inf], [0, math.inf]]
    np.testing.assert_allclose(bounds_array(d), one + one)
    assert handcrafted_bounds(30.0, 60) == tuple(map(tuple, bounds_array(d)))
    assert axis_labels(d) == ("velocity (Red)", "height (Red)", "bounce (Red)",
                              "velocity (Blue)", "height (Blue)", "bounce (Blue)")
    assert d.out_of_bounds == "clip"


@pytest.mark.parametrize("seed", SEEDS)
def test_every_behaviour_of_seeded_duels_is_within_the_bounds(wrestling, seed):
    comps = build(resolve("wrestling", overrides={
        "components": {"descriptor": "handcrafted"}, "domain": {"steps": 60}}))
    d, space = comps.descriptor, comps.search_space
    rng = np.random.default_rng(seed)
    matchups = [Matchup(space.sample(rng, "red"), space.sample(rng, "blue"), seed)
                for _ in range(4)]
    outcomes = [o for o in EvaluationJob(comps.evaluator, None, ())(matchups) if o.valid]
    assert outcomes
    b = d.describe(outcomes, None)
    bounds = bounds_array(d).astype(np.float32)
    assert ((b >= bounds[:, 0]) & (b <= bounds[:, 1])).all(), b
