"""The openspiel domain passes the conformance suite on a perfect- and an imperfect-
information game."""

from game.testing import DomainConformance


class TestConnectFour(DomainConformance):
    domain = "openspiel"
    plugins = "game-openspiel"
    options = {"game": "connect_four", "hidden": "16"}
    n_determinism = 16


class TestKuhnPokerSampled(DomainConformance):
    domain = "openspiel"
    plugins = "game-openspiel"
    options = {"game": "kuhn_poker", "sampling": "sample", "rounds": 4}
    n_determinism = 16
