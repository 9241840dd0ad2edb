"""Analysis: Elo on known answers, the measures on hand-made cases, and the commands on runs."""

import contextlib
import json

import numpy as np
import pytest
from click.testing import CliRunner
from game import hookimpl, plugins
from game.analysis import analyze
from game.analysis.compare import compare
from game.analysis.elo import elo_ratings
from game.analysis.lineage import ancestry
from game.analysis.measures import coverage_qd, entropy, grid_cells, novelty, side_measures
from game.analysis.points import tournament_points
from game.analysis.results import Grid, Sides
from game.analysis.tournament import AnalysisError, parse_generations
from game.cli import cli
from game.coevolution import Game
from game.config import resolve
from game.store import RunStore
from game.testing import make_run as run_blotto


def make_run(tmp_path, name="run", **core):
    return run_blotto(tmp_path / name, "blotto", **{"n_gen": 4, "budget": 150, "batch_size": 16,
                                                   **core})


# -- Elo ------------------------------------------------------------------------------------

@pytest.mark.parametrize("p", [0.5, 0.75, 0.9, 0.2])
def test_two_players_with_a_fixed_win_rate_end_at_the_known_gap(p):
    red, blue = elo_ratings(np.array([[p]]), prior=0.0)
    assert red[0] - blue[0] == pytest.approx(400 * np.log10(p / (1 - p)), abs=1e-3)
    assert (red[0] + blue[0]) / 2 == pytest.approx(1500)


def test_many_games_at_a_fixed_rate_give_the_same_gap_and_the_prior_barely_matters():
    s = np.full((1, 400), 0.75)  # one Red against 400 equal Blues
    red, blue = elo_ratings(s, prior=1.0)
    assert red[0] - blue.mean() == pytest.approx(400 * np.log10(3), rel=0.01)


def test_a_dominant_player_ranks_first_and_ratings_stay_bounded():
    rng = np.random.default_rng(0)
    s = rng.random((6, 5))
    s[2] = 1.0  # Red player 2 wins every duel
    red, blue = elo_ratings(s)
    assert red.argmax() == 2 and red[2] > blue.max()
    assert np.isfinite(red).all() and np.abs(np.concatenate([red, blue]) - 1500).max() < 2000


def test_elo_recovers_the_order_of_latent_strengths():
    from scipy.stats import spearmanr

    rng = np.random.default_rng(1)
    sr, sb = rng.normal(0, 300, 40), rng.normal(0, 300, 30)
    p = 1 / (1 + 10 ** ((sb[None] - sr[:, None]) / 400))
    red, blue = elo_ratings((rng.random(p.shape) < p).astype(float))
    assert spearmanr(red, sr).statistic > 0.8 and spearmanr(blue, sb).statistic > 0.8


def test_swapping_sides_mirrors_the_ratings():
    s = np.random.default_rng(2).random((4, 3))
    red, blue = elo_ratings(s)
    blue2, red2 = elo_ratings(1 - s.T)
    np.testing.assert_allclose(red, red2, atol=1e-3)
    np.testing.assert_allclose(blue, blue2, atol=1e-3)


def test_masked_duels_do_not_count():
    s = np.array([[0.75, 0.0]])
    red, blue = elo_ratings(s, mask=np.array([[True, False]]), prior=0.0)
    assert red[0] - blue[0] == pytest.approx(400 * np.log10(3), abs=1e-3)


# -- measures -------------------------------------------------------------------------------

def test_coverage_and_qd_score_keep_the_best_per_cell():
    xy = np.array([[0.01, 0.01], [0.02, 0.02], [0.99, 0.99], [1.0, 1.0]])
    cells = grid_cells(xy, 10)
    assert cells.tolist() == [0, 0, 99, 99]
    cov, qd = coverage_qd(cells, np.array([0.2, 0.6, 1.0, 0.1]), 100)
    assert cov == 0.02 and qd == pytest.approx((0.6 + 1.0) / 100)


def _two_by_two_tournament():
    from game.analysis.tournament import Tournament

    return Tournament(red_ids=np.array([1, 2]), blue_ids=np.array([3, 4]),
                      red_gens={1: np.array([0, 1])}, blue_gens={2: np.array([0, 1])},
                      fitness_red=np.zeros((2, 2)), fitness_blue=np.zeros((2, 2)),
                      valid=np.ones((2, 2), bool), features=np.empty((2, 2), object))


