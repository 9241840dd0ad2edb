"""The openspiel tests load only game-openspiel, never what happens to be installed beside it
(``game_plugins`` is game-core's pytest fixture, ``game.testing``)."""

import pytest

pytest.importorskip("pyspiel")


@pytest.fixture(autouse=True)
def _only_the_openspiel_plugin(game_plugins):
    game_plugins("game-openspiel")
