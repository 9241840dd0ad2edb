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
    assert all(p["shadows"] == p["shadowed"] == {} for p in data.values())  # nothing overridden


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


# -- registration errors: one line naming the plugin and the bad argument ---------------------

def _duel():
    from game_blotto import Duel

    return Duel


def _single():
    from game.archives import SingleArchive

    return SingleArchive


DOMAIN = {"search_space": "blotto", "variation": "blotto", "evaluator": "blotto"}
FOO = "plugin 'foo' (game-foo 0.1) registered"
BAD_REGISTRATIONS = {
    "unknown-argument": ("evaluators", lambda r: r("x", _duel(), phenotyp="tree"),
                         f"{FOO} evaluator 'x' with an unknown argument 'phenotyp' (allowed: "
                         "factory, options, help)"),
    "archive-options": ("archives", lambda r: r("x", _single(), options={"k": 1}),
                        f"{FOO} archive 'x' with an unknown argument 'options' (allowed: "
                        "factory, help)"),
    "no-name": ("evaluators", lambda r: r("", _duel()), f"{FOO} an evaluator without a name"),
    "bad-name": ("descriptors", lambda r: r("my descriptor", _duel()),
                 f"{FOO} a descriptor with a bad name 'my descriptor' (a name is letters, "
                 "digits, '-' and '_', starting with a letter or a digit)"),
    "no-factory": ("variations", lambda r: r("x"),
                   f"{FOO} variation 'x' without the argument 'factory'"),
    "not-callable": ("executors", lambda r: r("x", "SerialExecutor"),
                     f"{FOO} executor 'x' with a factory that is not callable: "
                     "'SerialExecutor'"),
    "twice": ("search_spaces", lambda r: (r("x", _duel()), r("x", _duel())),
              f"{FOO} search space 'x' twice"),
    "too-many": ("evaluators", lambda r: r("x", _duel(), {}, "help", "more"),
                 f"{FOO} evaluator 'x' with 4 positional arguments after the name (register "
                 "takes at most 3: factory, options, help)"),
    "help": ("renderers", lambda r: r("x", _duel(), help=3),
             f"{FOO} renderer 'x' with a help that is not a string: 3"),
    "options-list": ("evaluators", lambda r: r("x", _duel(), options=["fields"]),
                     f"{FOO} evaluator 'x' with options= that is not a mapping of names: "
                     "['fields']"),
    "option-name": ("evaluators", lambda r: r("x", _duel(), options={"n fields": 3}),
                    f"{FOO} evaluator 'x' with a bad option name 'n fields' (the factory "
                    "receives each option as a keyword argument: a Python identifier)"),
    "domain-argument": ("domains", lambda r: r("d", **DOMAIN, descriptor=["features"]),
                        f"{FOO} domain 'd' with an unknown argument 'descriptor' (allowed: "
                        "search_space, variation, evaluator, renderer, descriptors, options, "
                        "config, presets, help, score)"),
    "domain-missing": ("domains", lambda r: r("d", search_space="blotto", variation="blotto"),
                       f"{FOO} domain 'd' without the argument 'evaluator'"),
    "domain-descriptors": ("domains", lambda r: r("d", **DOMAIN, descriptors="features"),
                           f"{FOO} domain 'd' with descriptors= that is not a list of "
                           "descriptor names: 'features'"),
    "domain-score": ("domains", lambda r: r("d", **DOMAIN, score=0.5),
                     f"{FOO} domain 'd' with a score that is not callable: 0.5"),
}


@pytest.fixture
def toy():
    """Register a plugin object as the distribution game-foo 0.1 for one test."""
    names = []

    def add(obj, name="foo", distribution="game-foo"):
        plugins.register_plugin(obj, name, distribution, "0.1")
        names.append(name)

    yield add
    for name in names:
        plugins.unregister_plugin(name)


def _plugins_command():
    result = CliRunner().invoke(cli, ["plugins"])
    return result, result.stderr.strip().splitlines()


@pytest.mark.parametrize("case", sorted(BAD_REGISTRATIONS))
def test_a_bad_registration_is_one_line_naming_the_plugin_and_the_argument(
        toy, monkeypatch, case):
    kind, call, what = BAD_REGISTRATIONS[case]

    def hook(register):
        # registered before the bad call: taken back with the rest of the hook
        register("fine", **DOMAIN) if kind == "domains" else register("fine", _single())
        call(register)

    other = "executors" if kind == "archives" else "archives"  # a hook of the plugin that works
    toy(type("Foo", (), {
        f"register_{kind}": staticmethod(hookimpl(hook)),
        f"register_{other}": staticmethod(hookimpl(lambda register: register("foo-fine",
                                                                              _single())))}))
    # plugin development: GAME_STRICT_PLUGINS makes it the one Error: line
    monkeypatch.setenv("GAME_STRICT_PLUGINS", "1")
    result, lines = _plugins_command()
    assert result.exit_code == 2 and result.stdout == ""
    assert lines == [f"Error: {what} (GAME_STRICT_PLUGINS is set)"]
    # an installed plugin: one warning, that hook skipped, everything else listed
    monkeypatch.delenv("GAME_STRICT_PLUGINS")
    result, lines = _plugins_command()
    assert result.exit_code == 0
    assert lines == [f"Warning: {what}; skipped its register_{kind} hook: remove it with `pip "
                     "uninstall game-foo`, or load only the others with "
                     "GAME_LOAD_PLUGINS='game-blotto' (GAME_STRICT_PLUGINS=1 makes this an "
                     "error)"]
    foo = {p["name"]: p for p in json.loads(result.stdout)}["foo"]
    assert foo["components"] == {other: ["foo-fine"]}
    assert "fine" not in plugins.registry().components[kind]


