"""Every hookspec has a test of its own here (test_hook_<name>), and each one is exercised by
registering a component through it and using that component."""

import sys

import click
import numpy as np
import pytest
from click.testing import CliRunner
from game import hookimpl, hookspecs, plugins
from game.config import build, resolve

HOOKS = sorted(n for n in dir(hookspecs) if n.startswith("register_"))


def test_every_hookspec_has_a_test_of_its_own():
    module = sys.modules[__name__]
    missing = [h for h in HOOKS if not callable(getattr(module, f"test_hook_{h}", None))]
    assert not missing, f"hookspecs without a test: {missing}"
    assert len(HOOKS) == 12


@pytest.fixture
def extra():
    """Register a plugin object for one test."""
    names = []

    def add(obj, name):
        plugins.register_plugin(obj, name)
        names.append(name)
        return plugins.registry()

    yield add
    for name in names:
        plugins.unregister_plugin(name)


def _blotto():
    import game_blotto

    return game_blotto


def test_hook_register_search_spaces(extra):
    b = _blotto()

    class Corners(b.Allocations):
        """Only the simplex's corners: all troops on one field."""

        def sample(self, rng, side):
            g = np.zeros(self.fields)
            g[rng.integers(self.fields)] = 1.0
            return g

    class P:
        @hookimpl
        def register_search_spaces(register):
            register("corners", Corners, options={"fields": 5})

    reg = extra(P, "corners-plugin")
    assert reg.get("search_spaces", "corners").plugin == "corners-plugin"
    comps = build(resolve("blotto", overrides={"components": {"search_space": "corners"}}))
    g = comps.search_space.sample(np.random.default_rng(0), "red")
    assert sorted(g) == [0, 0, 0, 0, 1]


def test_hook_register_variations(extra):
    b = _blotto()

    class Copy(b.Mutation):
        n_parents = 1

        def vary(self, parents, rng, side, space):
            return np.array(parents[0])

    class P:
        @hookimpl
        def register_variations(register):
            register("copy", Copy)

    extra(P, "copy-plugin")
    comps = build(resolve("blotto", overrides={"components": {"variation": "copy"}}))
    assert comps.variation.n_parents == 1
    parent = np.array([0.2, 0.2, 0.2, 0.2, 0.2])
    np.testing.assert_array_equal(comps.variation.vary([parent], None, "red", None), parent)


def test_hook_register_evaluators(extra):
    b = _blotto()

    class Rigged(b.Duel):
        def evaluate(self, matchups):
            return [b.Outcome(1.0, 0.0, features=o.features, trajectory=o.trajectory)
                    for o in super().evaluate(matchups)]

    class P:
        @hookimpl
        def register_evaluators(register):
            register("rigged", Rigged, options={"fields": 5})

    extra(P, "rigged-plugin")
    comps = build(resolve("blotto", overrides={"components": {"evaluator": "rigged"}}))
    from game.model import Matchup

    (o,) = comps.evaluator.evaluate([Matchup(np.ones(5) / 5, np.ones(5) / 5, 0)])
    assert o.fitness_red == 1.0


def test_hook_register_renderers(extra):
    b = _blotto()

    class Black(b.Bars):
        def render(self, outcome, timesteps):
            return np.zeros((len(timesteps), *self.frame_shape), np.uint8)

    class P:
        @hookimpl
        def register_renderers(register):
            register("black", Black, options={"frame_size": 32})

    extra(P, "black-plugin")
    config = resolve("blotto", overrides={"components": {"renderer": "black",
                                                         "descriptor": "pixels"},
                                          "domain": {"frame_size": 32}})
    comps = build(config)
    assert comps.renderer.frame_shape == (32, 32, 3)
    assert comps.timesteps == (2, 4, 6, 8, 10)


def test_hook_register_descriptors(extra):
    from game.components import Descriptor

    class Spread(Descriptor):
        """How unevenly the duel's allocations spread troops: one number per duel."""

        dim = 1
        needs = frozenset({"allocations"})

        def describe(self, outcomes, frames):
            return np.array([[np.std(o.features["allocations"])] for o in outcomes], np.float32)

    class P:
        @hookimpl
        def register_descriptors(register):
            register("spread", Spread)

    reg = extra(P, "spread-plugin")
    assert "spread" in reg.names("descriptors")
    comps = build(resolve("blotto", overrides={"components": {"descriptor": "spread"}}))
    assert comps.descriptor.dim == 1


def test_hook_register_archives(extra, tmp_path):
    from game.archives import GrowingArchive

    made = []

    class Counting(GrowingArchive):
        def __init__(self, **kwargs):
            made.append(kwargs)
            super().__init__(**kwargs)

    class P:
        @hookimpl
        def register_archives(register):
            register("growing", Counting)  # overrides the built-in of the same name

    reg = extra(P, "override-plugin")
    assert reg.get("archives", "growing").plugin == "override-plugin"
    from game.coevolution import Game
    from game.store import RunStore

    config = resolve("blotto", overrides={"n_gen": 1, "budget": 20})
    Game(config, RunStore.create(tmp_path / "r", {"config": config.to_dict()}),
         executor="serial").run()
    assert made and made[0]["n_cell"] == 5


