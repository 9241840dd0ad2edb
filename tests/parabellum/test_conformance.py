"""The core's conformance suite, run on the Parabellum domain."""

from game.testing import DomainConformance

from .conftest import SMALL


class TestParabellumConformance(DomainConformance):
    domain = "parabellum"
    plugins = "game-parabellum"
    options = SMALL
