"""Plugin loading: entry points, GAME_LOAD_PLUGINS, built-ins, check_pending, overrides."""

import json

import pytest
from click.testing import CliRunner
from game import hookimpl, plugins
from game.cli import cli


def test_builtins_and_the_example_plugin_are_listed_as_json():
    result = CliRunner().invoke(cli, ["plugins"])
    assert result.exit_code == 0
    data = {p["name"]: p for p in json.loads(result.output)}
    assert data["blotto"]["distribution"] == "game-blotto"
    assert data["blotto"]["version"] == "0.1.0"
    assert data["blotto"]["components"]["domains"] == ["blotto"]
    core = data["game.builtins"]
    assert core["distribution"] == "game-core"
    assert core["components"]["archives"] == ["growing", "cvt", "cvt-data", "single"]
    assert core["components"]["executors"] == ["serial", "process", "dask"]
    assert core["components"]["descriptors"] == ["features", "pixels"]


def test_empty_game_load_plugins_loads_only_the_builtins(monkeypatch):
    monkeypatch.setenv("GAME_LOAD_PLUGINS", "")
    plugins.reset()
    reg = plugins.registry()
    assert reg.names("domains") == []
    assert reg.names("archives") == ["cvt", "cvt-data", "growing", "single"]


def test_plugins_load_once_lazily():
    first = plugins.plugin_manager()
    assert plugins.plugin_manager() is first
    assert plugins.registry() is plugins.registry()


def test_a_misspelled_hook_fails_loudly():
    class Typo:
        @hookimpl
        def register_descriptor(register):  # missing the final "s"
            pass

    with pytest.raises(Exception, match="register_descriptor"):
        plugins.register_plugin(Typo, "typo")
    plugins.unregister_plugin("typo")


def test_unknown_component_names_the_choices():
    with pytest.raises(plugins.UnknownComponent, match="unknown archive 'grown'; choose from: "
                                                       "cvt, cvt-data, growing, single"):
        plugins.registry().get("archives", "grown")
