"""The ``hearthbreaker-game-vs-me`` study: its definition against the paper's settings, and each
of its report sections on tiny runs (smoke scale, one match-up)."""

import csv
import json
import math
import types

import numpy as np
import pytest
from click.testing import CliRunner
from game import open_run, plugins
from game.analysis.report.page import Section, Written
from game.schedule import schedule
from game.studies import StudyContext
from game.studies.report import open_runs
from game.studies.runner import load_study, run_config_of, run_study
from game.studies.stats import stars
from game_hearthbreaker.cards import MINION, pool
from game_hearthbreaker.cli import hearthbreaker as hb_cli
from game_hearthbreaker.study import StartingSet, table_measures, vs_starting_section

NAME = "hearthbreaker-game-vs-me"
#: the paper's five pairs of classes, Red's first ("Warrior and Warlock, Rogue and Paladin,
#: Hunter and Druid, Shaman and Mage, and Mage and Priest")
PAIRS = [("warrior", "warlock"), ("rogue", "paladin"), ("hunter", "druid"), ("shaman", "mage"),
         ("mage", "priest")]
MATCHUP = "warrior-warlock"


def test_the_study_is_registered_with_the_papers_arms_and_match_ups(hearthbreaker):
    assert NAME in hearthbreaker.names("studies")
    study = load_study(NAME)
    assert study.plugin == "hearthbreaker"
    assert [a.name for a in study.arms] == ["game", "me"]
    assert [(m.settings["domain.red_class"], m.settings["domain.blue_class"])
            for m in study.matchups] == PAIRS
    assert study.robustness_arm == "game"
    for name in ("smoke", "small", "paper"):
        options = study.scale(name).options
        assert isinstance(options["robustness_seed"], int)
        assert options["top_rebinned"] >= 1
    assert study.scale("paper").options["top_rebinned"] == 50  # the paper's top-50
    assert study.scale("paper").seeds == 3
    assert "one replication" in study.scale("paper").help
    anchors = [getattr(s, "__name__", "") for s in study.sections]
    for own in ("rebinned_tournament", "table2", "archive_heatmaps", "minion_share"):
        assert own in anchors


@pytest.mark.parametrize("scale", ["smoke", "small", "paper"])
def test_me_has_games_cells_and_spends_its_evaluations_per_side(hearthbreaker, scale):
    study = load_study(NAME)
    configs = {}
    for spec in study.runs(scale, seeds=1):
        config = run_config_of(spec, study)
        red, blue = PAIRS[[m.name for m in study.matchups].index(spec.matchup.name)]
        assert (config.domain["red_class"], config.domain["blue_class"]) == (red, blue)
        configs[(spec.matchup.name, spec.arm.name)] = config
    for m in study.matchups:
        game, me = configs[(m.name, "game")], configs[(m.name, "me")]
        assert game.core["sides"] == "alternate"
        assert me.core["sides"] == "each-once" and me.core["init_tasks"] == "starting"
        assert me.core["n_task"] == 1
        assert me.core["n_cell"] == game.core["n_task"] * game.core["n_cell"]
        per_side = game.core["n_gen"] * game.core["budget"] // 2
        evolved = [s for s in schedule(me) if s.evolve]
        assert [(s.generation, s.side) for s in evolved] == [(1, "red"), (3, "blue")]
        assert [s.budget for s in evolved] == [per_side, per_side]
        # the same duels per evaluation in both arms
        assert game.domain["n_duels"] == me.domain["n_duels"]
        if scale == "paper":  # the paper's numbers, literally
            assert (game.core["n_gen"], game.core["budget"], game.core["n_task"],
                    game.core["n_cell"]) == (8, 10000, 50, 20)
            assert per_side == 40000 and me.core["n_cell"] == 1000
            assert game.domain["n_duels"] == 50


# -- the sections on tiny runs ----------------------------------------------------------------

@pytest.fixture(scope="module")
def smoke_root(tmp_path_factory):
    """GAME and ME at smoke scale on Warrior vs Warlock (the other match-ups not run)."""
    root = tmp_path_factory.mktemp("study")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-hearthbreaker")
        plugins.reset()
        try:
            results = run_study(load_study(NAME), "smoke", root, executor="serial",
                                only=lambda spec: spec.matchup.name == MATCHUP)
        finally:
            plugins.reset()
    assert [r.status for r in results] == ["ran", "ran"], [r.error for r in results]
    return root