def test_a_bad_option_made_in_the_hook_is_one_line_naming_the_plugin(toy, monkeypatch):
    from game import Option

    class Foo:
        @hookimpl
        def register_evaluators(register):
            register("x", _duel(), options={"fields": Option(5, min=10)})

    toy(Foo)
    monkeypatch.setenv("GAME_STRICT_PLUGINS", "1")
    result, lines = _plugins_command()
    assert result.exit_code == 2
    assert lines == ["Error: plugin 'foo' (game-foo 0.1) failed in its register_evaluators hook "
                     "(ValueError: option default 5 is below the minimum 10) "
                     "(GAME_STRICT_PLUGINS is set)"]


def test_register_still_takes_its_documented_arguments(toy):
    from game import Option

    def score(red, blue):
        return 0.5

    class Foo:
        @hookimpl
        def register_evaluators(register):
            register("positional", _duel(), {"fields": 3}, "by position")
            register(name="keywords", factory=_duel(), options={"fields": Option(3, min=2)},
                     help="by keyword")

        @hookimpl
        def register_archives(register):
            register("tiny", _single(), "one elite")

        @hookimpl
        def register_domains(register):
            register("d", "blotto", "blotto", "blotto", None, ["features"], score=score)

    toy(Foo)
    reg = plugins.registry()
    assert reg.get("evaluators", "positional").options == {"fields": 3}
    assert reg.get("evaluators", "positional").help == "by position"
    assert reg.get("evaluators", "keywords").specs["fields"].min == 2
    assert reg.get("archives", "tiny").help == "one elite"
    domain = reg.get("domains", "d")
    assert domain.descriptors == ("features",) and domain.renderer is None
    assert domain.red_score(1.0, 0.0) == 0.5


# -- shadowing: listed by `game plugins` ----------------------------------------------------

def test_a_component_that_shadows_another_is_listed_on_both_sides(toy):
    class Override:
        @hookimpl
        def register_archives(register):
            register("growing", _single())

        @hookimpl
        def register_evaluators(register):
            register("twin", _duel())

    class Earlier:
        @hookimpl
        def register_evaluators(register):
            register("twin", _duel())  # loses: the plugin registered last is asked first

    toy(Earlier, "earlier", "game-earlier")
    toy(Override, "override", "game-override")
    result = CliRunner().invoke(cli, ["plugins"])
    assert result.exit_code == 0 and result.stderr == ""
    data = {p["name"]: p for p in json.loads(result.stdout)}
    assert data["override"]["shadows"] == {"archives": {"growing": "game.builtins"},
                                           "evaluators": {"twin": "earlier"}}
    assert data["override"]["shadowed"] == {}
    assert data["override"]["components"] == {"evaluators": ["twin"], "archives": ["growing"]}
    assert data["earlier"]["shadowed"] == {"evaluators": {"twin": "override"}}
    assert data["earlier"]["components"] == {} and data["earlier"]["shadows"] == {}
    core = data["game.builtins"]
    assert core["shadowed"] == {"archives": {"growing": "override"}}
    assert core["components"]["archives"] == ["cvt", "cvt-data", "single"]
    assert data["blotto"]["shadows"] == data["blotto"]["shadowed"] == {}
    assert plugins.registry().get("archives", "growing").plugin == "override"


def test_a_hook_that_fails_takes_back_its_shadowing_too(toy, monkeypatch):
    monkeypatch.delenv("GAME_STRICT_PLUGINS", raising=False)

    class Loser:  # asked after Winner: its "twin" is shadowed, then its hook fails
        @hookimpl
        def register_evaluators(register):
            register("twin", _duel())
            raise RuntimeError("broken")

    class Winner:
        @hookimpl
        def register_evaluators(register):
            register("twin", _duel())

    toy(Loser, "loser", "game-loser")
    toy(Winner, "winner", "game-winner")  # registered last: asked first
    result = CliRunner().invoke(cli, ["plugins"])
    assert result.exit_code == 0
    assert "plugin 'loser' (game-loser 0.1) failed in its register_evaluators hook " \
           "(RuntimeError: broken)" in result.stderr
    data = {p["name"]: p for p in json.loads(result.stdout)}
    assert data["winner"]["components"] == {"evaluators": ["twin"]}
    assert all(p["shadows"] == p["shadowed"] == {} for p in data.values())
