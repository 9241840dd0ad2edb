"""The example's tests load only the example plugin, never what happens to be installed
beside it (``game_plugins`` is game-core's pytest fixture, ``game.testing``)."""

import pytest


@pytest.fixture(autouse=True)
def _only_the_example_plugin(game_plugins):
    game_plugins("game-blotto")