def test_side_measures_divide_by_every_cell_of_the_grid():
    t = _two_by_two_tournament()
    s = np.array([[0.2, 0.6], [1.0, 0.4]])  # Red's score in duel (red row, blue column)
    xy = np.array([[[0.01, 0.01], [0.02, 0.02]], [[0.55, 0.55], [0.99, 0.99]]])
    # PCA grid, 10 x 10 = 100 cells: the duels fall in cells 0, 0, 55 and 99, so 3 of 100 are
    # occupied. Red's elites: cell 0 max(0.2, 0.6), cell 55 1.0, cell 99 0.4 -> QD 2.0 / 100.
    # Blue scores 1 - s: cell 0 max(0.8, 0.4), cell 55 0.0, cell 99 0.6 -> QD 1.4 / 100.
    out = side_measures(t, s, Sides(xy, xy), Grid(bins=10))
    assert out.coverage == Sides({1: pytest.approx(0.03)}, {2: pytest.approx(0.03)})
    assert out.qd_score == Sides({1: pytest.approx(0.02)}, {2: pytest.approx(0.014)})
    # the paper's 100 x 100 grid: cells (1, 1), (2, 2), (55, 55), (99, 99), 4 of 10 000
    out = side_measures(t, s, Sides(xy, xy), Grid(bins=100))
    assert out.coverage.red[1] == pytest.approx(4 / 10_000)
    # raw 2-D behaviours on cells of side 0.25 over [0, 1]^2: 4 x 4 = 16 cells; the points
    # fall in cells (0, 0), (0, 0), (2, 2), (3, 3): 3 of 16
    out = side_measures(t, s, Sides(xy, xy), Grid(bin_size=0.25, plane="min-max"))
    assert out.coverage.red[1] == pytest.approx(3 / 16)
    assert out.qd_score.red[1] == pytest.approx(2.0 / 16)


def test_coverage_and_qd_score_are_also_cumulative_over_generations():
    from game.analysis.tournament import Tournament

    # Red tasks 1 (gen 1) and 2 (gen 3), Blue tasks 3 (gen 2) and 4 (gen 4); 10 x 10 grid
    t = Tournament(red_ids=np.array([1, 2]), blue_ids=np.array([3, 4]),
                   red_gens={1: np.array([0]), 3: np.array([1])},
                   blue_gens={2: np.array([0]), 4: np.array([1])},
                   fitness_red=np.zeros((2, 2)), fitness_blue=np.zeros((2, 2)),
                   valid=np.ones((2, 2), bool), features=np.empty((2, 2), object))
    s = np.array([[0.2, 0.6], [1.0, 0.4]])  # Red's score; Blue's is 1 - s
    # duel cells: (1, 3) -> 0, (1, 4) -> 55, (2, 3) -> 0, (2, 4) -> 99
    xy = np.array([[[0.01, 0.01], [0.55, 0.55]], [[0.01, 0.02], [0.99, 0.99]]])
    out = side_measures(t, s, Sides(xy, xy), Grid(bins=10))
    # Red gen 1: cells 0 (0.2), 55 (0.6); gen 3: cells 0 (1.0), 99 (0.4)
    # cumulative at gen 3: cells 0 max(0.2, 1.0), 55 0.6, 99 0.4 -> 3 cells, QD 2.0 / 100
    assert out.coverage.red == {1: pytest.approx(0.02), 3: pytest.approx(0.02)}
    assert out.qd_score.red == {1: pytest.approx(0.008), 3: pytest.approx(0.014)}
    assert out.coverage_cumulative.red == {1: pytest.approx(0.02), 3: pytest.approx(0.03)}
    assert out.qd_score_cumulative.red == {1: pytest.approx(0.008), 3: pytest.approx(0.02)}
    # Blue gen 2: cell 0 max(0.8, 0.0); gen 4: cells 55 (0.4), 99 (0.6)
    # cumulative at gen 4: cells 0 0.8, 55 0.4, 99 0.6 -> 3 cells, QD 1.8 / 100
    assert out.coverage.blue == {2: pytest.approx(0.01), 4: pytest.approx(0.02)}
    assert out.coverage_cumulative.blue == {2: pytest.approx(0.01), 4: pytest.approx(0.03)}
    assert out.qd_score_cumulative.blue == {2: pytest.approx(0.008), 4: pytest.approx(0.018)}


