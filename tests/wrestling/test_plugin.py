"""The domain as `game` sees it: registration, presets, descriptors, and whole runs."""

import json

import numpy as np
import pytest
from click.testing import CliRunner
from game.cli import cli
from game.config import ConfigError, build, resolve
from game.model import Matchup
from game_wrestling import Duel, Handcrafted, Positions

TINY = ["--plugin", "wrestling", "--executor", "serial", "--quiet",
        "--set", "domain.steps=40", "--set", "n_gen=2", "--set", "n_task=4",
        "--set", "n_cell=3", "--set", "budget=48", "--set", "n_init=12",
        "--set", "batch_size=16"]


def invoke(*args):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def test_the_domain_and_its_components_are_registered(wrestling):
    domain = wrestling.get("domains", "wrestling")
    assert domain.descriptors == ("positions", "handcrafted")
    assert (domain.search_space, domain.variation, domain.evaluator, domain.renderer) == (
        "wrestling", "wrestling", "wrestling", "wrestling")
    # the analysis scores a duel by Red's share of the time closer to the centre
    assert domain.red_score(0.7, 0.3) == 0.7
    config = resolve("wrestling")
    assert config.components["descriptor"] == "positions"
    assert config.domain["steps"] == 200 and config.domain["frame_size"] == 224


def test_the_paper_preset_has_the_papers_settings(wrestling):
    paper = wrestling.get("domains", "wrestling").presets["paper"]
    assert {k: paper[k] for k in ("n_gen", "n_task", "n_cell", "budget")} == {
        "n_gen": 10, "n_task": 50, "n_cell": 20, "budget": 20000}
    assert paper["components"] == {"descriptor": "clip"}
    # the domain's quick-try settings must not leak into the paper's
    assert set(wrestling.get("domains", "wrestling").config) <= set(paper)


def test_the_paper_preset_needs_game_clip(wrestling):
    with pytest.raises(ConfigError, match="unknown descriptor 'clip'; choose from: .*positions"):
        resolve("wrestling", presets=["paper"])
    config = resolve("wrestling", presets=["paper"], overrides={
        "components": {"descriptor": "positions"}})
    assert (config.n_gen, config.n_task, config.n_cell, config.budget) == (10, 50, 20, 20000)


def test_the_quick_preset_is_small_and_runs_with_positions(wrestling):
    config = resolve("wrestling", presets=["quick"], overrides={
        "components": {"descriptor": "positions"}})
    duels = (config.n_gen * (config.budget + config.n_task**2))
    assert duels <= 12000  # minutes on 2 cores at ~40 duels/s per core
    build(config)


def test_descriptors_are_positions_and_a_scaled_summary(wrestling, walker, twitcher):
    duel = Duel()
    outcomes = duel.evaluate([Matchup(walker, twitcher, 0), Matchup(twitcher, walker, 0)])
    positions = Positions()
    positions.bind(duel, None)
    b = positions.describe(outcomes, None)
    assert b.shape == (2, 500) and b.dtype == np.float32 and positions.metric == "euclidean"
    np.testing.assert_array_equal(b[0], outcomes[0].features["voxel_positions"])
    # the mirrored duel is the mirror image: same y, negated x, red and blue swapped
    mirrored = b[1].reshape(5, 2, 25, 2)[:, ::-1] * [-1, 1]
    np.testing.assert_allclose(mirrored.ravel(), b[0], atol=1e-6)

    summary = Handcrafted().describe(outcomes, None)
    assert summary.shape == (2, 6) and summary.dtype == np.float32
    f = outcomes[0].features
    np.testing.assert_allclose(summary[0], [f["velocity"][0], f["height"][0] / 2,
                                            f["bounce"][0] / 0.2, f["velocity"][1],
                                            f["height"][1] / 2, f["bounce"][1] / 0.2], rtol=1e-6)
    np.testing.assert_allclose(summary[1], summary[0][[3, 4, 5, 0, 1, 2]], rtol=1e-6)
    assert Handcrafted().describe([], None).shape == (0, 6)


@pytest.mark.parametrize("descriptor", ["positions", "handcrafted"])
def test_a_run_completes_and_is_summarised(wrestling, tmp_path, descriptor):
    out = tmp_path / "run"
    result = invoke("run", *TINY, "--descriptor", descriptor, "--seed", "1", "--out", str(out))
    assert result.exit_code == 0, result.output
    shown = json.loads(invoke("show", str(out), "--json").output)
    assert shown["status"] == "done"
    assert [g["side"] for g in shown["generations"]] == ["blue", "red", "blue"]
    for g in shown["generations"][1:]:
        assert g["evaluations"] == 48 and g["tournament_duels"] == 16
        assert 0.0 <= g["mean_fitness"] <= g["best_fitness"] <= 1.0
    assert "wrestling run (done)" in invoke("show", str(out)).output


def test_a_run_is_deterministic(wrestling, tmp_path):
    shown = []
    for name in ("a", "b"):
        invoke("run", *TINY, "--seed", "5", "--out", str(tmp_path / name))
        summary = json.loads(invoke("show", str(tmp_path / name), "--json").output)
        summary.pop("timings")
        shown.append(summary)
    assert shown[0] == shown[1]


def test_tournament_duels_store_the_velocity(wrestling, tmp_path):
    from game.store import RunStore

    out = tmp_path / "run"
    invoke("run", *TINY, "--seed", "2", "--out", str(out))
    store = RunStore.open(str(out))
    rows = store.conn.execute("SELECT features FROM tournament WHERE valid = 1").fetchall()
    store.close()
    assert rows
    features = json.loads(rows[0][0])
    assert len(features["velocity"]) == 2 and "voxel_positions" not in features  # 500 > 256
