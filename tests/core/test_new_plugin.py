"""``game new-plugin NAME``: the skeleton a plugin author starts from installs and passes its
own tests as written; a bad name or an existing folder is refused before anything is written."""

import ast
import os
import subprocess
import sys
import sysconfig
import tomllib
from pathlib import Path

import game
import pytest
from click.testing import CliRunner
from game.cli import cli

FILES = ["README.md", "pyproject.toml", "src/game_demo/__init__.py", "tests/test_conformance.py"]


def new_plugin(*args):
    return CliRunner().invoke(cli, ["new-plugin", *args], catch_exceptions=False)


def written(folder):
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file())


def test_writes_a_distribution_folder_with_a_game_plugins_entry_point(tmp_path):
    result = new_plugin("demo", "--out", str(tmp_path / "new"))
    target = tmp_path / "new" / "game-demo"
    assert result.exit_code == 0, result.output
    assert result.output == f"Wrote {target}: pip install -e {target} && pytest {target}\n"
    assert written(target) == FILES  # no LICENSE: the README asks for one
    project = tomllib.loads((target / "pyproject.toml").read_text())
    assert project["project"]["name"] == "game-demo"
    assert project["project"]["entry-points"] == {"game.plugins": {"demo": "game_demo"}}
    assert project["project"]["dependencies"] == ["game-core>=0.1,<0.2", "numpy"]
    assert "add a `LICENSE` file" in (target / "README.md").read_text()
    module = (target / "src/game_demo/__init__.py").read_text()
    assert 'register(\n        "demo",\n        search_space="demo",' in module


def test_the_plugin_imports_only_the_public_api(tmp_path):
    new_plugin("demo", "--out", str(tmp_path))
    imports = set()
    for rel in ("src/game_demo/__init__.py", "tests/test_conformance.py"):
        for node in ast.walk(ast.parse((tmp_path / "game-demo" / rel).read_text())):
            if isinstance(node, ast.ImportFrom) and node.module.split(".")[0] == "game":
                imports |= {(node.module, a.name) for a in node.names}
            elif isinstance(node, ast.Import):
                assert all(a.name.split(".")[0] != "game" for a in node.names)
    assert {m for m, _ in imports} == {"game", "game.testing"}
    assert {n for m, n in imports if m == "game"} <= set(game.__all__)


@pytest.mark.parametrize("name, message", [
    ("Demo", "plugin name 'Demo' is not a valid Python identifier part: use lowercase letters"),
    ("my-domain", "plugin name 'my-domain' is not a valid Python identifier part"),
    ("demo_", "plugin name 'demo_' is not a valid Python identifier part"),
    ("_demo", "plugin name '_demo' is not a valid Python identifier part"),
    ("de mo", "plugin name 'de mo' is not a valid Python identifier part"),
    ("", "plugin name '' is not a valid Python identifier part"),
    ("core", "plugin name 'core' is reserved (game-core is GAME's own distribution)"),
    ("blotto", "a distribution game-blotto is already installed; choose another name"),
])
def test_a_bad_name_is_one_error_line_and_writes_nothing(tmp_path, name, message):
    result = new_plugin(name, "--out", str(tmp_path / "new"))
    assert result.exit_code == 2
    assert result.output.startswith(f"Error: {message}") and result.output.count("\n") == 1
    assert not (tmp_path / "new").exists()


def test_an_existing_folder_is_refused_and_left_as_it_was(tmp_path):
    (tmp_path / "game-demo").mkdir()
    (tmp_path / "game-demo" / "mine.py").write_text("x = 1\n")
    result = new_plugin("demo", "--out", str(tmp_path))
    assert result.exit_code == 2
    assert result.output == (f"Error: {tmp_path / 'game-demo'} already exists; remove it or "
                             "choose another --out\n")
    assert written(tmp_path / "game-demo") == ["mine.py"]


@pytest.mark.slow
def test_the_written_plugin_installs_and_passes_its_own_tests(tmp_path):
    # the console script as a user runs it, then pip and pytest in a throwaway venv that sees
    # this environment's packages (game-core, numpy, pytest) but installs into its own
    env = {k: v for k, v in os.environ.items()
           if k != "GAME_LOAD_PLUGINS" and not k.startswith("PYTEST_")}
    env.update(PIP_DISABLE_PIP_VERSION_CHECK="1", PIP_NO_INPUT="1")
    made = subprocess.run([sys.executable, "-m", "game", "new-plugin", "demo", "--out",
                           str(tmp_path)], capture_output=True, text=True, env=env, timeout=120)
    assert made.returncode == 0, made.stderr
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", "--system-site-packages",
                    str(venv)], check=True, timeout=60)
    python = str(venv / "bin" / "python")
    site = subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_paths()"
                           "['purelib'])"], capture_output=True, text=True, check=True).stdout
    # a venv made from a venv sees the base interpreter's packages, not this one's: add them
    (Path(site.strip()) / "_outer.pth").write_text(
        f"import site; site.addsitedir({sysconfig.get_paths()['purelib']!r})\n")
    pip = subprocess.run([python, "-m", "pip", "install", "-q", "--no-deps",
                          "--no-build-isolation", "-e", str(tmp_path / "game-demo")],
                         capture_output=True, text=True, env=env, timeout=180)
    assert pip.returncode == 0, pip.stdout + pip.stderr
    tests = subprocess.run([python, "-m", "pytest", "-v", "-p", "no:cacheprovider",
                            str(tmp_path / "game-demo")], capture_output=True, text=True,
                           env=env, cwd=tmp_path, timeout=300)
    assert tests.returncode == 0, tests.stdout[-3000:] + tests.stderr[-3000:]
    for test in ("TestConformance::test_domain_is_registered_with_compatible_components",
                 "TestConformance::test_evaluation_is_the_same_in_a_fresh_process",
                 "TestConformanceOneRound::test_descriptors_have_declared_dimension",
                 "test_rock_loses_every_round_to_paper"):
        assert f"{test} PASSED" in tests.stdout, tests.stdout[-3000:]
