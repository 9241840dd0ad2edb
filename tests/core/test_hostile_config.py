"""Hostile settings (issue #15, item 5): each is refused with one Error: line before the run
directory is written, never accepted and then crashed on (or hung on) mid-run."""

import math

import pytest
from click.testing import CliRunner
from game import Option
from game.cli import cli
from game.config import ConfigError, build, resolve


def refused(tmp_path, *args):
    """Run ``game run --plugin blotto ARGS`` and return its one Error: line (asserting exit
    status 2 and that the run directory was never created)."""
    out = tmp_path / "run"
    result = CliRunner().invoke(cli, ["run", "--plugin", "blotto", "--executor", "serial",
                                      "--quiet", *args, "--out", str(out)])
    lines = result.output.strip().splitlines()
    assert result.exit_code == 2, result.output
    assert len(lines) == 1 and lines[0].startswith("Error: "), result.output
    assert not out.exists()
    return lines[0]


@pytest.mark.parametrize("args, message", [
    # SeedSequence refuses negative seeds mid-run; duel seeds are uint32 in parabellum
    (["--seed", "-1"], "config key 'seed' must be at least 0, got -1"),
    (["--seed", str(2**32)], f"config key 'seed' must be at most {2**32 - 1}, got {2**32}"),
    (["--set", "eval_seed=-2"], "config key 'eval_seed' must be at least -1, got -2"),
    # numpy's normal(scale < 0) crashed after the store was written; nan ran "fine"
    (["--set", "domain.sigma=-1"], "config key 'domain.sigma' must be at least 0, got -1.0"),
    (["--set", "domain.sigma=nan"], "config key 'domain.sigma' must be a finite number, got nan"),
    (["--set", "domain.sigma=inf"], "config key 'domain.sigma' must be a finite number, got inf"),
    (["--set", "domain.noise=3"], "config key 'domain.noise' must be at most 1, got 3.0"),
    (["--set", "domain.fields=100000000"],
     "config key 'domain.fields' must be at most 1000, got 100000000"),
    (["--set", "domain.steps=0"], "config key 'domain.steps' must be at least 1, got 0"),
    # budget 0 leaves generation 1 without elites: refused up front with the reason
    (["--set", "budget=0"], "config key 'budget' must be at least 1, got 0"),
    (["--set", "n_gen=10000000"], "config key 'n_gen' must be at most 1000000"),
    # 50 frames of a 10-step duel: duplicated frames, a descriptor with repeated dimensions
    (["--descriptor", "pixels", "--set", "descriptor.frames=50"],
     "descriptor.frames is 50, more than the 10 steps of evaluator 'blotto'"),
])
def test_a_bad_value_is_refused_naming_the_key_the_bound_and_the_value(tmp_path, args,
                                                                       message):
    assert message in refused(tmp_path, *args)


def test_budget_zero_says_why(tmp_path):
    line = refused(tmp_path, "--set", "budget=0")
    assert "new evaluations" in line


@pytest.mark.parametrize("args", [
    # the archives' n_task x n_cell^2 distance matrices: 4 PB
    ["--set", "n_task=100000", "--set", "n_cell=100000"],
    # a million tasks: a tournament of 10^12 duels held for the bootstrap
    ["--set", "n_task=1000000", "--set", "n_cell=1"],
    # batches of 64 x 100 frames of 2048 x 2048 pixels, 2 x 10^7-D behaviours: ~700 GB
    ["--descriptor", "pixels", "--set", "domain.frame_size=2048", "--set", "domain.steps=100",
     "--set", "descriptor.frames=100", "--set", "descriptor.resolution=256",
     "--set", "n_cell=100"],
])
def test_a_configuration_too_big_for_this_machine_is_refused_with_its_estimate(tmp_path, args):
    line = refused(tmp_path, *args)
    assert "of memory" in line and "GiB" in line and "this machine has" in line


def test_the_memory_estimate_counts_the_archives(monkeypatch):
    from game import config as cfg

    comps = build(resolve("blotto", sets={"n_task": 10, "n_cell": 20}))
    small = cfg.estimate_memory(resolve("blotto", sets={"n_task": 10, "n_cell": 20}), comps)
    big = cfg.estimate_memory(resolve("blotto", sets={"n_task": 10, "n_cell": 2000}), comps)
    assert big["archive"] > 100 * small["archive"]  # the n_cell^2 distance matrices
    monkeypatch.setattr(cfg, "physical_memory", lambda: 1000)
    with pytest.raises(ConfigError, match=r"needs about [\d.]+ KiB of memory \(.*\), more "
                                          r"than the 1000 B this machine has"):
        build(resolve("blotto"))


