"""Configuration layers, their precedence, and the values --set understands."""

import pytest
from game.config import CORE_DEFAULTS, ConfigError, parse_sets, parse_value, resolve


def test_precedence_defaults_domain_preset_file_set_flags():
    # the blotto domain recommends n_task 10 over the core default 50
    assert CORE_DEFAULTS["n_task"] == 50 and resolve("blotto").n_task == 10
    assert resolve("blotto", ["me"]).n_task == 1  # a preset beats the domain
    assert resolve("blotto", ["me"], file={"n_task": 4}).n_task == 4  # the file beats presets
    assert resolve("blotto", ["me"], file={"n_task": 4}, sets={"n_task": 5}).n_task == 5
    assert resolve("blotto", sets={"seed": 1}, overrides={"seed": 2}).seed == 2
    # later presets beat earlier ones
    assert resolve("blotto", ["game-mo", "diversity-only"]).fitness == "diversity"


def test_set_values_are_toml_literals_or_strings():
    assert parse_value("3") == 3 and parse_value("0.5") == 0.5
    assert parse_value("true") is True and parse_value("[1, 2]") == [1, 2]
    assert parse_value("cosine") == "cosine" and parse_value('"3"') == "3"
    assert parse_sets(["budget=7", "domain.fields=3", "descriptor.metric=cosine"]) == {
        "budget": 7, "domain": {"fields": 3}, "descriptor": {"metric": "cosine"}}
    with pytest.raises(ConfigError, match="--set expects key=value"):
        parse_sets(["budget"])
    with pytest.raises(ConfigError, match="unknown config key 'dom.fields'; tables are"):
        parse_sets(["dom.fields=3"])


def test_ints_are_accepted_for_float_options_but_not_bools_for_ints():
    config = resolve("blotto", sets={"domain": {"sigma": 1}})
    assert config.domain["sigma"] == 1.0 and isinstance(config.domain["sigma"], float)
    with pytest.raises(ConfigError, match="'n_gen' must be of type int, got True"):
        resolve("blotto", sets={"n_gen": True})


def test_component_options_follow_the_chosen_component():
    config = resolve("blotto", overrides={"components": {"descriptor": "pixels"}})
    assert config.descriptor == {"frames": 5, "resolution": 16, "grayscale": False,
                                 "metric": "cosine"}
    assert resolve("blotto").descriptor == {"names": "", "metric": "euclidean",
                                              "per_side": False}


def test_config_round_trips_through_to_dict():
    config = resolve("blotto", ["game-cvt"], sets={"budget": 33, "domain": {"fields": 4}})
    again = resolve(None, file=config.to_dict())
    assert again == config


def test_zero_and_negative_limits():
    assert resolve("blotto", sets={"n_init": 0}).n_init == 0
    with pytest.raises(ConfigError, match="'budget' must be at least 1, got 0: "):
        resolve("blotto", sets={"budget": 0})
    for key in ("n_gen", "n_task", "n_cell", "batch_size", "checkpoint_every"):
        with pytest.raises(ConfigError, match=f"'{key}' must be at least 1"):
            resolve("blotto", sets={key: 0})


def test_a_domain_preset_refines_the_core_preset_of_the_same_name():
    from game import hookimpl, plugins

    class P:
        @hookimpl
        def register_domains(register):
            register("blotto-me", search_space="blotto", variation="blotto", evaluator="blotto",
                     renderer="blotto", descriptors=["features"],
                     presets={"me": {"n_cell": 7, "budget": 99}})

    plugins.register_plugin(P, "me-plugin")
    try:
        config = resolve("blotto-me", ["me"])
        # the core's me (each side once, one task), then the domain's own settings
        assert (config.sides, config.n_task, config.n_cell, config.budget) == (
            "each-once", 1, 7, 99)
        assert resolve("blotto", ["me"]).n_cell == resolve("blotto").n_cell
    finally:
        plugins.unregister_plugin("me-plugin")


def test_a_domain_prefixed_component_is_what_its_short_name_means_with_that_domain():
    from game import hookimpl, plugins
    from game.descriptors import FeaturesDescriptor

    class P:
        @hookimpl
        def register_descriptors(register):
            register("blotto-margins", FeaturesDescriptor, options={"names": "margins"})

        @hookimpl
        def register_domains(register):
            register("other", search_space="blotto", variation="blotto", evaluator="blotto",
                     descriptors=["features"])

    plugins.register_plugin(P, "prefixed-plugin")
    try:
        short = resolve("blotto", overrides={"components": {"descriptor": "margins"}})
        assert short.components["descriptor"] == "blotto-margins"
        assert short.descriptor == {"names": "margins"}
        assert resolve("blotto", overrides={"components": {"descriptor": "blotto-margins"}}
                       ).components["descriptor"] == "blotto-margins"
        # another domain does not see blotto's short name
        with pytest.raises(ConfigError, match="unknown descriptor 'margins'"):
            resolve("other", overrides={"components": {"descriptor": "margins"}})
    finally:
        plugins.unregister_plugin("prefixed-plugin")
