"""Both shipped configurations pass the conformance suite every domain plugin runs."""

from game.testing import DomainConformance


class TestConnectFourConformance(DomainConformance):
    domain = "pettingzoo"
    plugins = "game-pettingzoo"
    options = {"env": "connect-four", "hidden": "8"}
    n_determinism = 16
    n_fresh_process = 2


class TestConnectFourSamplingConformance(DomainConformance):
    """Sampled actions draw from each duel's own generator: still deterministic."""

    domain = "pettingzoo"
    plugins = "game-pettingzoo"
    options = {"env": "connect-four", "sampling": "sample", "hidden": "8"}
    n_determinism = 16
    n_fresh_process = 0


class TestSimpleTagConformance(DomainConformance):
    domain = "pettingzoo"
    plugins = "game-pettingzoo"
    options = {"env": "simple-tag", "max_steps": 10, "hidden": "8"}
    n_determinism = 8
    n_fresh_process = 2