def test_a_2d_plane_is_min_max_normalised_before_binning_unless_raw_units():
    from game.analysis.measures import minmax, unit_bin_cells

    # raw points (0.1, 0.1), (0.12, 0.12), (0.2, 0.2): min-max -> (0, 0), (0.2, 0.2), (1, 1)
    (scaled,) = minmax([np.array([[0.1, 0.1], [0.12, 0.12], [0.2, 0.2]])])
    np.testing.assert_allclose(scaled, [[0, 0], [0.2, 0.2], [1, 1]])
    # cells of side 0.25: 4 x 4; (1, 1) falls in the last cell (3, 3) = 15
    assert unit_bin_cells(scaled, 0.25)[0].tolist() == [0, 0, 15]
    assert unit_bin_cells(scaled, 0.25)[1] == 16
    assert unit_bin_cells(scaled, 0.05)[1] == 400  # the reference's Hearthbreaker table
    t = _two_by_two_tournament()
    s = np.array([[0.2, 0.6], [1.0, 0.4]])
    raw = np.array([[[0.1, 0.1], [0.12, 0.12]], [[0.2, 0.2], [0.2, 0.2]]])
    (norm,) = minmax([raw])
    # min-max: cells 0, 0, 15, 15 -> 2 of 16; raw units: all four in cell (0, 0) -> 1 of 16
    out = side_measures(t, s, Sides(norm, norm), Grid(bin_size=0.25, plane="min-max"))
    assert out.coverage.red[1] == pytest.approx(2 / 16)
    assert out.qd_score.red[1] == pytest.approx((0.6 + 1.0) / 16)
    out = side_measures(t, s, Sides(raw, raw), Grid(bin_size=0.25, plane="raw"))
    assert out.coverage.red[1] == pytest.approx(1 / 16)


def test_novelty_counts_ranking_vectors_not_seen_before():
    # rows: tasks; generation 1 = rows 0, 1; generation 3 = rows 2 (same ranking as row 0), 3
    s = np.array([[0.9, 0.1, 0.5], [0.1, 0.9, 0.5], [0.8, 0.2, 0.4], [0.5, 0.5, 0.9]])
    out = novelty(s, {1: np.array([0, 1]), 3: np.array([2, 3])})
    assert out == {1: 1.0, 3: 0.5}


def test_entropy_in_bits():
    assert entropy([1, 1, 1, 1]) == pytest.approx(2.0)
    assert entropy([5, 0, 0]) == 0.0 and entropy([]) == 0.0


def test_generations_are_parsed_and_checked():
    assert parse_generations("1-3,6", 8) == [1, 2, 3, 6]
    assert parse_generations(None, 3) == [1, 2, 3]
    with pytest.raises(AnalysisError, match="generation 9 is out of range: the run has "
                                            "generations 0 to 8"):
        parse_generations("2,9", 8)
    with pytest.raises(AnalysisError, match="cannot read generations 'x'"):
        parse_generations("x", 8)


# -- on runs --------------------------------------------------------------------------------

def test_analyze_plays_every_pair_reuses_the_runs_duels_and_is_stored(tmp_path):
    store = make_run(tmp_path)
    result = analyze(store)
    assert result.generations == Sides((1, 3), (2, 4))
    red = {i for g in (1, 3) for i in store.tasks(g)}
    blue = {i for g in (2, 4) for i in store.tasks(g)}
    rows = store.conn.execute("SELECT red_id, blue_id, fitness_red FROM analysis_duels").fetchall()
    assert {(r, b) for r, b, _ in rows} == {(r, b) for r in red for b in blue}
    assert result.duels == len(red) * len(blue)
    # the run's own tournament of generation 2 (Blue's new tasks vs Red's) is among them
    played = {(r, b): f for r, b, f in rows}
    for d in store.duels(2):
        assert played[(d.red_id, d.blue_id)] == d.fitness_red
    assert store.meta("analysis")["elo"] == result.to_json()["elo"]
    assert set(result.ratings) == red | blue
    for side, gens in result.generations.items():
        for g in gens:
            assert 0 < result.coverage.of(side)[g] <= 1
            assert 0 <= result.qd_score.of(side)[g] <= result.coverage.of(side)[g]
            assert 0 <= result.novelty.of(side)[g] <= 1
    assert result.novelty.red[1] == 1.0  # the first generation is all new
    for side, gens in result.generations.items():  # cumulative: never below, never falling
        for each, cumulative in ((result.coverage, result.coverage_cumulative),
                                 (result.qd_score, result.qd_score_cumulative)):
            cum = [cumulative.of(side)[g] for g in gens]
            assert cum[0] == each.of(side)[gens[0]] and cum == sorted(cum)
            assert all(c >= each.of(side)[g] for c, g in zip(cum, gens, strict=True))
    points = tournament_points(store)
    assert points.xy.shape == (len(rows), 2)
    assert points.xy.min() >= 0 and points.xy.max() <= 1
    # a second analysis plays nothing new and gives the same numbers (timings aside)
    again = analyze(store, executor="nope-never-built")
    assert again == result
    assert {k: v for k, v in again.to_json().items() if k != "timings"} == {
        k: v for k, v in result.to_json().items() if k != "timings"}


