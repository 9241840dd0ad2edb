"""What a run records of the code and environment it ran with (meta ``versions``), as a user
reads it back with ``game show --json``: game-core and the plugins it used, Python, and the
libraries that decide its numbers where they are installed."""

import importlib.metadata
import json
import sys

import numpy
import pymunk
import pytest
import sklearn
from click.testing import CliRunner
from game.cli import cli

SMALL = ["--plugin", "blotto", "--executor", "serial", "--quiet",
         "--set", "n_gen=1", "--set", "budget=20", "--set", "n_task=2", "--set", "n_cell=2"]


def shown_versions(tmp_path, name="run"):
    out = tmp_path / name
    result = CliRunner().invoke(cli, ["run", *SMALL, "--out", str(out)], catch_exceptions=False)
    assert result.exit_code == 0, result.output
    shown = CliRunner().invoke(cli, ["show", str(out), "--json"], catch_exceptions=False)
    return json.loads(shown.output)["versions"]


def test_a_run_records_python_and_the_numeric_libraries(tmp_path):
    torch = pytest.importorskip("torch")  # the test requirements install all five
    jax = pytest.importorskip("jax")
    versions = shown_versions(tmp_path)
    assert versions == {
        "game-core": "0.1.0",
        "game-blotto": "0.1.0",  # the domain's distribution; no other plugin was used
        "python": "{}.{}.{}".format(*sys.version_info[:3]),
        "numpy": numpy.__version__,
        "scikit-learn": sklearn.__version__,
        "torch": torch.__version__,  # with its build tag, e.g. 2.13.0+cpu
        "jax": jax.__version__,
        "pymunk": pymunk.version,
    }


def test_a_library_that_is_not_installed_is_left_out(tmp_path, monkeypatch):
    real = importlib.metadata.version

    def without_torch_and_jax(name):
        if name in ("torch", "jax"):
            raise importlib.metadata.PackageNotFoundError(name)
        return real(name)

    monkeypatch.setattr(importlib.metadata, "version", without_torch_and_jax)
    versions = shown_versions(tmp_path)
    assert list(versions) == ["game-core", "game-blotto", "python", "numpy", "scikit-learn",
                              "pymunk"]
