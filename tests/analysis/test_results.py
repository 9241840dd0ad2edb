"""The analysis results as values: ``Analysis`` and ``Comparison`` survive their JSON exactly,
the JSON is the one the run store caches, hand-checkable cases give their known numbers, and
a cached analysis of an earlier release (or a damaged one) never makes a command fail."""

import json

import numpy as np
import pytest
from click.testing import CliRunner
from game import plugins
from game.analysis import analyze, pipeline
from game.analysis.compare import compare
from game.analysis.pipeline import stored
from game.analysis.points import Plane
from game.analysis.report import build_report
from game.analysis.results import Analysis, Comparison, Grid, PcaVariance, Sides
from game.analysis.tournament import AnalysisError, Tournament, run_config
from game.cli import cli
from game.plugins import registry
from game.store import RunStore
from game.testing import make_run


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two small blotto runs (seeds 0 and 1), analysed."""
    root = tmp_path_factory.mktemp("results")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-blotto")
        plugins.reset()
        for seed in (0, 1):
            store = make_run(root / f"s{seed}", "blotto", n_gen=3, budget=80, batch_size=16,
                             seed=seed)
            analyze(store)
            store.close()
        plugins.reset()
    return root


def test_an_analysis_survives_its_json_and_the_json_is_what_the_store_caches(runs):
    store = RunStore.open(runs / "s0", mode="read")
    cached = store.meta("analysis")
    a = stored(store)
    store.close()
    assert isinstance(a, Analysis)
    assert Analysis.from_json(a.to_json()) == a
    # the very JSON, key order included (timings too: they are not part of equality)
    assert json.dumps(a.to_json()) == json.dumps(cached)
    assert list(cached) == ["generations", "elo", "coverage", "qd_score", "coverage_cumulative",
                            "qd_score_cumulative", "novelty", "size", "complexity", "ratings",
                            "pca", "per_side", "grid", "duels", "invalid_duels",
                            "seed_robustness", "pair_measures", "timings"]
    # attributes and JSON say the same: generations as keys, solution ids as keys
    assert a.generations == Sides((1, 3), (2,))
    assert cached["elo"]["red"]["3"] == a.elo.red[3]
    assert cached["ratings"] == {str(i): v for i, v in a.ratings.items()}
    # a side's Elo of a generation is the mean rating of that generation's tasks
    store = RunStore.open(runs / "s0", mode="read")
    for side, gens in a.generations.items():
        for g in gens:
            assert a.elo.of(side)[g] == pytest.approx(
                np.mean([a.ratings[t] for t in store.tasks(g)]))
    # every distinct Red task against every distinct Blue task (a task may stay a task)
    tasks = a.generations.map(lambda gens: {t for g in gens for t in store.tasks(g)})
    assert a.duels == len(tasks.red) * len(tasks.blue) and set(a.ratings) == tasks.red | tasks.blue
    store.close()


def test_analyze_json_prints_the_cached_json(runs):
    out = CliRunner().invoke(cli, ["analyze", str(runs / "s1"), "--json", "--quiet"])
    assert out.exit_code == 0, out.output
    printed = json.loads(out.output)
    store = RunStore.open(runs / "s1", mode="read")
    cached = store.meta("analysis")
    store.close()
    printed.pop("timings"), cached.pop("timings")
    assert printed == cached


def test_seed_robustness_survives_its_json(runs, tmp_path):
    store = RunStore.open(runs / "s1")
    try:
        a = analyze(store, robustness_seed=99)
    finally:
        store.close()
    assert a.seed_robustness is not None and a.seed_robustness.seed == 99
    assert Analysis.from_json(json.loads(json.dumps(a.to_json()))) == a
    robust = a.to_json()["seed_robustness"]
    assert list(robust) == ["seed", "elo_spearman", "duels_valid_in_both",
                            "mean_fitness_change_red", "mean_absolute_fitness_change_red",
                            "elo_spearman_red", "elo_spearman_p_red",
                            "mean_fitness_change_blue", "mean_absolute_fitness_change_blue",
                            "elo_spearman_blue", "elo_spearman_p_blue"]
    # an analysis stored before the per-side correlations still reads, without them
    old = {k: v for k, v in robust.items() if not k.startswith("elo_spearman_")}
    from game.analysis.results import SeedRobustness

    back = SeedRobustness.from_json(old)
    assert back.side_spearman.red is None and back.elo_spearman == robust["elo_spearman"]


def test_a_comparison_survives_its_json(runs):
    stores = [RunStore.open(runs / name, mode="read") for name in ("s0", "s1")]
    try:
        c = compare(stores, ["s0", "s1"], top=2)
    finally:
        for s in stores:
            s.close()
    assert isinstance(c, Comparison)
    assert Comparison.from_json(json.loads(json.dumps(c.to_json()))) == c
    data = c.to_json()
    assert list(data) == ["runs", "top", "elo", "variants", "mann_whitney", "table", "pca",
                          "grid"]
    assert list(data["table"][0]) == [
        "run", "variant", "elo_mean", "elo_median", "coverage_red", "qd_score_red",
        "coverage_cumulative_red", "qd_score_cumulative_red", "coverage_blue", "qd_score_blue",
        "coverage_cumulative_blue", "qd_score_cumulative_blue"]
    assert data["table"][1]["coverage_blue"] == c.table[1].coverage.blue
    # each run brings its best 2 Red and 2 Blue tasks; one variant: no test
    assert [len(v) for v in c.elo.values()] == [4, 4] and c.mann_whitney == ()
    assert c.table[0].elo_mean == pytest.approx(np.mean(c.elo["s0"]))


# -- a hand-checked toy tournament through analyze ---------------------------------------------

def test_analyze_composes_the_steps_on_a_hand_made_tournament(tmp_path, monkeypatch):
    """Two Red tasks (generation 1) win every duel against two Blue tasks (generation 2),
    and the duels sit at hand-placed points: the numbers are known."""
    store = make_run(tmp_path / "toy", "blotto", n_gen=2, budget=40, batch_size=8)
    red, blue = store.tasks(1)[:2], store.tasks(2)[:2]
    toy = Tournament(red_ids=np.array(red), blue_ids=np.array(blue),
                     red_gens={1: np.array([0, 1])}, blue_gens={2: np.array([0, 1])},
                     fitness_red=np.ones((2, 2)), fitness_blue=np.zeros((2, 2)),
                     valid=np.ones((2, 2), bool), features=np.empty((2, 2), object))
    # 10 x 10 grid: the duels fall in cells (0, 0), (0, 0), (1, 1) and (2, 2): 3 of 100
    xy = np.array([[[0.01, 0.01], [0.02, 0.02]], [[0.19, 0.19], [0.21, 0.21]]])
    monkeypatch.setattr(pipeline, "play", lambda *a, **k: toy)
    monkeypatch.setattr(pipeline, "duel_points", lambda *a, **k: Plane(
        ({"both": xy},), Sides((0.75, 0.25), (0.75, 0.25))))
    a = analyze(store, bins=10)
    data = a.to_json()
    # Red won every duel: its generation's Elo is above Blue's, symmetric about 1500
    assert data["elo"]["red"]["1"] > 1500 > data["elo"]["blue"]["2"]
    assert data["elo"]["red"]["1"] - 1500 == pytest.approx(1500 - data["elo"]["blue"]["2"])
    assert set(data["ratings"]) == {str(i) for i in (*red, *blue)}
    # coverage: 3 of 100 cells for both sides; the QD-score counts each side's best score
    assert data["coverage"] == {"red": {"1": 0.03}, "blue": {"2": 0.03}}
    assert data["coverage_cumulative"] == data["coverage"]
    # each occupied cell's best score: Red's score of a won duel, Blue's 1 minus it
    won = toy_red_score(store)
    assert data["qd_score"] == {"red": {"1": pytest.approx(3 * won / 100)},
                                "blue": {"2": pytest.approx(3 * (1 - won) / 100)}}
    # the first generation of a side is all new; two duels per task, 4 duels in all
    assert data["novelty"] == {"red": {"1": 1.0}, "blue": {"2": 1.0}}
    assert data["duels"] == 4 and data["invalid_duels"] == 0
    assert data["grid"] == {"bins": 10}
    assert data["pca"] == {"explained_variance_ratio": [0.75, 0.25],
                           "explained_by_side": {"red": [0.75, 0.25], "blue": [0.75, 0.25]}}
    sizes = dict(store.conn.execute("SELECT id, size FROM solutions"))
    assert data["size"]["red"]["1"] == pytest.approx(np.mean([sizes[i] for i in red]))
    # what was cached is this analysis
    assert stored(store) == a and store.meta("analysis") == json.loads(json.dumps(data))
    store.close()


def toy_red_score(store):
    """The domain's score of a duel Red wins 1 to 0 (Blue's is 1 minus it)."""
    return registry().get("domains", run_config(store).plugin).red_score(1.0, 0.0)


# -- earlier releases and damaged caches ------------------------------------------------------

def older(data):
    """The analysis as the first release wrote it: no cumulative measures, no per-side
    descriptors, no plane in the grid, no per-side explained variance."""
    old = {k: v for k, v in data.items() if k not in (
        "coverage_cumulative", "qd_score_cumulative", "per_side")}
    if old["pca"]:
        old["pca"] = {"explained_variance_ratio": old["pca"]["explained_variance_ratio"]}
    if "plane" in old["grid"]:
        old["grid"] = {"bin_size": old["grid"]["bin_size"]}
    return old


def test_an_earlier_releases_cached_analysis_still_loads(runs):
    store = RunStore.open(runs / "s0", mode="read")
    data = store.meta("analysis")
    store.close()
    a = Analysis.from_json(older(data))
    assert a.coverage_cumulative == Sides({}, {}) and a.per_side is False
    assert a.pca == PcaVariance(tuple(data["pca"]["explained_variance_ratio"]))
    assert a.elo == Analysis.from_json(data).elo
    assert Grid.from_json({"bin_size": 0.1}).raw_units  # older than min-max planes: raw


@pytest.mark.parametrize("damage", [
    lambda d: {**d, "duels": "<script>"},
    lambda d: {**d, "grid": {"bins": "x"}},
    lambda d: {**d, "elo": {"red": {"one": 1.0}, "blue": {}}},
    lambda d: {k: v for k, v in d.items() if k != "ratings"},
    lambda d: [d],
])
def test_a_cached_analysis_this_release_cannot_read_is_analysed_again(runs, tmp_path, damage):
    run = tmp_path / "run"
    run.mkdir()
    (run / "run.sqlite").write_bytes((runs / "s0" / "run.sqlite").read_bytes())
    store = RunStore.open(run)
    good = store.meta("analysis")
    with pytest.raises(AnalysisError, match="the stored analysis cannot be read"):
        Analysis.from_json(damage(good))
    store.set_meta("analysis", damage(good))
    assert stored(store) is None
    store.close()
    # the report analyses it again (and caches the new analysis), and so does compare's opener
    store = RunStore.open(run)
    page = build_report(store, tmp_path / "site", videos=0)
    assert "Not available" not in page.read_text()
    assert stored(store) == Analysis.from_json(good)
    store.close()


def test_an_older_cached_analysis_makes_a_report(runs, tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    (run / "run.sqlite").write_bytes((runs / "s0" / "run.sqlite").read_bytes())
    store = RunStore.open(run)
    store.set_meta("analysis", older(store.meta("analysis")))
    page = build_report(store, tmp_path / "site", videos=0)
    raw = page.read_text()
    assert 'src="coverage.png"' in raw and "Not available" not in raw
    assert store.meta("analysis") == older(store.meta("analysis"))  # reused, not redone
    store.close()