def test_analysed_duels_replay_to_the_same_fitness(tmp_path):
    from game.config import build
    from game.model import Matchup

    store = make_run(tmp_path, n_gen=2)
    analyze(store)
    config = resolve(None, file=store.meta("config"))
    comps = build(config)
    rows = store.conn.execute("SELECT red_id, blue_id, fitness_red FROM analysis_duels"
                              " LIMIT 20").fetchall()
    genomes = {k: comps.search_space.from_json(v)
               for k, v in store.genomes({x for r in rows for x in r[:2]}).items()}
    outcomes = comps.evaluator.evaluate(
        [Matchup(genomes[r], genomes[b], config.duel_seed) for r, b, _ in rows])
    assert [o.fitness_red for o in outcomes] == [f for _, _, f in rows]


def test_seed_robustness_reports_changes_and_rank_correlation(tmp_path):
    store = make_run(tmp_path, n_gen=2)
    robust = analyze(store, robustness_seed=12345).seed_robustness
    assert robust.seed == 12345
    assert robust.mean_absolute_fitness_change.red > 0  # blotto's noise depends on the seed
    assert -1 <= robust.elo_spearman <= 1
    assert robust.mean_fitness_change.red == pytest.approx(-robust.mean_fitness_change.blue)
    # the run's own duel seed (or a negative one, which means it) would compare the run with
    # itself: perfect robustness by construction, so it is refused
    own = resolve(None, file=store.meta("config")).duel_seed
    for seed in (own, -1):
        with pytest.raises(AnalysisError, match="robustness seed"):
            analyze(store, robustness_seed=seed)


def test_lineage_goes_back_to_random_origins(tmp_path):
    store = make_run(tmp_path)
    best = store.tasks(4)[0]
    rows = ancestry(store, best)
    assert rows[0].id == best and rows[0].generation == 4
    ids = {r.id for r in rows}
    assert all(set(r.parents) <= ids for r in rows)
    origins = [r for r in rows if not r.parents]
    assert origins and all(r.genome for r in origins)
    assert max(r.generation for r in rows) == 4 and min(r.generation for r in rows) < 4
    with pytest.raises(AnalysisError, match="solution 999999 does not exist in this run"):
        ancestry(store, 999999)


def test_behavioural_complexity_from_action_counts(tmp_path):
    import game_blotto

    class Acting(game_blotto.Duel):
        def __init__(self, **kw):
            super().__init__(**kw)
            self.features = {**self.features, "actions_red": 2, "actions_blue": 2}

        def evaluate(self, matchups):
            out = super().evaluate(matchups)
            return [type(o)(o.fitness_red, o.fitness_blue,
                            features={**o.features, "actions_red": [1, 1], "actions_blue": [3, 0]},
                            trajectory=o.trajectory) for o in out]

    result = _analysed_with_evaluator(tmp_path, Acting)
    assert result.complexity == Sides({1: 1.0}, {2: 0.0})


def test_behavioural_complexity_reads_atomic_counts_first(tmp_path):
    """A domain with per-atomic counts (parabellum's ``atomic_counts_*``) gets the entropy
    over atomics, not over its coarser ``actions_*``."""
    import game_blotto

    class Acting(game_blotto.Duel):
        def __init__(self, **kw):
            super().__init__(**kw)
            self.features = {**self.features, "actions_red": 2, "actions_blue": 2,
                             "atomic_counts_red": 4, "atomic_counts_blue": 4}

        def evaluate(self, matchups):
            out = super().evaluate(matchups)
            return [type(o)(o.fitness_red, o.fitness_blue,
                            features={**o.features, "actions_red": [1, 1], "actions_blue": [3, 0],
                                      "atomic_counts_red": [1, 1, 1, 1],
                                      "atomic_counts_blue": [2, 0, 2, 0]},
                            trajectory=o.trajectory) for o in out]

    result = _analysed_with_evaluator(tmp_path, Acting)
    assert result.complexity == Sides({1: 2.0}, {2: 1.0})