@pytest.fixture
def context(smoke_root, hearthbreaker, tmp_path):
    """A study context over the smoke runs, writing into a fresh folder."""

    def make(executor="serial"):
        study = load_study(NAME)
        runs = open_runs(study, "smoke", 1, smoke_root)
        folder = tmp_path / f"report-{len(made)}"
        folder.mkdir()
        ctx = StudyContext(study, "smoke", smoke_root, folder, runs, executor, None)
        made.append(ctx)
        return ctx

    made: list[StudyContext] = []
    yield make
    for ctx in made:
        for r in ctx.runs:
            if r.store is not None:
                r.store.close()


def section_of(ctx, name):
    return next(s for s in ctx.study.sections if getattr(s, "__name__", "") == name)


def assert_figure(folder, stem):
    for suffix in (".png", ".svg"):
        path = folder / (stem + suffix)
        assert path.is_file() and path.stat().st_size > 1000, path.name


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def final_elites(store, side):
    gens = [r.generation for r in store.generation_rows() if r.side == side
            and store.elites(r.generation)]
    return store.elites(max(gens))


def test_the_rebinned_tournament(context):
    ctx = context()
    section = section_of(ctx, "rebinned_tournament")(ctx)
    assert isinstance(section, Section) and section.anchor == "rebinned-tournament"
    assert_figure(ctx.folder, "rebinned-elo")
    rows = read_csv(ctx.folder / "rebinned-elo.csv")
    tests = read_csv(ctx.folder / "rebinned-tests.csv")
    assert len(tests) == 2  # one comparison per side
    top = ctx.options["top_rebinned"]
    for side in ("red", "blue"):
        f = ctx.findings[f"rebinned.elo.{MATCHUP}.{side}"]
        assert f["paper"].startswith("Fig. 'Hearthbreaker quality comparison")
        v = f["values"]
        assert set(v) >= {"game", "me", "u", "p", "stars", "p_bonferroni", "stars_bonferroni"}
        for arm in ("game", "me"):
            picks = [r for r in rows if r["side"] == side and r["arm"] == arm]
            assert 1 <= len(picks) <= top and v[arm]["n"] == len(picks)
            # distinct solutions, each at most once
            assert len({r["solution_id"] for r in picks}) == len(picks)
            elo = sorted(float(r["elo"]) for r in picks)
            assert v[arm]["median"] == pytest.approx(float(np.median(elo)))
        # stars on the uncorrected p, as the paper's figure; Bonferroni over 10 comparisons
        assert v["stars"] == stars(v["p"])
        assert v["p_bonferroni"] == pytest.approx(min(1.0, 10 * v["p"]))
    for t in tests:
        assert t["stars (p)"] == stars(float(t["p"]))
        assert t["stars (Bonferroni)"] == stars(float(t["p Bonferroni"]))
    summary = ctx.findings["rebinned.summary"]["values"]
    assert summary["comparisons"] == 2
    assert (summary["game_better_significant"] + summary["not_significant"]
            + summary["me_better_significant"]) == 2
    # a second report reads the cached duels: it plays nothing (an executor that does not
    # exist would fail the moment a duel is played)
    again = context(executor="no-such-executor")
    assert section_of(again, "rebinned_tournament")(again) is not None
    assert again.findings[f"rebinned.elo.{MATCHUP}.red"] == ctx.findings[
        f"rebinned.elo.{MATCHUP}.red"]


