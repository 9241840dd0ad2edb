"""Tests load only the plugins they name: never what happens to be installed on the host."""

import pytest
from game import plugins


@pytest.fixture(autouse=True)
def _only_example_plugin(monkeypatch):
    monkeypatch.setenv("GAME_LOAD_PLUGINS", "game-blotto")
    plugins.reset()
    yield
    plugins.reset()
