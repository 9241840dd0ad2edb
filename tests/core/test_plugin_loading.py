"""A broken plugin (issue #15, item 8) is skipped with one warning line naming its
distribution and how to remove or ignore it; every command, ``--help`` included, keeps
working. ``GAME_STRICT_PLUGINS=1`` (plugin development) makes it one ``Error:`` line."""

import json
import os
import subprocess
import sys

import pytest
from click.testing import CliRunner
from game import plugins
from game.cli import cli

IMPORT_ERROR = "raise ImportError('No module named torch_nightly')\n"
SYS_EXIT = "import sys\nsys.exit(3)\n"
BAD_HOOKS = """\
from game import hookimpl
from game.archives import SingleArchive


@hookimpl
def register_archives(register):
    register("growing", SingleArchive)  # would shadow the built-in, then the hook fails
    raise RuntimeError("the plugin's hook is broken")


@hookimpl
def register_commands(cli):
    raise KeyError("no such group")
"""


def fake_distribution(root, monkeypatch, module, source, dist="game-broken", ep="broken"):
    """An installed distribution ``dist`` (a .dist-info with an entry point ``ep`` in group
    game.plugins) whose module ``module`` is ``source``, on sys.path under ``root``."""
    info = root / f"{dist.replace('-', '_')}-0.1.dist-info"
    info.mkdir()
    (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.1\n")
    (info / "entry_points.txt").write_text(f"[game.plugins]\n{ep} = {module}\n")
    (root / f"{module}.py").write_text(source)
    monkeypatch.syspath_prepend(str(root))
    monkeypatch.delitem(sys.modules, module, raising=False)
    monkeypatch.setenv("GAME_LOAD_PLUGINS", f"game-blotto,{dist}")
    monkeypatch.delenv("GAME_STRICT_PLUGINS", raising=False)
    plugins.reset()


def warning_line(stderr):
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Warning: "), stderr
    return lines[0]


@pytest.mark.parametrize("source, reason", [
    (IMPORT_ERROR, "failed to load (ImportError: No module named torch_nightly)"),
    (SYS_EXIT, "failed to load (it called sys.exit(3))"),
], ids=["import-error", "sys-exit"])
def test_a_plugin_that_cannot_be_imported_is_skipped_with_one_warning(tmp_path, monkeypatch,
                                                                       source, reason):
    module = f"game_broken_{abs(hash(source))}"
    fake_distribution(tmp_path, monkeypatch, module, source)
    result = CliRunner().invoke(cli, ["plugins"])
    assert result.exit_code == 0, result.output
    names = [p["name"] for p in json.loads(result.stdout)]
    assert "blotto" in names and "broken" not in names
    line = warning_line(result.stderr)
    assert f"plugin 'broken' (game-broken 0.1) {reason}; skipped it" in line
    assert "pip uninstall game-broken" in line and "GAME_LOAD_PLUGINS='game-blotto'" in line
    # the other plugins' commands work as before
    result = CliRunner().invoke(cli, ["run", "--plugin", "blotto", "--set", "budget=-1",
                                      "--out", str(tmp_path / "never")])
    assert result.exit_code == 2 and "Error: config key 'budget'" in result.stderr
    # for plugin development, GAME_STRICT_PLUGINS makes it one Error: line
    monkeypatch.setenv("GAME_STRICT_PLUGINS", "1")
    plugins.reset()
    result = CliRunner().invoke(cli, ["plugins"])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert lines == [f"Error: plugin 'broken' (game-broken 0.1) {reason} "
                     "(GAME_STRICT_PLUGINS is set)"], result.output


def test_a_hook_that_raises_is_skipped_and_takes_back_what_it_registered(tmp_path, monkeypatch):
    from game.archives import GrowingArchive

    fake_distribution(tmp_path, monkeypatch, "game_broken_hooks", BAD_HOOKS)
    result = CliRunner().invoke(cli, ["plugins"])
    assert result.exit_code == 0, result.output
    lines = result.stderr.strip().splitlines()  # one warning per broken hook: archives, commands
    assert len(lines) == 2 and all(x.startswith("Warning: ") for x in lines), result.stderr
    line = next(x for x in lines if "register_archives" in x)
    assert ("plugin 'broken' (game-broken 0.1) failed in its register_archives hook "
            "(RuntimeError: the plugin's hook is broken); skipped it") in line
    assert "pip uninstall game-broken" in line
    assert plugins.registry().get("archives", "growing").factory is GrowingArchive


def game(tmp_path, *args, **env):
    """``python -m game ARGS`` (the console script's main) with the fake distribution."""
    environ = {k: v for k, v in os.environ.items() if k != "GAME_STRICT_PLUGINS"}
    path = [str(tmp_path), *filter(None, [os.environ.get("PYTHONPATH")])]
    environ.update(PYTHONPATH=os.pathsep.join(path), **env)
    return subprocess.run([sys.executable, "-m", "game", *args], env=environ,
                          capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("source, reason", [
    (SYS_EXIT, "failed to load (it called sys.exit(3))"),
    (BAD_HOOKS, "failed in its register_commands hook (KeyError: 'no such group')"),
], ids=["sys-exit", "hook-raises"])
def test_game_help_works_with_a_broken_plugin_installed(tmp_path, monkeypatch, source, reason):
    fake_distribution(tmp_path, monkeypatch, "game_broken_cli", source)
    env = {"GAME_LOAD_PLUGINS": "game-blotto,game-broken"}
    for args in (["--help"], ["plugins"]):
        done = game(tmp_path, *args, **env)
        assert done.returncode == 0, done.stderr
        lines = done.stderr.strip().splitlines()  # one line per problem, warnings only
        assert all(line.startswith("Warning: plugin 'broken'") for line in lines), done.stderr
        assert any(reason in line for line in lines)
    assert "Usage: python -m game" in game(tmp_path, "--help", **env).stdout
    strict = game(tmp_path, "--help", GAME_STRICT_PLUGINS="1", **env)
    assert strict.returncode == 2 and strict.stdout == ""
    lines = strict.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: plugin 'broken'") and reason in lines[0]


def test_game_load_plugins_naming_an_unknown_distribution_warns(monkeypatch):
    monkeypatch.setenv("GAME_LOAD_PLUGINS", "game-blotto,game-blottoo")
    plugins.reset()
    result = CliRunner().invoke(cli, ["plugins"])
    assert result.exit_code == 0
    assert [p["name"] for p in json.loads(result.stdout)][0] == "blotto"
    line = warning_line(result.stderr)
    assert line.startswith("Warning: GAME_LOAD_PLUGINS names 'game-blottoo', which is not "
                           "installed; installed plugins: ")
    assert "game-blotto" in line.split("installed plugins: ")[1].split(", ")