def test_the_stars_are_the_uncorrected_ps_and_bonferroni_is_over_ten(context, monkeypatch):
    import game_hearthbreaker.study as hs
    from game.studies.stats import Test

    def significant(groups, pairs=None, n_tests=None):
        # p = 0.004: ** uncorrected, * after Bonferroni over the 10 comparisons (0.04)
        assert n_tests == 10
        (a, b), = pairs
        return [Test(a, b, 5, 5, 1600.0, 1400.0, 25.0, 0.004, min(1.0, 0.004 * n_tests),
                     stars(0.004 * n_tests))]

    monkeypatch.setattr(hs, "mann_whitney", significant)
    ctx = context()
    section = section_of(ctx, "rebinned_tournament")(ctx)
    v = ctx.findings[f"rebinned.elo.{MATCHUP}.red"]["values"]
    assert (v["stars"], v["stars_bonferroni"]) == ("**", "*")
    assert v["p_bonferroni"] == pytest.approx(0.04)
    tests = read_csv(ctx.folder / "rebinned-tests.csv")
    assert [(t["stars (p)"], t["stars (Bonferroni)"]) for t in tests] == [("**", "*")] * 2
    # GAME's median above ME's with p < 0.05 on both sides: GAME better in both comparisons
    summary = ctx.findings["rebinned.summary"]["values"]
    assert summary["game_better_significant"] == 2 and summary["not_significant"] == 0
    assert "GAME significantly better (p &lt; 0.05, uncorrected) in 2 of 2" in section.html


def test_table_2_on_the_smoke_runs(context, smoke_root):
    ctx = context()
    section = section_of(ctx, "table2")(ctx)
    assert section is not None and section.anchor == "table-2"
    assert "(paper 33.8%)" in section.html  # (a)'s GAME coverage, beside ours
    rows = read_csv(ctx.folder / "table2.csv")
    assert {(r["column"], r["side"], r["arm"]) for r in rows} == {
        ("a", "red", "game"), ("a", "red", "me"), ("b", "blue", "game"), ("b", "blue", "me")}
    for r in rows:
        assert int(r["cells"]) == 400
        assert float(r["coverage"]) == pytest.approx(int(r["filled"]) / 400)
    by = {(r["side"], r["arm"]): r for r in rows}
    # ME: its archive's fitness as is (evolved against the starting deck)
    with open_run(smoke_root / "runs" / f"me--{MATCHUP}--seed-0") as me:
        for side in ("red", "blue"):
            best = max(e.fitness for e in final_elites(me, side))
            assert float(by[(side, "me")]["best"]) == pytest.approx(best)
    # GAME: its final elites re-evaluated against the starting deck score what
    # `game hearthbreaker vs-starting` scores them
    game_dir = smoke_root / "runs" / f"game--{MATCHUP}--seed-0"
    for generation, side in ((1, "red"), (2, "blue")):
        out = CliRunner().invoke(hb_cli, ["vs-starting", str(game_dir), "--generation",
                                          str(generation), "--json", "--executor", "serial"])
        assert out.exit_code == 0, out.output
        data = json.loads(out.output)
        assert float(by[(side, "game")]["best"]) == pytest.approx(data["max"])
    f = ctx.findings["table2.a"]["values"]
    assert set(f) >= {"matchup", "side", "game", "me", "paper"}
    assert f["paper"]["game"] == {"coverage": pytest.approx(0.338), "qd_score": 6.3,
                                  "best": 24.6}
    assert f["paper"]["me"] == {"coverage": pytest.approx(0.66), "qd_score": 12.5, "best": 26.1}
    assert set(ctx.findings["table2.summary"]["values"]) >= {
        "columns", "game_lower_coverage", "game_lower_qd_score", "best_gap_game_minus_me"}


def test_table_2s_numbers_on_a_hand_made_case():
    nan = float("nan")
    sets = {
        ("game", "red"): StartingSet("game", "red", 7, np.array([[0.2, 0.3], [0.41, 0.51]]),
                                     np.array([10.0, -2.0])),
        ("game", "blue"): StartingSet("game", "blue", 8, np.array([[0.2, 0.3]]),
                                      np.array([5.0])),
        ("me", "red"): StartingSet("me", "red", 1,
                                   np.array([[0.2, 0.3], [0.21, 0.31], [0.6, 0.7]]),
                                   np.array([1.0, 3.0, 20.0])),
        ("me", "blue"): StartingSet("me", "blue", 3, np.array([[0.6, 0.7]]), np.array([nan])),
    }
    tables, lo, hi = table_measures(sets)
    # the union spans x in [0.2, 0.6] and y in [0.3, 0.7] (span 0.4 each, over all four sets)
    assert lo.tolist() == pytest.approx([0.2, 0.3]) and hi.tolist() == pytest.approx([0.6, 0.7])
    # normalised: (0.2, 0.3) -> (0, 0), cell (0, 0); (0.41, 0.51) -> (0.525, 0.525), cell
    # (10, 10); (0.21, 0.31) -> (0.025, 0.025), cell (0, 0); (0.6, 0.7) -> (1, 1), cell (19, 19)
    g, b, m, e = (tables[k] for k in (("game", "red"), ("game", "blue"), ("me", "red"),
                                      ("me", "blue")))
    # GAME Red: cells (0,0) best 10 and (10,10) best -2: 2/400, (10 - 2) x 0.0025, 10
    assert (g.coverage, g.qd_score, g.best) == pytest.approx((0.005, 0.02, 10.0))
    # GAME Blue: one cell, 5: 1/400, 5 x 0.0025
    assert (b.coverage, b.qd_score, b.best) == pytest.approx((0.0025, 0.0125, 5.0))
    # ME Red: (0,0) best of 1 and 3 = 3, (19,19) 20: 2/400, 23 x 0.0025, 20
    assert (m.coverage, m.qd_score, m.best) == pytest.approx((0.005, 0.0575, 20.0))
    # ME Blue: its only elite is invalid: nothing filled
    assert e.filled == 0 and e.qd_score == 0 and math.isnan(e.best)