def test_compare_two_seeds_of_two_presets(tmp_path):
    stores, names = [], []
    for preset in ("game-so", "game-mo"):
        for seed in (1, 2):
            name = f"{preset}-{seed}"
            config = resolve("blotto", [preset], overrides={"n_gen": 2, "budget": 120,
                                                             "seed": seed})
            store = RunStore.create(tmp_path / name, {"config": config.to_dict()})
            Game(config, store, executor="serial").run()
            stores.append(store)
            names.append(name)
    result = compare(stores, names, top=5)
    assert [v.label for v in result.variants] == ["fitness=so", "fitness=mo"]
    assert [v.runs for v in result.variants] == [tuple(names[:2]), tuple(names[2:])]
    assert len(result.elo["game-so-1"]) == 10  # 5 per side
    (test,) = result.mann_whitney
    assert 0 <= test.p <= 1 and test.p_bonferroni == test.p
    assert [row.run for row in result.table] == names
    assert all(0 < row.coverage.red <= 1 for row in result.table)


def test_compare_refuses_runs_of_different_domain_settings(tmp_path):
    a = make_run(tmp_path, "a", n_gen=2)
    config = resolve("blotto", overrides={"n_gen": 2, "budget": 100, "domain": {"fields": 3}})
    b = RunStore.create(tmp_path / "b", {"config": config.to_dict()})
    Game(config, b, executor="serial").run()
    with pytest.raises(AnalysisError, match="run b is of another domain or domain settings"):
        compare([a, b], ["a", "b"])


def test_commands_print_json_and_fail_in_one_line(tmp_path):
    store = make_run(tmp_path, n_gen=2)
    task = store.tasks(2)[0]
    store.close()
    run = str(tmp_path / "run")
    out = CliRunner().invoke(cli, ["analyze", run, "--json", "--quiet"])
    assert out.exit_code == 0, out.output
    assert json.loads(out.output)["generations"] == {"red": [1], "blue": [2]}
    assert {"coverage", "coverage_cumulative", "qd_score", "qd_score_cumulative"} <= set(
        json.loads(out.output))
    out = CliRunner().invoke(cli, ["analyze", run, "--raw-units", "--quiet"])
    assert out.exit_code == 0 and "cum cov" in out.output, out.output
    for args, message in (
        (["analyze", run, "--generations", "1-7", "--quiet"], "generation 3 is out of range"),
        (["analyze", run, "--generations", "1", "--quiet"], "needs generations of both sides"),
        (["analyze", str(tmp_path / "none")], "no run found at"),
        (["lineage", run, "424242"], "solution 424242 does not exist"),
        (["compare", run], "compare needs at least two runs"),
    ):
        result = CliRunner().invoke(cli, args)
        assert result.exit_code == 2, (args, result.output)
        lines = result.output.strip().splitlines()
        assert len(lines) == 1 and message in lines[0], result.output
    lineage = CliRunner().invoke(cli, ["lineage", run, str(task), "--json"])
    assert lineage.exit_code == 0
    rows = json.loads(lineage.output)
    assert rows[0]["id"] == task and rows[0]["generation"] == 2


def test_a_per_side_descriptor_is_analysed_on_each_sides_own_half(tmp_path):
    # two fields: each side's half of `allocations` is its own 2-D allocation, binned raw
    store = make_run(tmp_path, n_gen=2, components={"descriptor": "features"},
                     domain={"fields": 2}, descriptor={"names": "allocations", "per_side": True})
    genomes = store.genomes(list(range(store.meta("next_id"))))
    # the reference's: each side's plane min-max normalised (raw_units needs bounds, which
    # the features descriptor does not declare: tests/core/test_descriptor_bounds.py)
    with pytest.raises(AnalysisError, match="declares no bounds"):
        analyze(store, raw_units=True)
    result = analyze(store)
    assert result.per_side is True and result.pca is None
    assert result.grid.to_json() == {"bin_size": 0.1, "plane": "min-max"}
    for side in ("red", "blue"):
        points = tournament_points(store, side)
        assert len(points.xy)
        ids = points.red_id if side == "red" else points.blue_id
        raw = np.array([genomes[int(i)] for i in ids], float)
        lo, hi = raw.min(axis=0), raw.max(axis=0)
        expected = (raw - lo) / np.where(hi > lo, hi - lo, 1)
        np.testing.assert_allclose(points.xy, expected, atol=1e-6)
        for g in result.generations.of(side):
            assert 0 < result.coverage.of(side)[g] <= 1
    # higher-dimensional halves: one PCA per side, its own points for each side
    store = make_run(tmp_path, "pca", n_gen=2, components={"descriptor": "features"},
                     descriptor={"names": "allocations", "per_side": True})
    result = analyze(store)
    assert set(result.to_json()["pca"]["explained_by_side"]) == {"red", "blue"}
    assert result.pca.by_side.red == result.pca.ratio != result.pca.by_side.blue
    red, blue = tournament_points(store, "red"), tournament_points(store, "blue")
    assert red.xy.shape == blue.xy.shape and not np.allclose(red.xy, blue.xy)


