"""The PettingZoo adapter's tests load only game-pettingzoo (``game_plugins`` is game-core's
pytest fixture, ``game.testing``), never what happens to be installed beside it."""

import numpy as np
import pytest
from game import Matchup


@pytest.fixture(autouse=True)
def _only_the_pettingzoo_plugin(game_plugins):
    game_plugins("game-pettingzoo")


def column_policy(mlp, column: int, n_actions: int = 7) -> np.ndarray:
    """Weights of ``mlp`` (any hidden widths) whose logits are constant with a maximum at
    ``column``: every weight 0, the output bias 1 at ``column`` and 0 elsewhere."""
    g = np.zeros(mlp.n_params, dtype=np.float32)
    g[mlp.n_params - n_actions + column] = 1.0
    return g


def play(evaluator, red, blue, seed=0):
    """The outcome of one duel."""
    (outcome,) = evaluator.evaluate([Matchup(red, blue, seed)])
    return outcome