def test_the_archive_heat_maps(context):
    ctx = context()
    section = section_of(ctx, "archive_heatmaps")(ctx)
    assert section is not None and section.anchor == "archive-heatmaps"
    assert_figure(ctx.folder, f"archive-heatmaps--{MATCHUP}")
    rows = read_csv(ctx.folder / "archive-heatmaps.csv")
    f = ctx.findings["archive_heatmaps"]["values"][MATCHUP]
    assert set(f) == {"game_red", "game_blue", "me_red", "me_blue"}
    for key, v in f.items():
        arm, side = key.split("_")
        drawn = [r for r in rows if r["arm"] == arm and r["side"] == side]
        assert len(drawn) == v["filled"] >= 1  # one row per coloured cell
        assert max(float(r["best_fitness"]) for r in drawn) == pytest.approx(v["best"])


def test_the_minion_share(context, smoke_root):
    ctx = context()
    section = section_of(ctx, "minion_share")(ctx)
    assert section is not None and section.anchor == "minion-share"
    assert_figure(ctx.folder, "minion-share")
    assert (ctx.folder / "minion-share.csv").is_file()
    assert (ctx.folder / "minion-pool.csv").is_file()
    by_id = pool().by_id
    with open_run(smoke_root / "runs" / f"game--{MATCHUP}--seed-0") as store:
        ids = {e.solution_id for side in ("red", "blue") for e in final_elites(store, side)}
        shares = [sum(by_id[c].kind == MINION for c in g["cards"]) / 30
                  for g in store.genomes(ids).values()]
    v = ctx.findings["minions.evolved"]["values"]["game"]["all"]
    assert v["n"] == len(ids)
    assert (v["min"], v["median"], v["max"]) == pytest.approx(
        (min(shares), float(np.median(shares)), max(shares)))
    assert ctx.findings["minions.evolved"]["values"]["paper"]["game"]["min"] == pytest.approx(
        26 / 30)
    pool_share = ctx.findings["minions.pool"]["values"]["by_class"]
    assert set(pool_share) == {"warrior", "warlock"}
    playable = pool().playable("warrior")
    assert pool_share["warrior"]["pool"] == pytest.approx(
        sum(c.kind == MINION for c in playable) / len(playable))


def test_the_single_run_reports_vs_starting_section(smoke_root, hearthbreaker, tmp_path):
    with open_run(smoke_root / "runs" / f"game--{MATCHUP}--seed-0") as store:
        ctx = types.SimpleNamespace(store=store, written=Written(tmp_path), executor="serial",
                                    workers=None, say=lambda line: None)
        section = vs_starting_section(ctx)
    assert section is not None and section.anchor == "vs-starting"
    assert_figure(tmp_path, "vs-starting")
    assert set(ctx.written.names) == {"vs-starting.png", "vs-starting.svg"}
    # the last generation (2, Blue) against the Red class's starting deck
    assert "generation 2" in section.html and "warrior starting deck" in section.html
    other = types.SimpleNamespace(store=types.SimpleNamespace(
        meta=lambda key: {"plugin": "blotto"}), written=Written(tmp_path), executor="serial",
        workers=None, say=lambda line: None)
    assert vs_starting_section(other) is None
