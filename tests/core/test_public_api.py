"""The public API is ``game.__all__``: plugins and examples import nothing else of the core.

Every first-party plugin and the example are checked from their source (function-level
imports included), so a plugin that reaches into ``game.store`` or ``game.config`` fails here
the day it is written; ``import game`` itself loads nothing heavy.
"""

import ast
import subprocess
import sys
from pathlib import Path

import game
import game.neural
import game.studies
import pytest

ROOT = Path(__file__).resolve().parents[2]
PLUGIN_SOURCES = sorted([*ROOT.glob("plugins/*/src/**/*.py"), *ROOT.glob("examples/*/src/**/*.py")])
# game.studies is public for plugins' studies, with the submodules it names; game.neural for
# domains whose genomes are neural policies
ALLOWED_MODULES = {"game", "game.testing", "game.studies", "game.neural",
                   *(f"game.studies.{m}" for m in game.studies.PUBLIC_MODULES)}


def core_imports(source: str) -> list[tuple[int, str]]:
    """``(line, what)`` for every import of ``game``'s modules or names in ``source`` that the
    public API does not allow: a module other than ``game``/``game.testing``/``game.studies``
    (and the study modules it names), or a name ``game`` (``game.studies``) does not export."""
    problems = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "game" and alias.name not in ALLOWED_MODULES:
                    problems.append((node.lineno, f"import {alias.name}"))
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            if node.module.split(".")[0] != "game":
                continue
            if node.module not in ALLOWED_MODULES:
                problems.append((node.lineno, f"from {node.module} import ..."))
            elif node.module == "game":
                for alias in node.names:
                    if alias.name not in game.__all__ and alias.name not in ("testing",
                                                                             "studies"):
                        problems.append((node.lineno, f"from game import {alias.name}"))
            elif node.module == "game.studies":
                for alias in node.names:
                    if alias.name not in (*game.studies.__all__, *game.studies.PUBLIC_MODULES):
                        problems.append((node.lineno, f"from game.studies import {alias.name}"))
            elif node.module == "game.neural":
                for alias in node.names:
                    if alias.name not in game.neural.__all__:
                        problems.append((node.lineno, f"from game.neural import {alias.name}"))
    return problems


def test_the_checker_finds_each_kind_of_reach_into_the_core():
    source = (
        "import game\n"
        "from game import Evaluator, hookimpl\n"
        "from game.testing import DomainConformance\n"
        "from game.store import RunStore\n"
        "import game.config\n"
        "def later():\n"
        "    from game import registry\n"
        "    from game.plugins import registry\n"
        "from game.studies import Study, sections\n"
        "from game.studies.stats import band\n"
        "from game.studies import load_study\n"
        "from game.studies.runner import run_study\n"
        "from game.neural import MLP, choose\n"
        "from game.neural import _structure\n"
    )
    assert sorted(core_imports(source)) == [
        (4, "from game.store import ..."), (5, "import game.config"),
        (7, "from game import registry"), (8, "from game.plugins import ..."),
        (11, "from game.studies import load_study"), (12, "from game.studies.runner import ..."),
        (14, "from game.neural import _structure"),
    ]


def test_first_party_plugins_and_examples_import_only_the_public_api():
    assert len(PLUGIN_SOURCES) > 20  # the four plugins and the example are all found
    problems = [f"{path.relative_to(ROOT)}:{line}: {what}"
                for path in PLUGIN_SOURCES for line, what in core_imports(path.read_text())]
    assert problems == []


def test_every_public_name_resolves_to_what_its_module_defines():
    import importlib

    for name, module in game._LAZY.items():
        assert getattr(game, name) is getattr(importlib.import_module(module), name), name
    assert set(dir(game)) >= set(game.__all__)
    with pytest.raises(AttributeError, match="no attribute 'registry'"):
        game.registry  # noqa: B018


def test_import_game_loads_no_heavy_module():
    code = ("import sys, game; heavy = [m for m in ('numpy', 'click', 'game.store', "
            "'game.config', 'sklearn') if m in sys.modules]; print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "[]"