def test_a_config_file_that_is_not_utf8_is_one_line(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_bytes(b"n_gen = 2\n# caf\xe9\n")
    line = refused(tmp_path, "--config", str(path))
    assert f"config file {path} is not UTF-8 text" in line


def test_nan_and_inf_in_a_toml_file_are_refused(tmp_path):
    path = tmp_path / "nan.toml"
    path.write_text("[domain]\nnoise = nan\n")
    assert "'domain.noise' must be a finite number, got nan" in refused(tmp_path, "--config",
                                                                       str(path))


def test_an_option_may_allow_non_finite_values_and_declare_choices():
    opt = Option(1.0, min=0.0, finite=False)
    opt.check("x", math.inf)
    with pytest.raises(ConfigError, match="'x' must be at least 0"):
        opt.check("x", -1.0)
    with pytest.raises(ConfigError, match="'y' must be one of a, b; got 'c'"):
        Option("a", choices=("a", "b")).check("y", "c")
    with pytest.raises(ValueError, match="default 5 is above the maximum 3"):
        Option(5, max=3)


def test_a_plugin_declares_bounds_beside_the_default_and_plain_defaults_still_work():
    from game import hookimpl, plugins
    from game.descriptors import FeaturesDescriptor

    class Scaled(FeaturesDescriptor):
        def __init__(self, scale=1.0, names=""):
            super().__init__(names=names)

    class P:
        @hookimpl
        def register_descriptors(register):
            register("scaled", Scaled,
                     options={"scale": Option(1.0, min=0.5, max=2.0, help="a factor"),
                              "names": ""})

    plugins.register_plugin(P, "scaled-plugin")
    try:
        component = plugins.registry().get("descriptors", "scaled")
        assert component.options == {"scale": 1.0, "names": ""}  # what factories receive
        assert component.specs["scale"].help == "a factor"
        config = resolve("blotto", overrides={"components": {"descriptor": "scaled"},
                                              "descriptor": {"scale": 2}})
        assert config.descriptor == {"scale": 2.0, "names": ""}
        with pytest.raises(ConfigError, match="'descriptor.scale' must be at most 2"):
            resolve("blotto", overrides={"components": {"descriptor": "scaled"},
                                         "descriptor": {"scale": 3.0}})
        # a plain default is still type-checked, and a float one is still finite
        with pytest.raises(ConfigError, match="'descriptor.names' must be of type str"):
            resolve("blotto", overrides={"components": {"descriptor": "scaled"},
                                         "descriptor": {"names": 3}})
    finally:
        plugins.unregister_plugin("scaled-plugin")


def test_every_option_of_the_first_party_plugins_declares_its_values(monkeypatch):
    """Every int or float option of game-core, blotto, wrestling, parabellum, hearthbreaker
    and game-clip has a lower bound (so a negative or zero count is refused before the run)."""
    import importlib.util

    from game import plugins

    names = ["game-blotto"] + [d for d, m in (("game-wrestling", "game_wrestling"),
                                              ("game-parabellum", "game_parabellum"),
                                              ("game-hearthbreaker", "game_hearthbreaker"),
                                              ("game-clip", "game_clip"))
                               if importlib.util.find_spec(m) is not None]
    monkeypatch.setenv("GAME_LOAD_PLUGINS", ",".join(names))
    plugins.reset()
    reg = plugins.registry()
    unbounded = []
    for kind in ("search_spaces", "variations", "evaluators", "renderers", "descriptors"):
        for name, component in reg.components[kind].items():
            for key, spec in component.specs.items():
                default = spec.default
                numeric = isinstance(default, int | float) and not isinstance(default, bool)
                if numeric and spec.min is None:
                    unbounded.append(f"{kind}/{name}: {key}")
                if isinstance(default, str) and key in ("metric", "agent") and not spec.choices:
                    unbounded.append(f"{kind}/{name}: {key}")
    assert unbounded == []
