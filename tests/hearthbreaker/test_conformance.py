"""The core's conformance suite, run on the hearthbreaker domain."""

from game.testing import DomainConformance


class TestHearthbreakerConformance(DomainConformance):
    domain = "hearthbreaker"
    plugins = "game-hearthbreaker"
    options = {"n_duels": 10}


class TestOtherClassesAndRandomAgents(DomainConformance):
    domain = "hearthbreaker"
    plugins = "game-hearthbreaker"
    options = {"red_class": "mage", "blue_class": "priest", "n_duels": 4, "agent": "random",
               "max_turns": 30}
