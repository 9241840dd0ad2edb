"""Every VEM descriptor declares [-1, 1] in each dimension (each frame's embedding is unit
norm), clipped rather than invalid past it: the bounds hold on frames of seeded duels."""

import numpy as np
import pytest
from game.components import bounds_array
from game.config import build, resolve
from game.executors import EvaluationJob
from game.model import Matchup

DESCRIPTORS = ["clip", "efficientnet-lite0"]


@pytest.mark.parametrize("name", DESCRIPTORS)
def test_behaviours_of_seeded_duels_are_within_minus_1_1(clip_plugins, tiny_clip, name):
    options = {"frames": 2, **({"model": str(tiny_clip)} if name == "clip" else {})}
    comps = build(resolve("blotto", overrides={"components": {"descriptor": name},
                                               "descriptor": options}))
    d, space = comps.descriptor, comps.search_space
    np.testing.assert_array_equal(bounds_array(d), [[-1, 1]] * d.dim)
    assert d.out_of_bounds == "clip"
    job = EvaluationJob(comps.evaluator, comps.renderer, comps.timesteps)
    for seed in (0, 1):
        rng = np.random.default_rng(seed)
        matchups = [Matchup(space.sample(rng, "red"), space.sample(rng, "blue"), seed)
                    for _ in range(3)]
        outcomes = [o for o in job(matchups) if o.valid]
        b = d.describe(outcomes, np.stack([o.frames for o in outcomes]))
        assert b.shape == (3, d.dim)
        assert (np.abs(b) <= 1).all() and np.abs(b).max() > 0.05
