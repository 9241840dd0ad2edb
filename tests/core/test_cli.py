"""The command line as a user meets it: runs, errors, show."""

import json

import pytest
from click.testing import CliRunner
from game.cli import cli

SMALL = ["--plugin", "blotto", "--executor", "serial", "--quiet",
         "--set", "n_gen=2", "--set", "budget=120", "--set", "batch_size=16"]


def invoke(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def test_run_then_show(tmp_path):
    out = tmp_path / "run"
    result = invoke("run", *SMALL, "--seed", "3", "--out", str(out))
    assert result.exit_code == 0, result.output
    assert f"run complete: {out}" in result.output
    shown = json.loads(invoke("show", str(out), "--json").output)
    assert shown["status"] == "done"
    assert [g["side"] for g in shown["generations"]] == ["blue", "red", "blue"]
    gen1 = shown["generations"][1]
    assert gen1["evaluations"] == 120 and gen1["invalid"] == 0
    assert len(gen1["tasks"]) == 10 and all(len(t["digest"]) == 16 for t in gen1["tasks"])
    assert 0.0 <= gen1["mean_fitness"] <= gen1["best_fitness"] <= 1.0
    assert gen1["tournament_duels"] == 100
    assert shown["config"]["seed"] == 3 and "1" in shown["timings"]
    table = invoke("show", str(out))
    assert table.exit_code == 0 and "blotto run (done)" in table.output


def test_same_seed_same_summary_different_seed_different_tasks(tmp_path):
    shown = []
    for name, seed in (("a", "1"), ("b", "1"), ("c", "2")):
        invoke("run", *SMALL, "--seed", seed, "--out", str(tmp_path / name))
        s = json.loads(invoke("show", str(tmp_path / name), "--json").output)
        s.pop("timings")
        shown.append(s)
    assert shown[0] == shown[1]
    assert shown[0]["generations"][1]["tasks"] != shown[2]["generations"][1]["tasks"]


@pytest.mark.parametrize("args, message", [
    (["--plugin", "nope"], "unknown plugin 'nope'; choose from: blotto"),
    (["--plugin", "blotto", "--descriptor", "clap"], "unknown descriptor 'clap'; choose from:"),
    (["--plugin", "blotto", "--preset", "fast"],
     "unknown preset 'fast'; choose from: diversity-only"),
    (["--plugin", "blotto", "--set", "n_cells=3"], "unknown config key 'n_cells'; choose from:"),
    (["--plugin", "blotto", "--set", "budget=-5"], "config key 'budget' must be at least 1"),
    (["--plugin", "blotto", "--set", "n_task=many"], "config key 'n_task' must be of type int"),
    (["--plugin", "blotto", "--set", "fitness=best"],
     "unknown fitness 'best'; choose from: so, mo"),
    (["--plugin", "blotto", "--set", "archive=grid"], "unknown archive 'grid'; choose from:"),
    (["--plugin", "blotto", "--set", "domain.colour=1"], "unknown config key 'domain.colour'; "
                                                         "choose from: domain.fields"),
    (["--plugin", "blotto", "--set", "descriptor.frames=2"], "unknown config key "
                                                             "'descriptor.frames'; choose from: "
                                                             "descriptor.metric"),
    (["--plugin", "blotto", "--descriptor", "pixels", "--set", "descriptor.resolution=100"],
     "exceeds the frame size 64x64"),
    (["--plugin", "blotto", "--set", "domain.fields=1"],
     "config key 'domain.fields' must be at least 2, got 1"),
    (["--plugin", "blotto", "--executor", "ray"],
     "unknown executor 'ray'; choose from: dask, process, serial"),
    (["--plugin", "blotto", "--config", "missing.toml"], "cannot read config file missing.toml"),
    (["--set", "n_gen=2"], "no plugin given; choose from: blotto"),
])
def test_bad_input_is_one_line_exit_2_nothing_written(tmp_path, args, message):
    out = tmp_path / "never"
    result = CliRunner().invoke(cli, ["run", *args, "--out", str(out)])
    assert result.exit_code == 2
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), result.output
    assert message in lines[0]
    assert not out.exists()


def test_incompatible_descriptor_is_refused_before_writing(tmp_path):
    from game import hookimpl, plugins
    from game.components import Descriptor

    class NeedsHealth(Descriptor):
        dim = 1
        needs = frozenset({"health"})

    class P:
        @hookimpl
        def register_descriptors(register):
            register("health", NeedsHealth)

    plugins.register_plugin(P, "health-plugin")
    try:
        out = tmp_path / "never"
        result = CliRunner().invoke(cli, ["run", "--plugin", "blotto", "--descriptor", "health",
                                          "--out", str(out)])
    finally:
        plugins.unregister_plugin("health-plugin")
    assert result.exit_code == 2
    assert result.output.strip() == (
        "Error: descriptor 'health' needs features ['health'], but evaluator 'blotto' provides "
        "['allocations', 'margins']")
    assert not out.exists()


def test_existing_run_directory_is_never_overwritten(tmp_path):
    out = tmp_path / "run"
    assert invoke("run", *SMALL, "--out", str(out)).exit_code == 0
    before = (out / "run.sqlite").read_bytes()
    result = CliRunner().invoke(cli, ["run", *SMALL, "--out", str(out)])
    assert result.exit_code == 2
    assert "already holds a run; use --resume" in result.output
    assert (out / "run.sqlite").read_bytes() == before


def test_resume_refuses_new_settings_and_missing_runs(tmp_path):
    result = CliRunner().invoke(cli, ["run", "--resume", str(tmp_path / "nothing")])
    assert result.exit_code == 2 and "no run found at" in result.output
    result = CliRunner().invoke(cli, ["run", "--resume", str(tmp_path), "--set", "budget=3"])
    assert result.exit_code == 2 and "stored settings" in result.output


def test_config_file_and_presets(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text('n_gen = 1\nbudget = 40\n[domain]\nfields = 3\n')
    out = tmp_path / "run"
    result = invoke("run", "--plugin", "blotto", "--config", str(path), "--preset", "game-mo",
                    "--preset", "quality-only", "--executor", "serial", "--quiet",
                    "--out", str(out))
    assert result.exit_code == 0, result.output
    config = json.loads(invoke("show", str(out), "--json").output)["config"]
    assert (config["n_gen"], config["budget"], config["fitness"], config["archive"]) == (
        1, 40, "mo", "single")
    assert config["domain"]["fields"] == 3


def test_show_of_a_missing_run_is_one_line(tmp_path):
    result = CliRunner().invoke(cli, ["show", str(tmp_path / "x")])
    assert result.exit_code == 2 and result.output.startswith("Error: no run found")