def test_compare_bins_a_raw_2d_descriptor_per_side(tmp_path):
    # per-side 2-D halves (two fields): no PCA, each side's plane binned with bin_size
    settings = dict(n_gen=2, components={"descriptor": "features"}, domain={"fields": 2},
                    descriptor={"names": "allocations", "per_side": True})
    stores = [make_run(tmp_path, f"s{seed}", seed=seed, **settings) for seed in (1, 2)]
    result = compare(stores, ["s1", "s2"], top=3, bin_size=0.25)
    assert result.pca is None and result.grid == Grid(bin_size=0.25, plane="min-max")
    for row in result.table:
        for _, coverage in row.coverage.items():
            # at most 16 cells of side 0.25 in the unit square
            assert coverage * 16 == pytest.approx(round(coverage * 16))
            assert 0 < coverage <= 1


@contextlib.contextmanager
def _run_with_evaluator(tmp_path, evaluator, n_gen=2):
    """A small blotto run whose config names ``evaluator`` (registered as ``swapped`` while
    the block runs) in place of blotto's."""

    class P:
        @hookimpl
        def register_evaluators(register):
            register("swapped", evaluator,
                     options={"fields": 5, "steps": 10, "noise": 0.2, "work_ms": 0.0})

    plugins.register_plugin(P, "swapped-plugin")
    try:
        store = make_run(tmp_path, n_gen=n_gen)
        config = store.meta("config")
        store.conn.execute("UPDATE meta SET value = ? WHERE key = 'config'", (json.dumps({
            **config, "components": {**config["components"], "evaluator": "swapped"}}),))
        store.conn.commit()
        yield store
    finally:
        plugins.unregister_plugin("swapped-plugin")


def _analysed_with_evaluator(tmp_path, evaluator):
    """The analysis of a small blotto run whose tournament is played again by ``evaluator``."""
    with _run_with_evaluator(tmp_path, evaluator) as store:
        store.conn.execute("DELETE FROM tournament")  # force the analysis to play the duels
        store.conn.commit()
        return analyze(store)


def test_a_domain_measures_the_best_pair_of_each_generation(tmp_path):
    """An evaluator's ``pair_measures`` (OpenSpiel's exploitability, say) are taken at each
    generation on the highest-rated Red and Blue tasks of each side's latest generation."""
    import game_blotto

    class Measuring(game_blotto.Duel):
        pair_measures = ("red_first_field", "blue_first_field")

        def measure_pair(self, red, blue):
            return {"red_first_field": float(red[0]), "blue_first_field": float(blue[0])}

    with _run_with_evaluator(tmp_path, Measuring, n_gen=3) as store:
        result = analyze(store)
        red_gens, blue_gens = result.generations.red, result.generations.blue
        assert red_gens and blue_gens
        expected = {"red_first_field": {}, "blue_first_field": {}}
        for g in sorted({*red_gens, *blue_gens}):
            latest = {side: max((x for x in gens if x <= g), default=None)
                      for side, gens in (("red", red_gens), ("blue", blue_gens))}
            if None in latest.values():
                continue
            for side, gen in latest.items():
                ids = [i for i in store.tasks(gen) if i in result.ratings
                       and store.solution(i).side == side]
                best = max(ids, key=lambda i: result.ratings[i])  # first of equals, in order
                expected[f"{side}_first_field"][g] = store.solution(best).genome[0]
        assert result.pair_measures == expected
        assert len(expected["red_first_field"]) >= 2  # the pair changes with the generations
        text = CliRunner().invoke(cli, ["analyze", str(tmp_path / "run")]).output
        assert "red_first_field of each generation's best pair:" in text
        from game.analysis.report import build_report

        page = build_report(store, tmp_path / "report", videos=0)
        assert "Domain measures" in page.read_text()
        assert (tmp_path / "report" / "pair-measures.csv").read_text().count("\n") == 1 + 2 * len(
            expected["red_first_field"])
