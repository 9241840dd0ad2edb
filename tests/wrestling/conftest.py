"""Fixtures of the wrestling tests: robots with a known behaviour, the plugin's registry."""

import numpy as np
import pytest

#: a random robot found by sampling 300 bodies: it gallops to the centre in about 110 steps
WALKER = np.array([[6, 6, 2, 0, 5],
                   [3, 5, 0, 0, 1],
                   [1, 1, 6, 4, 4],
                   [2, 0, 0, 1, 0],
                   [2, 0, 0, 0, 0]], dtype=np.int8)
#: rigid and soft voxels around one vertical actuator, left-right symmetric: it twitches in place
TWITCHER = np.array([[0, 0, 0, 0, 0],
                     [0, 0, 0, 0, 0],
                     [0, 1, 2, 1, 0],
                     [0, 2, 4, 2, 0],
                     [0, 1, 2, 1, 0]], dtype=np.int8)


@pytest.fixture
def walker():
    """A robot that gallops to the centre (a copy: tests may not change the original)."""
    return WALKER.copy()


@pytest.fixture
def twitcher():
    """A robot that twitches in place."""
    return TWITCHER.copy()


@pytest.fixture
def wrestling(game_plugins):
    """The registry with only the wrestling plugin loaded."""
    return game_plugins("game-wrestling")
