"""The domain as `game` sees it: registration, presets, score, whole runs, replays."""

import json

import numpy as np
import pytest
from click.testing import CliRunner
from game.cli import cli
from game.config import ConfigError, build, resolve
from game.testing import make_run, run_content

from .conftest import SMALL

TINY = ["--plugin", "parabellum", "--quiet",
        *[x for k, v in SMALL.items() for x in ("--set", f"domain.{k}={v}")],
        "--set", "n_gen=2", "--set", "n_task=3", "--set", "n_cell=3", "--set", "budget=16",
        "--set", "n_init=8", "--set", "batch_size=8"]
SETTINGS = {"n_gen": 2, "n_task": 3, "n_cell": 3, "budget": 16, "n_init": 8, "batch_size": 8,
            "seed": 4, "domain": dict(SMALL)}


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args], catch_exceptions=False)


def test_the_domain_and_its_components_are_registered(parabellum):
    domain = parabellum.get("domains", "parabellum")
    assert domain.descriptors == ("parabellum-handcrafted", "parabellum-positions")
    assert (domain.search_space, domain.variation, domain.evaluator, domain.renderer) == (
        "parabellum",) * 4
    assert {"parabellum-positions", "parabellum-handcrafted"} <= set(
        parabellum.names("descriptors"))
    config = resolve("parabellum")
    assert config.components["descriptor"] == "parabellum-handcrafted"
    assert config.domain == {"init_depth": 3, "init_shape": "reference", "steps": 100,
                             "units": 32, "probes": 4,
                             "batch": 16, "geometry": "reference", "fitness": "reference",
                             "frame_size": 224, "dot": 2,
                             # the neural controller's (domain.controller=neural), unused by bt
                             "controller": "bt", "hidden": "32", "activation": "tanh",
                             "density": 1.0, "iso_sigma": 0.01, "line_sigma": 0.2,
                             "prune": 0.01, "grow": 0.01}


def test_the_score_is_red_share_of_the_difference(parabellum):
    domain = parabellum.get("domains", "parabellum")
    assert domain.red_score(1.0, 0.0) == 1.0
    assert domain.red_score(0.0, 1.0) == 0.0
    assert domain.red_score(0.3, 0.3) == 0.5
    assert domain.red_score(0.9, 0.5) == pytest.approx(0.7)


def test_the_paper_preset_has_the_papers_settings_and_needs_game_clip(parabellum):
    paper = parabellum.get("domains", "parabellum").presets["paper"]
    assert {k: paper[k] for k in ("n_gen", "n_task", "n_cell", "budget")} == {
        "n_gen": 20, "n_task": 100, "n_cell": 25, "budget": 100000}
    assert paper["components"] == {"descriptor": "clip"}
    with pytest.raises(ConfigError, match="unknown descriptor 'clip'"):
        resolve("parabellum", presets=["paper"])
    config = resolve("parabellum", presets=["paper"], overrides={
        "components": {"descriptor": "parabellum-positions"}})
    assert (config.n_gen, config.n_task, config.n_cell, config.budget) == (20, 100, 25, 100000)
    assert set(parabellum.get("domains", "parabellum").config) <= set(paper)


def test_the_quick_preset_is_a_few_minutes_of_battles(parabellum):
    config = resolve("parabellum", presets=["quick"])
    duels = config.n_gen * (config.budget + 2 * config.n_task ** 2)
    assert duels <= 12000  # ~3 minutes at ~70 battles/s (2 workers)
    build(config)
    first = resolve("parabellum")
    assert first.n_gen * first.budget <= 1000  # the first try is smaller still


def test_blue_can_start_from_hand_written_trees(parabellum):
    comps = build(resolve("parabellum", overrides={"init_tasks": "classic"}))
    named = comps.search_space.named_genomes("blue")
    assert len(named["classic"]) == 4 and named["stand"] == [("A", ("stand",))]
    for tree in named["classic"]:
        assert comps.search_space.validate(tree, "blue") is None


def test_bad_options_end_in_one_line(parabellum):
    with pytest.raises(ConfigError, match="'domain.units' must be at most 51, got 60"):
        build(resolve("parabellum", overrides={"domain": {"units": 60}}))
    with pytest.raises(ConfigError, match="'domain.steps' must be at least 1, got 0"):
        build(resolve("parabellum", overrides={"domain": {"steps": 0}}))


