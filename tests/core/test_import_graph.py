"""The core's layers: the import graph of ``core/src/game``, read from the source (imports
inside functions included), has no cycle, and no module imports another inside a function
except for an optional dependency (Dask, matplotlib, imageio), which must stay importable
without its extra."""

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2] / "core" / "src"
#: what a function may import: the optional dependencies of the extras, the module of the core
#: that needs one at import (game.dask_executor imports distributed), and the two heavy
#: dependencies scikit-learn and SciPy, imported where they are used because importing them
#: takes about 1.5 s (sklearn alone 1 s) that every `game` command, `--help` included, would
#: pay; no module of the core is imported inside a function
OPTIONAL = {"matplotlib", "imageio", "imageio_ffmpeg", "distributed", "dask", "PIL", "pandas",
            "game.dask_executor", "sklearn", "scipy"}


def modules() -> dict[str, Path]:
    out = {}
    for path in sorted((ROOT / "game").rglob("*.py")):
        parts = list(path.relative_to(ROOT).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def imported(name: str, path: Path, node: ast.AST) -> list[str]:
    """The absolute module names an import node names (a ``from`` import's names too, since
    ``from . import stored`` may import a submodule)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    assert isinstance(node, ast.ImportFrom)
    if node.level:
        package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
        base = package[: len(package) - node.level + 1]
        module = ".".join(base + ([node.module] if node.module else []))
    else:
        module = node.module or ""
    return [module] + [f"{module}.{a.name}" for a in node.names]


def graph() -> tuple[dict[str, set[str]], list[str]]:
    """``({module: core modules it imports}, [function-level imports not allowed])``."""
    mods = modules()
    edges: dict[str, set[str]] = {m: set() for m in mods}
    nested: list[str] = []
    for name, path in mods.items():
        tree = ast.parse(path.read_text())
        for fn in ast.walk(tree):
            if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                for node in ast.walk(fn):
                    if isinstance(node, (ast.Import, ast.ImportFrom)):
                        targets = imported(name, path, node)
                        if not any(t.split(".")[0] in OPTIONAL or t in OPTIONAL
                                   for t in targets[:1]):
                            nested.append(f"{path.relative_to(ROOT)}:{node.lineno}: "
                                          f"{ast.unparse(node)}")
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for target in imported(name, path, node):
                    if target in mods and target != name:
                        edges[name].add(target)
    return edges, nested


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def test_the_cycle_finder_finds_a_cycle_through_three_modules():
    edges = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(edges) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_the_core_has_no_import_cycle():
    edges, _ = graph()
    assert len(edges) > 30 and "game.evaluation" in edges["game.search"]
    assert cycles(edges) == []


def test_nothing_below_the_command_line_imports_it():
    edges, _ = graph()
    assert [m for m, targets in edges.items() if "game.cli" in targets] == ["game.__main__"]


def test_no_function_level_imports_but_optional_dependencies():
    _, nested = graph()
    assert nested == []


def test_the_command_line_starts_without_the_heavy_dependencies():
    import subprocess
    import sys

    code = ("import sys, game.cli, game.builtins; print(sorted({m.split('.')[0] for m in "
            "sys.modules} & {'sklearn', 'scipy', 'matplotlib', 'pandas', 'distributed'}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "[]"
