"""Discovery as a user meets it: ``game info`` shows every component's help and options,
``game run --dry-run`` prints the configuration a run would store and writes nothing, and an
unknown name that a first-party distribution provides says what to install."""

import json
import math
import re
import tomllib
from pathlib import Path

import pytest
from click.testing import CliRunner
from game import Option, hookimpl, plugins
from game.cli import cli
from game.config import build, estimate_memory, resolve
from game.discovery import config_toml
from game.plugins import ARGUMENTS, COMPONENT_KINDS, FIRST_PARTY, SINGULAR, registry
from game.store import RunStore
from game_blotto import Allocations

ROOT = Path(__file__).resolve().parents[2]
SMALL = ["--plugin", "blotto", "--executor", "serial", "--quiet",
         "--set", "n_gen=2", "--set", "budget=120", "--set", "batch_size=16"]
CLIP_HINT = ("it is provided by game-clip: pip install game-clip (from a clone of GAME: "
             "pip install ./plugins/clip_descriptor)")


def invoke(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def words(text):
    """Output with click's wrapping undone: every run of whitespace one space."""
    return " ".join(text.split())


def load(monkeypatch, *dists):
    monkeypatch.setenv("GAME_LOAD_PLUGINS", ",".join(dists))
    plugins.reset()


def only_installed(monkeypatch, *names):
    """As if only the plugins of these entry-point names were installed (a bare game-core
    with them)."""
    real = plugins.entry_points
    monkeypatch.setattr(plugins, "entry_points",
                        lambda group: [ep for ep in real(group=group) if ep.name in names])
    plugins.reset()


# game info


def test_info_of_a_domain_shows_its_components_options_presets_and_config():
    shown = invoke("info", "blotto", "--json")
    assert shown.exit_code == 0, shown.output
    info = json.loads(shown.output)
    assert info["kind"] == "domain" and info["distribution"] == "game-blotto"
    assert info["help"] == "continuous Colonel Blotto: split troops over battlefields " \
                           "(example domain)"
    assert {k: c["name"] for k, c in info["components"].items()} == dict.fromkeys(
        ("search_space", "variation", "evaluator", "renderer"), "blotto")
    assert [d["name"] for d in info["descriptors"]] == ["features", "pixels"]
    assert info["descriptors"][1]["options"]["frames"] == {
        "default": 5, "default_text": "5", "accepts": "int, 1 to 100", "help": "frames per duel"}
    # one option shared by the search space and the evaluator, listed once with both
    assert info["options"]["fields"] == {
        "default": 5, "default_text": "5", "accepts": "int, 2 to 1000", "help": "battlefields",
        "declared_by": ["search space", "evaluator"]}
    assert list(info["options"]) == ["fields", "sigma", "steps", "noise", "work_ms",
                                     "frame_size"]
    assert info["options"]["sigma"]["accepts"] == "float, 0 to 10"
    quick = {"n_gen": 4, "n_task": 10, "n_cell": 5, "budget": 1000, "n_init": 20}
    assert info["config"] == quick
    assert info["presets"]["quick"] == {"sets": quick, "from": ["game-blotto"]}
    assert info["presets"]["me"] == {"sets": {"sides": "each-once", "n_task": 1},
                                     "from": ["game-core"]}
    assert len(info["presets"]) == 10  # the core's nine and the domain's quick


def test_info_text_is_what_a_user_reads():
    shown = invoke("info", "blotto")
    assert shown.exit_code == 0, shown.output
    text = words(shown.output)
    for line in ("domain blotto: continuous Colonel Blotto",
                 "from game-blotto 0.1.0 (plugin 'blotto')",
                 "Options (--set domain.KEY=VALUE; the domain's defaults): "
                 "fields battlefields [default: 5; int, 2 to 1000; search space, evaluator] "
                 "sigma mutation noise [default: 0.1; float, 0 to 10]",
                 "Options of descriptor features (--set descriptor.KEY=VALUE): "
                 'names [default: ""; str] metric [default: euclidean; one of euclidean, cosine]',
                 "Recommended settings (under presets, --config and --set): "
                 "n_gen=4, n_task=10, n_cell=5, budget=1000, n_init=20",
                 "me sides=each-once, n_task=1 (game-core)",
                 "random n_init=2147483647 (game-core)",
                 "`game run --plugin blotto --dry-run` prints the whole configuration"):
        assert line in text, line


def test_a_domain_preset_that_refines_a_core_one_shows_both_in_order(monkeypatch):
    load(monkeypatch, "game-hearthbreaker")
    info = json.loads(invoke("info", "domain", "hearthbreaker", "--json").output)
    assert info["presets"]["me"] == {
        "sets": {"sides": "each-once", "n_task": 1, "n_gen": 8, "n_cell": 1000,
                 "budget": 10000, "n_init": 100, "init_tasks": "starting"},
        "from": ["game-core", "game-hearthbreaker"]}
    assert info["components"]["renderer"] is None
    assert info["options"]["red_class"]["default"] == "warrior"
    assert "renderer (none)" in words(invoke("info", "hearthbreaker").output)


def test_a_preset_that_swaps_a_component_shows_it_as_set_would(monkeypatch):
    load(monkeypatch, "game-wrestling")
    text = words(invoke("info", "wrestling").output)
    assert ("paper n_gen=10, n_task=50, n_cell=20, budget=20000, n_init=100, "
            "components.descriptor=clip (game-wrestling)") in text


def test_a_domain_default_and_a_shadowing_are_shown():
    class Small:
        @hookimpl
        def register_search_spaces(register):
            register("blotto", Allocations, options={"fields": Option(5, min=2, max=9)},
                     help="mine")

        @hookimpl
        def register_domains(register):
            register("small", search_space="blotto", variation="blotto", evaluator="blotto",
                     descriptors=["features"], options={"fields": 3}, help="three fields")

    plugins.register_plugin(Small, "small", "game-small", "1.0")
    try:
        info = json.loads(invoke("info", "small", "--json").output)
        space = json.loads(invoke("info", "search-space", "blotto", "--json").output)
        text = words(invoke("info", "small").output)
    finally:
        plugins.unregister_plugin("small")
    # the domain's own default, and what each component that declares it accepts
    assert info["options"]["fields"] == {
        "default": 3, "default_text": "3", "accepts": "int, 2 to 9 and int, 2 to 1000",
        "help": "battlefields", "declared_by": ["search space", "evaluator"]}
    assert ("fields battlefields [default: 3; int, 2 to 9 and int, 2 to 1000; search space, "
            "evaluator]") in text
    assert (space["help"], space["distribution"], space["shadows"]) == (
        "mine", "game-small", ["game-blotto"])


@pytest.mark.parametrize("kind", COMPONENT_KINDS)
def test_info_shows_every_registered_component_help_options_and_source(monkeypatch, kind):
    load(monkeypatch, "game-blotto", *(fp.distribution for fp in FIRST_PARTY))
    reg = registry()
    listed = json.loads(invoke("info", "--json").output)["components"][kind]
    assert [(i["name"], i["help"]) for i in listed] == [
        (name, reg.components[kind][name].help) for name in reg.names(kind)]
    for name, component in reg.components[kind].items():
        info = json.loads(invoke("info", SINGULAR[kind].replace(" ", "-"), name, "--json").output)
        assert (info["name"], info["help"], info["plugin"]) == (name, component.help,
                                                                component.plugin)
        if "options" in ARGUMENTS[kind]:
            assert {k: (o["default"], o["accepts"], o["help"]) for k, o in
                    info["options"].items()} == {k: (s.default, s.accepts, s.help) for k, s in
                                                 component.specs.items()}
    assert sum(len(fp.components.get(kind, ())) for fp in FIRST_PARTY) <= len(listed)


def test_info_of_a_component_by_name_and_kind():
    by_name = invoke("info", "pixels", "--json")
    by_kind = invoke("info", "descriptors", "pixels", "--json")
    assert by_name.output == by_kind.output
    info = json.loads(by_name.output)
    assert (info["kind"], info["distribution"], info["table"], info["domains"]) == (
        "descriptor", "game-core", "descriptor", ["blotto"])
    assert list(info["options"]) == ["frames", "resolution", "grayscale", "metric"]
    text = words(invoke("info", "descriptor", "pixels").output)
    assert "Options (--set descriptor.KEY=VALUE): frames frames per duel " \
           "[default: 5; int, 1 to 100]" in text
    # a name several kinds share: every component of that name, when no domain has it
    executor = words(invoke("info", "executor", "serial").output)
    assert executor.startswith("executor serial: evaluate in this process (tests, debugging) "
                               "from game-core")
    listing = invoke("info", "archive").output
    assert listing.split()[:3] == ["Archives", "(game", "info"]
    assert "Descriptors" not in listing and "single one elite per task" in words(listing)


@pytest.mark.parametrize("args, message", [
    (["descriptor", "clap"], "Error: unknown descriptor 'clap'; choose from: features, pixels"),
    (["nope"], "Error: no installed domain or component is called 'nope' (`game info` lists "
               "them)"),
    (["colour", "red"], "Error: unknown kind 'colour'; choose from: domain, plugin, "
                        "search-space, variation, evaluator, renderer, descriptor, archive, "
                        "executor"),
    (["a", "b", "c"], "Error: game info takes at most KIND NAME, got 3 words"),
])
def test_info_of_an_unknown_name_is_one_line(args, message):
    result = CliRunner().invoke(cli, ["info", *args])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(message), result.output


# the install hint


def test_an_unknown_first_party_name_says_what_to_pip_install(monkeypatch, tmp_path):
    only_installed(monkeypatch, "blotto")
    out = tmp_path / "never"
    result = CliRunner().invoke(cli, ["run", "--plugin", "blotto", "--descriptor", "clip",
                                      "--out", str(out)])
    assert result.exit_code == 2 and not out.exists()
    assert result.output == ("Error: unknown descriptor 'clip'; choose from: features, "
                             f"pixels; {CLIP_HINT}\n")
    domain = CliRunner().invoke(cli, ["run", "--plugin", "wrestling"])
    assert domain.output == (
        "Error: unknown plugin 'wrestling'; choose from: blotto; it is provided by "
        "game-wrestling: pip install game-wrestling (from a clone of GAME: pip install "
        "./plugins/wrestling)\n")
    info = CliRunner().invoke(cli, ["info", "efficientnet-lite0"])
    assert info.exit_code == 2 and info.output.endswith(
        "it is provided by game-clip: pip install game-clip (from a clone of GAME: pip "
        "install ./plugins/clip_descriptor)\n")
    # a name no first-party distribution has: no hint
    archive = CliRunner().invoke(cli, ["run", "--plugin", "blotto", "--set", "archive=grid"])
    assert archive.output.rstrip().endswith("growing, single")


def test_a_first_party_plugin_installed_but_left_out_says_so(monkeypatch):
    load(monkeypatch, "game-blotto")
    result = CliRunner().invoke(cli, ["run", "--plugin", "parabellum"])
    assert result.output == (
        "Error: unknown plugin 'parabellum'; choose from: blotto; it is provided by "
        "game-parabellum, installed but not loaded: GAME_LOAD_PLUGINS='game-blotto' leaves "
        "it out\n")
    # the entry point's name counts as naming it
    load(monkeypatch, "blotto", "wrestling")
    assert resolve("wrestling").plugin == "wrestling"


@pytest.mark.parametrize("first", FIRST_PARTY, ids=lambda fp: fp.distribution)
def test_the_first_party_table_is_what_each_plugin_registers(monkeypatch, first):
    load(monkeypatch, first.distribution)
    info = next(p for p in registry().plugins if p.distribution == first.distribution)
    registered = {kind: sorted([*names, *info.shadowed.get(kind, {})])
                  for kind, names in info.components.items()}
    table = {kind: sorted(names) for kind, names in first.components.items()}
    assert registered == table, (
        f"game.plugins.FIRST_PARTY says {first.distribution} registers {table}; it registers "
        f"{registered}")
    pyproject = tomllib.loads((ROOT / first.folder / "pyproject.toml").read_text())
    assert pyproject["project"]["name"] == first.distribution


def test_every_plugin_folder_of_the_repository_is_in_the_first_party_table():
    folders = sorted(str(p.parent.relative_to(ROOT)) for p in (ROOT / "plugins").glob(
        "*/pyproject.toml"))
    assert folders == sorted(fp.folder for fp in FIRST_PARTY)


# game run --dry-run


def test_dry_run_prints_the_config_a_run_then_stores_and_writes_nothing(tmp_path):
    out = tmp_path / "run"
    dry = invoke("run", *SMALL, "--seed", "3", "--out", str(out), "--dry-run")
    assert dry.exit_code == 0, dry.output
    assert not out.exists() and list(tmp_path.iterdir()) == []
    printed = tomllib.loads(dry.output)
    assert printed["seed"] == 3 and printed["domain"]["fields"] == 5
    assert printed["components"]["descriptor"] == "features"
    real = invoke("run", *SMALL, "--seed", "3", "--out", str(out))
    assert real.exit_code == 0, real.output
    store = RunStore.open(out, mode="read")
    try:
        assert printed == store.meta("config")
    finally:
        store.close()
    # the printed file, given back as --config, is the same run
    saved = tmp_path / "run.toml"
    saved.write_text(dry.output)
    again = invoke("run", "--config", str(saved), "--executor", "serial", "--out", str(out),
                   "--dry-run")
    assert again.exit_code == 2  # out holds the run now: refused as the run itself would be
    assert again.output == f"Error: {out} already holds a run; use --resume {out} or another " \
                           "--out\n"
    other = tmp_path / "other"
    again = invoke("run", "--config", str(saved), "--executor", "serial", "--out", str(other),
                   "--dry-run")
    assert tomllib.loads(again.output) == printed and not other.exists()


def test_dry_run_comments_say_where_and_how_much_memory(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    dry = invoke("run", *SMALL, "--out", "somewhere", "--dry-run")
    comments = [line for line in dry.output.splitlines() if line.startswith("#")]
    assert comments[0] == "# game run --dry-run: checked as a run would be; nothing was written"
    assert comments[1] == "# run directory: somewhere (not created)"
    assert comments[2] == "# executor: serial, 1 workers"
    config = resolve("blotto", sets={"n_gen": 2, "budget": 120, "batch_size": 16})
    parts = estimate_memory(config, build(config))
    # hand-checked: 10 tasks x 5 cells, behaviours of 15 features (5 margins, 10 allocations),
    # the growing archive: 2 x (50 x (4 x 15 + 32) + 3 x 50 x 4 x 15 + 4 x 50 x 5 + 80 x 50);
    # a batch of 16 outcomes of 2048 + 8 x 15 + 4 x 15 + 400 (trajectory) bytes; a tournament
    # of 10 x 10 duels of 1024 + 8 x 15 + 24 x 15 bytes
    assert parts == {"archive": 37200, "tasks": 16000, "batch": 42048, "tournament": 150400}
    assert comments[3].startswith(
        "# memory: about 239.9 KiB at once (tournament 146.9 KiB, batch 41.1 KiB, archive "
        "36.3 KiB, tasks 15.6 KiB), of this machine's ")
    assert comments[4] == "# `game run --config FILE` with this file makes the same run"
    assert list(tmp_path.iterdir()) == []


def test_the_memory_estimate_holds_no_frames_when_the_workers_describe(monkeypatch, tmp_path):
    frames = {"components": {"descriptor": "pixels"}, "descriptor": {"frames": 2},
              "domain": {"frame_size": 16}, "batch_size": 16}
    parts = {where: estimate_memory(config, build(config)) for where in ("main", "workers")
             for config in [resolve("blotto", overrides={**frames, "describe_where": where})]}
    # hand-checked: a batch of 16 outcomes held 2 frames of 16 x 16 x 3 bytes each, 5 times
    # over (uint8, the float32 copy), in the main process; with workers none
    assert parts["main"]["batch"] - parts["workers"]["batch"] == 16 * 5 * 2 * 16 * 16 * 3
    # auto: the executor decides, and --dry-run knows it (one worker: main; two: workers)
    monkeypatch.chdir(tmp_path)
    sets = [x for key in ("components.descriptor=pixels", "descriptor.frames=2",
                          "domain.frame_size=16", "describe_where=auto") for x in ("--set", key)]
    printed = {}
    for workers in ("1", "2"):
        dry = invoke("run", *SMALL, *sets, "--executor", "process", "--workers", workers,
                     "--dry-run")
        printed[workers] = [line for line in dry.output.splitlines() if "# memory" in line][0]
    # 16 x (2048 + 8 x 15 features + 4 x 1536 behaviour + 400 trajectory) = 139392 B, plus
    # 16 x 7680 B of frames with one worker: 262272 B
    assert re.search(r"batch [\d.]+ KiB", printed["1"]).group() == "batch 256.1 KiB"
    assert re.search(r"batch [\d.]+ KiB", printed["2"]).group() == "batch 136.1 KiB"


@pytest.mark.parametrize("args", [
    ["--set", "budget=0"],
    ["--descriptor", "clap"],
    ["--set", "domain.fields=1"],
    ["--executor", "ray"],
    ["--executor", "serial", "--scheduler", "tcp://127.0.0.1:1"],  # the executor refuses it
    ["--set", "n_task=100000", "--set", "n_cell=100000"],  # the memory estimate refuses it
])
def test_dry_run_refuses_what_a_run_refuses_with_the_same_line(tmp_path, args):
    out = tmp_path / "never"
    base = ["run", "--plugin", "blotto", "--out", str(out), *args]
    dry = CliRunner().invoke(cli, [*base, "--dry-run"])
    real = CliRunner().invoke(cli, base)
    assert dry.exit_code == real.exit_code == 2
    assert dry.output == real.output and dry.output.startswith("Error: ")
    assert len(dry.output.splitlines()) == 1 and not out.exists()


def test_dry_run_with_resume_is_refused(tmp_path):
    result = CliRunner().invoke(cli, ["run", "--resume", str(tmp_path), "--dry-run"])
    assert result.exit_code == 2
    assert result.output.startswith("Error: --resume continues a run with its stored settings")


def test_config_toml_reads_back_as_the_same_values():
    config = {"plugin": "x", "s": 'a "quoted"\nline\t\u00e9\x7f\\', "f": 0.1, "i": -3,
              "b": False, "big": 2**40, "inf": math.inf, "l": [1, "two"],
              "components": {"renderer": None, "evaluator": "e"},
              "domain": {"odd key": 1.0, "m": {"k": [0.5]}}, "descriptor": {}}
    text = config_toml(config, ["a comment"])
    assert text.startswith("# a comment\nplugin = \"x\"\n")
    assert "# renderer: none" in text  # TOML has no None: left out, which is what it means
    back = tomllib.loads(text)
    config["components"].pop("renderer")
    assert back == config
    assert math.isnan(tomllib.loads(config_toml({"n": math.nan}))["n"])