def test_hook_register_executors(extra, tmp_path):
    from game.executors import SerialExecutor

    batches = []

    class Recording(SerialExecutor):
        def map(self, matchups):
            batches.append(len(matchups))
            return super().map(matchups)

    class P:
        @hookimpl
        def register_executors(register):
            register("recording", Recording)

    extra(P, "recording-plugin")
    from game.coevolution import Game
    from game.store import RunStore

    config = resolve("blotto", overrides={"n_gen": 1, "budget": 50, "batch_size": 20})
    Game(config, RunStore.create(tmp_path / "r", {"config": config.to_dict()}),
         executor="recording").run()
    assert batches[:3] == [20, 20, 10]  # the search's batches, then the tournament's


def test_hook_register_loggers(extra, tmp_path):
    rows = []

    class Memory:
        """Keeps the rows of the run in ``rows``, tagged with the text after ``memory:``."""

        def __init__(self, target):
            self.target = target

        def write(self, row):
            rows.append((self.target, row))

        def close(self):
            rows.append((self.target, "closed"))

    class P:
        @hookimpl
        def register_loggers(register):
            register("memory", Memory, help="rows kept in memory")

    reg = extra(P, "memory-plugin")
    assert reg.get("loggers", "memory").plugin == "memory-plugin"
    from game import cli as cli_module

    result = CliRunner().invoke(cli_module.cli, [
        "run", "--plugin", "blotto", "--executor", "serial", "--quiet", "--out",
        str(tmp_path / "r"), "--set", "n_gen=1", "--set", "budget=50", "--set", "batch_size=20",
        "--log", "memory:tag"])
    assert result.exit_code == 0, result.output
    assert {t for t, _ in rows} == {"tag"} and rows[-1][1] == "closed"
    searched = [r.evaluations for _, r in rows[:-1] if r.event == "search"]
    assert searched == [20, 40, 50]  # one row per batch of the search
    (end,) = [r for _, r in rows[:-1] if r.event == "generation"]
    assert (end.generation, end.side, end.evaluations, end.duels) == (1, "red", 50, 100)


def test_hook_register_report_sections(extra, tmp_path):
    from game.studies import Section, esc

    class P:
        @hookimpl
        def register_report_sections(register):
            def tasks_section(ctx):
                gens = ctx.store.generation_rows()
                return Section("tasks", "Tasks", f"<p>{esc(len(gens))} generations</p>")

            register("tasks", tasks_section, help="generations of the run")

    reg = extra(P, "sections-plugin")
    assert reg.get("report_sections", "tasks").plugin == "sections-plugin"
    from game import cli as cli_module

    run, page = tmp_path / "r", tmp_path / "site" / "index.html"
    for args in (["run", "--plugin", "blotto", "--executor", "serial", "--quiet", "--out",
                  str(run), "--set", "n_gen=1", "--set", "budget=20", "--set", "batch_size=10"],
                 ["report", str(run), "--out", str(page), "--videos", "0", "--quiet"]):
        result = CliRunner().invoke(cli_module.cli, args)
        assert result.exit_code == 0, result.output
    raw = page.read_text()
    assert '<section id="tasks"><h2>Tasks</h2><p>2 generations</p></section>' in raw


def test_hook_register_studies(extra, tmp_path):
    from game.studies import Arm, Scale, Study

    def toy():
        tiny = Scale(settings={"n_gen": 2, "n_task": 3, "n_cell": 2, "budget": 30,
                               "batch_size": 10})
        return Study("toy-study", "blotto", arms=(Arm("game", "GAME"), Arm("random", "Random",
                                                                          presets=("random",))),
                     scales={"smoke": tiny, "small": tiny, "paper": tiny},
                     help="a toy study", sections=())

    class P:
        @hookimpl
        def register_studies(register):
            register("toy-study", toy, help="a toy study")

    reg = extra(P, "study-plugin")
    assert reg.get("studies", "toy-study").plugin == "study-plugin"
    from game import cli as cli_module

    listed = CliRunner().invoke(cli_module.cli, ["study", "list"])
    assert "toy-study (blotto): a toy study\n  arms: GAME, Random\n" in listed.output
    result = CliRunner().invoke(cli_module.cli, ["study", "run", "toy-study", "--scale", "smoke",
                                                 "--out", str(tmp_path / "s"), "--executor",
                                                 "serial", "--quiet"])
    assert result.exit_code == 0, result.output
    assert sorted(p.name for p in (tmp_path / "s" / "runs").iterdir()) == [
        "game--seed-0", "random--seed-0"]


def test_hook_register_commands(extra):
    class P:
        @hookimpl
        def register_commands(cli):
            @cli.command()
            def hello():
                """Say hello."""
                click.echo("hello from a plugin")

    extra(P, "hello-plugin")
    from game import cli as cli_module

    plugins.plugin_manager().hook.register_commands(cli=cli_module.cli)
    try:
        result = CliRunner().invoke(cli_module.cli, ["hello"])
        assert result.output == "hello from a plugin\n"
    finally:
        cli_module.cli.commands.pop("hello", None)


def test_hook_register_domains(extra):
    class P:
        @hookimpl
        def register_domains(register):
            register("tiny-blotto", search_space="blotto", variation="blotto",
                     evaluator="blotto", renderer=None, descriptors=["features"],
                     options={"fields": 2}, config={"n_task": 3})

    extra(P, "tiny-plugin")
    config = resolve("tiny-blotto")
    assert config.n_task == 3 and config.domain["fields"] == 2
    comps = build(config)
    assert comps.renderer is None and comps.descriptor.dim == 2 + 4