@pytest.mark.filterwarnings("ignore:os.fork:RuntimeWarning")  # ffmpeg's fork-exec: safe
def test_a_run_completes_is_shown_and_replayed(parabellum, tmp_path):
    out = tmp_path / "run"
    result = invoke("run", *TINY, "--executor", "serial", "--seed", "1", "--out", out)
    assert result.exit_code == 0, result.output
    shown = json.loads(invoke("show", out, "--json").output)
    assert shown["status"] == "done"
    assert [g["side"] for g in shown["generations"]] == ["blue", "red", "blue"]
    for g in shown["generations"][1:]:
        assert g["evaluations"] == 16 and g["tournament_duels"] == 9
        assert 0.0 <= g["mean_fitness"] <= g["best_fitness"] <= 1.0
    assert "parabellum run (done)" in invoke("show", out).output

    from game.store import RunStore

    store = RunStore.open(str(out))
    rows = store.conn.execute("SELECT red_id, blue_id, fitness_red, features FROM tournament"
                              " WHERE valid = 1 ORDER BY generation DESC, idx").fetchall()
    genomes = store.conn.execute("SELECT genome FROM solutions LIMIT 3").fetchall()
    store.close()
    features = json.loads(rows[0][3])
    # every feature is small enough to be stored here (the core keeps those of <= 256 values)
    assert set(features) == {"actions_red", "actions_blue", "remaining_health", "mean_health",
                             "end_step", "unit_positions", "atomic_counts_red",
                             "atomic_ids_red", "atomic_counts_blue", "atomic_ids_blue"}
    assert len(features["actions_red"]) == 7
    # the per-atomic activations: every unit at every step, per side
    per_side = 5 * SMALL["units"] * SMALL["steps"]
    assert sum(features["atomic_counts_red"]) == sum(features["atomic_counts_blue"]) == per_side
    assert all(json.loads(g[0]).startswith(("F(", "S(", "A(", "C(")) for g in genomes)
    red, blue, fitness = rows[0][:3]
    video = tmp_path / "duel.mp4"
    result = invoke("replay", out, "--red", red, "--blue", blue, "--out", video)
    assert result.exit_code == 0, result.output
    assert "30 frames of 64x64" in result.output and f"fitness red {fitness:.4g}" in \
        result.output
    import imageio.v3 as iio

    assert iio.imread(video, index=None, plugin="FFMPEG").shape == (30, 64, 64, 3)


def test_a_bad_tree_from_the_user_ends_in_one_line(parabellum, tmp_path):
    from game_parabellum import TreeError, Trees

    with pytest.raises(TreeError) as info:
        Trees().from_json("F(A(attack closest any), A(hold))")
    assert str(info.value) == ("bad tree at character 26: unknown action 'hold'; choose "
                               "from: stand, attack, heal, move, go_to, set_target")


@pytest.mark.slow
def test_process_workers_give_the_serial_run(parabellum, tmp_path):
    serial = make_run(tmp_path / "serial", "parabellum", **SETTINGS)
    process = make_run(tmp_path / "process", "parabellum", executor="process", **SETTINGS)
    assert run_content(process) == run_content(serial)
    assert np.isfinite([r[4] for r in run_content(serial)["tournament"]]).all()


def test_analyze_reports_the_entropy_over_atomics(parabellum, tmp_path):
    from game.analysis import measures
    from game.store import RunStore

    out = tmp_path / "run"
    assert invoke("run", *TINY, "--executor", "serial", "--seed", "2", "--out", out).exit_code == 0
    result = json.loads(invoke("analyze", out, "--json", "--quiet").output)
    store = RunStore.open(str(out))
    rows = store.conn.execute("SELECT features FROM analysis_duels WHERE valid = 1").fetchall()
    store.close()
    feats = [json.loads(r[0]) for r in rows]
    # the red side's mean over the duels of the entropy (log2) of its per-atomic counts
    assert len(feats) == 9 and list(result["complexity"]["red"]) == ["1"]  # red gen 1 x 3 blues
    red = result["complexity"]["red"]["1"]
    assert red == pytest.approx(np.mean([measures.entropy(f["atomic_counts_red"])
                                         for f in feats]), abs=1e-9)
    header = invoke("analyze", out, "--quiet").output.splitlines()[2]
    assert header.count("┃") == 11  # ten columns: complexity is the last
