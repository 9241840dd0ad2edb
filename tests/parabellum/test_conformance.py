"""The core's conformance suite, run on the Parabellum domain."""

from game.testing import DomainConformance

from .conftest import SMALL


class TestParabellumConformance(DomainConformance):
    domain = "parabellum"
    plugins = "game-parabellum"
    options = SMALL
    n_determinism = 16  # a battle batch costs ~0.5 s here; 16 matchups = 2 batches, played twice
