"""The core's conformance suite, run on the wrestling domain."""

from game.testing import DomainConformance


class TestWrestlingConformance(DomainConformance):
    domain = "wrestling"
    plugins = "game-wrestling"


class TestShortDuelsOnALargerGrid(DomainConformance):
    domain = "wrestling"
    plugins = "game-wrestling"
    options = {"steps": 60, "grid": 6, "probes": 3, "frame_size": 96}
