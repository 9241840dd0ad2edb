"""Tests load only the plugins they name: never what happens to be installed on the host."""

import os

import pytest
from game import plugins
from hypothesis import HealthCheck, settings

# Hypothesis: ``ci`` (the default) is derandomized, so a property test passes or fails the same
# way on every run; ``HYPOTHESIS_PROFILE=dev`` draws new random examples, more of them, each run.
# Where a test does not set max_examples itself, ci's 300 is what it takes for the archive
# properties to catch a growing archive that skips hole repair on every draw: random runs of
# 100 examples caught it 8 times in 10, of 400 10 in 10.
settings.register_profile("ci", derandomize=True, max_examples=300, deadline=None,
                          print_blob=True, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", derandomize=False, max_examples=1000, deadline=None,
                          print_blob=True, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))



@pytest.fixture(autouse=True)
def _only_example_plugin(monkeypatch):
    monkeypatch.setenv("GAME_LOAD_PLUGINS", "game-blotto")
    plugins.reset()
    yield
    plugins.reset()
