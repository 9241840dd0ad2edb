"""Robot bodies: validity, EvoGym-like sampling, and mutations that keep bodies valid."""

import numpy as np
import pytest
from game_wrestling import Bodies, Mutation, morphology
from game_wrestling.morphology import invalid_reason, is_connected, mutate_once
from hypothesis import given, settings
from hypothesis import strategies as st

seeds = st.integers(min_value=0, max_value=2**32 - 1)


@given(seeds)
@settings(max_examples=60, deadline=None)
def test_sampled_bodies_are_always_valid(seed):
    g = morphology.sample(np.random.default_rng(seed))
    assert g.shape == (5, 5) and g.dtype == np.int8
    assert invalid_reason(g) is None
    assert np.isin(g, (3, 4, 5, 6)).any() and is_connected(g)


@given(seeds, st.integers(min_value=1, max_value=12))
@settings(max_examples=60, deadline=None)
def test_mutated_bodies_are_always_valid_and_close_to_their_parent(seed, generations):
    rng = np.random.default_rng(seed)
    space, variation = Bodies(), Mutation(mutations=3)
    parent = space.sample(rng, "red")
    for _ in range(generations):
        child = variation.vary([parent], rng, "red", space)
        assert space.validate(child, "red") is None
        assert np.count_nonzero(child != parent) <= 3  # k = 3 one-voxel mutations
        parent = child


@given(seeds)
@settings(max_examples=40, deadline=None)
def test_mutation_never_removes_the_last_actuator_nor_disconnects(seed):
    rng = np.random.default_rng(seed)
    # a chain of rigid voxels hanging off one actuator: most deletions would disconnect it
    g = np.zeros((5, 5), np.int8)
    g[2, :] = [1, 1, 3, 1, 1]
    for _ in range(30):
        g = mutate_once(g, rng)
        assert invalid_reason(g) is None


def test_the_three_mutations_are_about_equally_likely():
    rng = np.random.default_rng(0)
    g = np.zeros((5, 5), np.int8)
    g[1:4, 1:4] = [[1, 2, 1], [2, 3, 2], [1, 2, 1]]  # room to add, voxels to delete
    kinds = {"add": 0, "delete": 0, "change": 0}
    for _ in range(3000):
        child = mutate_once(g, rng)
        diff = np.count_nonzero(child) - np.count_nonzero(g)
        kinds["add" if diff > 0 else "delete" if diff < 0 else "change"] += 1
    for count in kinds.values():
        assert abs(count / 3000 - 1 / 3) < 0.04, kinds


def test_sampling_follows_evogym_weights():
    rng = np.random.default_rng(1)
    bodies = np.stack([morphology.sample(rng) for _ in range(400)])
    share = np.bincount(bodies.ravel(), minlength=7) / bodies.size
    # rejection keeps connected bodies, so empty voxels are rarer than the 0.6/1.4 drawn ...
    assert 0.25 < share[0] < 0.43
    # ... but the non-empty materials keep their proportions: rigid = soft = 2 x each actuator
    filled = share[1:] / share[1:].sum()
    np.testing.assert_allclose(filled, [0.25, 0.25, 0.125, 0.125, 0.125, 0.125], atol=0.03)


@pytest.mark.parametrize("genome, reason", [
    (np.zeros((5, 5)), "at least one actuated voxel"),
    (np.array([[3, 0, 0, 0, 1]] + [[0] * 5] * 4), "4-connected"),
    (np.array([[3, 0, 0, 0, 0], [0, 1, 0, 0, 0]] + [[0] * 5] * 3), "4-connected"),  # diagonal
    (np.full((5, 5), 7), "voxel types must be in 0..6"),
    (np.full((4, 4), 3), "expected a 5x5 grid"),
    (np.full((5, 5), 3.5), "integers"),
])
def test_invalid_bodies_say_why(genome, reason):
    assert reason in Bodies().validate(genome, "blue")


def test_size_is_the_number_of_voxels_and_json_is_rows():
    g = np.zeros((5, 5), np.int8)
    g[4, :3] = [1, 3, 2]
    space = Bodies()
    assert space.size(g) == 3.0
    assert space.to_json(g)[4] == [1, 3, 2, 0, 0]
    np.testing.assert_array_equal(space.from_json(space.to_json(g)), g)


def test_bad_options_are_refused():
    with pytest.raises(ValueError, match="domain.mutations"):
        Mutation(mutations=0)
    with pytest.raises(ValueError, match="domain.grid"):
        Bodies(grid=0)
