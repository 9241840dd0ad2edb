"""Morphological speciation (game.studies.speciation): k-modes on categorical codes, species
per generation, first appearances and per-species means, on hand-computed cases."""

import numpy as np
import pytest
from game.studies import kmodes, mean_per_generation, one_hot, species_per_generation
from game.studies.speciation import column_modes, hamming, kmodes_from


def flipped(base, flips):
    """``base`` (25 codes) with ``flips`` as {position: new code}."""
    row = np.array(base, dtype=np.int64)
    for pos, value in flips.items():
        row[pos] = value
    return row


#: three obvious species of 5x5 bodies: all rigid (5 bodies), all orange (3), all sky blue
#: (3), each body one or two voxels away from its species' pure body, never at the same place
RIGID, ORANGE, SKY = [1] * 25, [3] * 25, [6] * 25
TOY = np.stack([
    flipped(RIGID, {0: 2}), flipped(RIGID, {1: 0, 2: 4}), flipped(RIGID, {3: 5}),
    flipped(ORANGE, {4: 1}), flipped(RIGID, {5: 0}), flipped(SKY, {6: 2, 7: 0}),
    flipped(ORANGE, {8: 6, 9: 0}), flipped(RIGID, {10: 6}), flipped(SKY, {11: 3}),
    flipped(ORANGE, {12: 2}), flipped(SKY, {13: 1}),
])
#: by hand: numbered by size, rigid (rows 0, 1, 2, 4, 7) is species 0; orange (3, 6, 9) and
#: sky blue (5, 8, 10) tie on size, and orange's first body comes first: 1, sky blue 2
EXPECTED = np.array([0, 0, 0, 1, 0, 2, 1, 0, 2, 1, 2])


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_kmodes_finds_the_three_obvious_species(seed):
    km = kmodes(TOY, 3, n_init=30, seed=seed)
    np.testing.assert_array_equal(km.labels, EXPECTED)
    # the modes are the pure bodies: every flip is at its own voxel, so the majority wins
    np.testing.assert_array_equal(km.modes, np.stack([RIGID, ORANGE, SKY]))
    np.testing.assert_array_equal(km.sizes(), [5, 3, 3])
    # cost: each body's flipped voxels (1, 2, 1, 1, 1, 2, 2, 1, 1, 1, 1)
    assert km.cost == 14


def test_kmodes_is_deterministic_for_a_seed():
    rng = np.random.default_rng(7)
    x = rng.integers(0, 7, size=(60, 25))
    a, b = kmodes(x, 5, n_init=5, seed=11), kmodes(x, 5, n_init=5, seed=11)
    np.testing.assert_array_equal(a.labels, b.labels)
    np.testing.assert_array_equal(a.modes, b.modes)
    assert a.cost == b.cost and a.k == 5
    # best of n_init: never worse than any single run from the same generator's first draw
    assert a.cost <= kmodes(x, 5, n_init=1, seed=11).cost


def test_one_iteration_by_hand():
    rows = np.array([[0, 0, 0], [0, 0, 1], [1, 1, 1], [1, 1, 0], [2, 2, 2]])
    km = kmodes_from(rows, np.array([[0, 0, 0], [1, 1, 1]]))
    # [2, 2, 2] is 3 from both modes: the lower cluster takes it
    np.testing.assert_array_equal(km.labels, [0, 0, 1, 1, 0])
    # cluster 0 = rows 0, 1, 4: columns (0,0,2) (0,0,2) (0,1,2) -> 0, 0, tie of three -> 0
    # cluster 1 = rows 2, 3: (1,1) (1,1) (1,0) -> 1, 1, tie -> the smaller, 0
    np.testing.assert_array_equal(km.modes, [[0, 0, 0], [1, 1, 0]])
    assert km.cost == 0 + 1 + 1 + 0 + 3
    assert km.n_iter == 2  # the second assignment changes nothing


def test_an_empty_cluster_takes_the_farthest_row():
    rows = np.array([[0, 0], [0, 0], [0, 1]])
    km = kmodes_from(rows, np.array([[0, 0], [5, 5]]))
    # every row is nearest [0, 0]; the empty cluster takes [0, 1], 1 away from it
    np.testing.assert_array_equal(km.labels, [0, 0, 1])
    np.testing.assert_array_equal(km.modes, [[0, 0], [0, 1]])
    assert km.cost == 0


def test_fewer_distinct_bodies_than_k_make_fewer_species():
    rows = np.array([[1, 2], [1, 2], [3, 4]])
    km = kmodes(rows, 5, seed=0)
    assert km.k == 2 and km.cost == 0
    np.testing.assert_array_equal(km.labels, [0, 0, 1])


@pytest.mark.parametrize("rows, k, message", [
    (np.zeros((0, 3), int), 2, "non-empty"),
    (np.array([[0, -1]]), 2, "non-negative"),
    (np.array([[0.5, 1.0]]), 2, "integer"),
    (np.array([[0, 1]]), 0, "at least 1"),
])
def test_bad_input_is_one_line(rows, k, message):
    with pytest.raises(ValueError, match=message):
        kmodes(rows, k)


def test_hamming_and_column_modes():
    np.testing.assert_array_equal(hamming(np.array([[0, 1, 2]]), np.array([[0, 1, 2], [2, 1, 0]])),
                                  [[0, 2]])
    np.testing.assert_array_equal(column_modes(np.array([[3, 1], [3, 2], [1, 2], [1, 1]])),
                                  [1, 1])  # ties: the smaller value


def test_one_hot_by_hand():
    np.testing.assert_array_equal(one_hot(np.array([[0, 2], [1, 0]]), 3),
                                  [[1, 0, 0, 0, 0, 1], [0, 1, 0, 1, 0, 0]])
    assert one_hot(np.array([[6] * 25]), 7).shape == (1, 175)
    with pytest.raises(ValueError, match="not below"):
        one_hot(np.array([[3]]), 3)


def test_species_per_generation_and_first_appearance():
    labels = [0, 0, 1, 2, 1, 0]
    generations = [1, 1, 1, 3, 3, 5]
    s = species_per_generation(labels, generations, 4)
    assert s.generations == (1, 3, 5)
    np.testing.assert_array_equal(s.counts, [[2, 1, 0, 0], [0, 1, 1, 0], [1, 0, 0, 0]])
    assert s.first == (1, 1, 3, None)
    # of the three species that appear, two are there in the first generation
    assert s.share_first() == pytest.approx(2 / 3)
    assert species_per_generation([0, 1], [2, 2], 2).share_first() == 1.0


def test_mean_per_generation_by_hand():
    means = mean_per_generation([0, 0, 1, 2, 1, 0], [1, 1, 1, 3, 3, 5],
                                [10.0, 20.0, 30.0, 40.0, 50.0, np.nan], 4)
    assert sorted(means) == [1, 3, 5]
    np.testing.assert_array_equal(means[1], [15.0, 30.0, np.nan, np.nan])
    np.testing.assert_array_equal(means[3], [np.nan, 50.0, 40.0, np.nan])
    assert np.isnan(means[5]).all()  # its one row has no value
