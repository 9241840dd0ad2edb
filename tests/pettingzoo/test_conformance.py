"""Both shipped configurations pass the conformance suite every domain plugin runs."""

from game.testing import DomainConformance


class TestConnectFourGreedyConformance(DomainConformance):
    domain = "pettingzoo"
    plugins = "game-pettingzoo"
    options = {"env": "connect-four", "sampling": "greedy", "hidden": "8"}
    n_determinism = 16
    n_fresh_process = 2


class TestConnectFourSamplingConformance(DomainConformance):
    """Sampled actions (connect-four's default) draw from each duel's own generator: still
    deterministic."""

    domain = "pettingzoo"
    plugins = "game-pettingzoo"
    options = {"env": "connect-four", "hidden": "8"}
    n_determinism = 16
    n_fresh_process = 2


class TestSimplePushConformance(DomainConformance):
    domain = "pettingzoo"
    plugins = "game-pettingzoo"
    options = {"env": "simple-push", "max_steps": 10, "hidden": "8"}
    n_determinism = 8
    n_fresh_process = 2
