"""Tests load only the plugins they name: never what happens to be installed on the host."""

import os

import pytest
from game import plugins
from hypothesis import HealthCheck, settings

# Hypothesis: ``ci`` (the default) is derandomized, so a property test passes or fails the same
# way on every run; ``HYPOTHESIS_PROFILE=dev`` draws new random examples, more of them, each run.
settings.register_profile("ci", derandomize=True, max_examples=300, deadline=None,
                          print_blob=True, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("dev", derandomize=False, max_examples=400, deadline=None,
                          print_blob=True, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))



@pytest.fixture(autouse=True)
def _only_example_plugin(monkeypatch):
    monkeypatch.setenv("GAME_LOAD_PLUGINS", "game-blotto")
    plugins.reset()
    yield
    plugins.reset()
