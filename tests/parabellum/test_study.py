"""The study ``parabellum-variants`` and the domain's atomic-usage sections: the study as data,
the share of elites using an atomic on hand-made trees and duels, both study sections and the
single-run report's section on tiny runs."""

import csv
import json
import re
from types import SimpleNamespace

import attrs
import game
import pytest
from game import plugins
from game.analysis.report.context import ReportContext
from game.studies import Study, StudyContext, StudyRun
from game_parabellum import atomics as A
from game_parabellum import parse
from game_parabellum import study as S

ATTACK_13 = "A(attack weakest archer)"
HEAL_176 = "A(heal random archer)"


def ids(*texts):
    return {A.IDS[(name, tuple(q))] for name, *q in (t.split() for t in texts)}


# -- the study as data ------------------------------------------------------------------------

def test_the_study_is_registered_with_the_papers_seven_arms(parabellum):
    study = parabellum.get("studies", "parabellum-variants").factory()
    assert isinstance(study, Study) and study.name == "parabellum-variants"
    assert study.plugin == "parabellum"
    assert [a.title for a in study.arms] == [
        "GAME-SO", "GAME-MO", "GAME-SO (no bootstrap)", "Diversity-only", "Quality-only",
        "GAME-SO (Positions)", "GAME-SO (Handcrafted)"]
    assert study.arm("positions").settings == {"components.descriptor": "parabellum-positions"}
    assert study.arm("handcrafted").settings == {
        "components.descriptor": "parabellum-handcrafted"}
    assert study.robustness_arm == "game-so"
    assert (study.scales["paper"].seeds, study.scales["small"].seeds) == (3, 1)
    assert study.scales["paper"].presets == ("paper",)
    assert study.scales["small"].settings["components.descriptor"] == "efficientnet-lite0"
    assert any("EfficientNet-Lite0" in n and "CLIP" in n for n in study.notes)
    for scale in ("smoke", "small", "paper"):
        opts = study.scales[scale].options
        assert opts["trend_arm"] == "game-mo" and opts["arms_race_arm"] == "game-so"
        assert "robustness_seed" in opts and opts["top"] >= 1
    names = [getattr(f, "__name__", "") for f in study.sections]
    assert names == ["overview", "measures_size_complexity_novelty", "joint_coverage",
                     "joint_elo", "generation_heatmap", "seed_robustness", "atomic_trends",
                     "arms_race"]
    assert len(study.runs("paper")) == 21 and len(study.runs("small")) == 7


def test_every_run_of_every_scale_resolves_and_paper_is_the_papers(game_plugins):
    from game.studies.runner import run_config_of

    game_plugins("game-parabellum", "game-clip")
    study = S.make_study()
    configs = {(s.arm.name, s.seed): run_config_of(s, study) for s in study.runs("paper")}
    so = configs[("game-so", 0)]
    assert (so.n_gen, so.n_task, so.n_cell, so.budget) == (20, 100, 25, 100000)
    assert so.components["descriptor"] == "clip"
    assert configs[("game-mo", 0)].fitness == "mo"
    assert configs[("no-bootstrap", 2)].bootstrap is False
    assert configs[("diversity-only", 0)].fitness == "diversity"
    assert configs[("quality-only", 0)].archive == "single"
    assert configs[("positions", 1)].components["descriptor"] == "parabellum-positions"
    assert configs[("handcrafted", 0)].components["descriptor"] == "parabellum-handcrafted"
    small = {s.arm.name: run_config_of(s, study) for s in study.runs("small")}
    assert small["game-so"].components["descriptor"] == "efficientnet-lite0"
    assert small["positions"].components["descriptor"] == "parabellum-positions"
    for spec in study.runs("smoke"):
        run_config_of(spec, study)


# -- which atomics an elite uses ---------------------------------------------------------------

def test_two_of_three_trees_attack_the_weakest_archer():
    trees = [parse(f"F(S(C(in_sight enemy archer), {ATTACK_13}), A(stand))"),
             parse(f"S(C(is_type healer), {HEAL_176}, {ATTACK_13})"),
             parse("F(A(attack weakest any), A(go_to t2 50), A(stand))")]
    used = [S.tree_atomics(t) for t in trees]
    assert used[1] == ids("is_type healer", "heal random archer", "attack weakest archer")
    assert S.share(used, [13]) == pytest.approx(2 / 3)
    assert S.share(used, [176]) == pytest.approx(1 / 3)
    # the "weakest" target is any type's: all three trees; a threshold of any slot
    assert S.share(used, S.ATTACK_TARGETS["weakest"]) == 1.0
    assert S.share(used, S.ATTACK_TARGETS["closest"]) == 0.0
    assert S.share(used, S.GO_TO_THRESHOLDS["50"]) == pytest.approx(1 / 3)
    assert A.IDS[("go_to", ("C", "50"))] in S.GO_TO_THRESHOLDS["50"]
    assert S.share([], [13]) != S.share([], [13])  # NaN without elites


def test_an_atomic_ran_when_its_count_in_a_duel_is_positive():
    features = {"atomic_ids_red": [13.0, 150.0, 42.0, -1.0], "atomic_counts_red": [5, 3, 0, 0],
                "atomic_ids_blue": [176.0, -1.0], "atomic_counts_blue": [640.0, 0.0]}
    assert S.ran_atomics(features, "red") == {13, 150}
    assert S.ran_atomics(features, "blue") == {176}
    assert S.ran_atomics({}, "red") == frozenset()


def duel(red, blue, red_ran=(), blue_ran=(), valid=True):
    def side(ran):
        return list(map(float, ran)) + [-1.0], [7.0] * len(ran) + [0.0]

    (ri, rc), (bi, bc) = side(red_ran), side(blue_ran)
    features = ({"atomic_ids_red": ri, "atomic_counts_red": rc, "atomic_ids_blue": bi,
                 "atomic_counts_blue": bc} if valid else {})
    return game.DuelRow(red, blue, 0.5, 0.5, valid, "" if valid else "bad tree", features,
                        None)


def test_an_elite_of_a_block_uses_what_it_ran_in_any_of_its_duels():
    tournaments = {
        1: [duel(10, 0, [13], [176]), duel(11, 0, [150], [176, 150]), duel(10, 1, [150]),
            duel(11, 1, valid=False)],
        2: [duel(12, 1, [13], [13])],  # still being played: left out
    }
    store = SimpleNamespace(
        generation_rows=lambda: [SimpleNamespace(generation=0, phase="done"),
                                 SimpleNamespace(generation=1, phase="done"),
                                 SimpleNamespace(generation=2, phase="tournament")],
        duels=lambda g: tournaments.get(g, []))
    assert S.block_usage(store, "ran") == {1: {"red": {10: {13, 150}, 11: {150}},
                                               "blue": {0: {176, 150}, 1: set()}}}
    with pytest.raises(game.ConfigError, match="usage must be one of ran, tree"):
        S.block_usage(store, "seen")


def test_usage_series_pools_the_sides_of_a_block_and_the_arms_race_counts_one():
    usage = {1: {"red": {10: frozenset({13}), 11: frozenset({150})},
                 "blue": {0: frozenset({176}), 1: frozenset({176, 13})}},
             2: {"red": {10: frozenset({13}), 11: frozenset({13})},
                 "blue": {20: frozenset({150})}}}
    assert S.usage_series(usage, [13]) == {1: 50.0, 2: pytest.approx(200 / 3)}
    assert S.usage_series(usage, [13], ("red",)) == {1: 50.0, 2: 100.0}
    assert S.usage_series(usage, [176], ("blue",)) == {1: 100.0, 2: 0.0}
    assert S.usage_from_json(json.loads(json.dumps(S.usage_json(usage)))) == usage


def test_arms_race_atomics_are_the_papers_and_can_be_named():
    assert S.ARMS_RACE == {"red": 13, "blue": 176}
    assert S.arms_race_atomics(None) == {"red": 13, "blue": 176}
    assert S.arms_race_atomics({"red": "attack  farthest any", "blue": 150}) == {
        "red": A.IDS[("attack", ("farthest", "any"))], "blue": 150}
    with pytest.raises(game.ConfigError, match="no atomic 'attack nobody'"):
        S.arms_race_atomics({"red": "attack nobody"})
    with pytest.raises(game.ConfigError, match="ids go from 0 to 627"):
        S.resolve_atomic(628)


# -- the sections on tiny runs -----------------------------------------------------------------

@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """Smoke-scale runs of GAME-SO (two replications) and GAME-MO (one), analysed."""
    root = tmp_path_factory.mktemp("study")
    study = S.make_study()
    wanted = {("game-so", 0), ("game-so", 1), ("game-mo", 0)}
    runs = []
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-parabellum")
        plugins.reset()
        for spec in study.runs("smoke", seeds=2):
            if (spec.arm.name, spec.replication) not in wanted:
                continue
            path = root / "runs" / spec.folder
            store = game.run("parabellum", presets=spec.presets, settings=spec.settings,
                             seed=spec.seed, out=path, executor="serial")
            analysis = game.analyze(store)
            runs.append(StudyRun(spec, path, store, analysis, "done"))
    plugins.reset()
    yield study, root, runs
    for r in runs:
        r.store.close()


def context(tiny, folder):
    study, root, runs = tiny
    folder.mkdir()
    return StudyContext(study, "smoke", root, folder, runs)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def test_the_trends_section_draws_the_trend_arm_and_every_arm(parabellum, tiny, tmp_path):
    ctx = context(tiny, tmp_path / "report")
    section = S.atomic_trends(ctx)
    assert section is not None and section.anchor == "atomic-trends"
    for name in ("atomic-trends", "atomic-trends-by-arm"):
        for suffix in (".png", ".svg"):
            assert (ctx.folder / (name + suffix)).stat().st_size > 1000
        assert f'src="{name}.png"' in section.html
    rows = read_csv(ctx.folder / "atomic-trends.csv")
    assert {r["arm"] for r in rows} == {"GAME-SO", "GAME-MO"}
    assert {r["line"] for r in rows if r["panel"] == "attack"} == set(A.Q)
    assert {r["line"] for r in rows if r["panel"] == "go_to"} == {"0", "25", "50", "100"}
    # one GAME-MO run: its band is its own series; generations 1..3 (each a tournament)
    mo = [r for r in rows if r["arm"] == "GAME-MO"]
    assert all(r["median"] == r["min"] == r["max"] and r["n"] == "1" for r in mo)
    assert {r["generation"] for r in mo} == {"1", "2", "3"}
    so = [r for r in rows if r["arm"] == "GAME-SO"]
    assert {r["n"] for r in so} == {"2"}
    assert all(float(r["min"]) <= float(r["median"]) <= float(r["max"]) for r in so)
    for key in ("attack", "go_to"):
        f = ctx.findings[f"atomic_usage.global_trends.{key}"]
        assert "Parabellum global trends" in f["paper"] and f["section"] == "atomic-trends"
        assert f["values"]["arm"] == "GAME-MO" and f["values"]["last_generation"] == 3
    assert "all_favour_farthest_or_random" in ctx.findings[
        "atomic_usage.global_trends.attack"]["values"]
    assert "all_favour_50" in ctx.findings["atomic_usage.global_trends.go_to"]["values"]


def test_the_trend_numbers_are_the_share_of_each_blocks_elites(parabellum, tiny, tmp_path):
    # with usage=tree, a percentage is the share of the block's distinct tasks (both sides)
    # whose stored tree text names the atomic: counted here from the text alone
    study, root, runs = tiny
    smoke = study.scales["smoke"]
    study = attrs.evolve(study, scales={**study.scales, "smoke": attrs.evolve(
        smoke, options={**smoke.options, "usage": "tree"})})
    (tmp_path / "report").mkdir()
    ctx = StudyContext(study, "smoke", root, tmp_path / "report", runs)
    S.atomic_trends(ctx)
    rows = read_csv(ctx.folder / "atomic-trends-runs.csv")
    got = {(r["run"], int(r["generation"]), r["panel"], r["line"]): float(r["percent"])
           for r in rows}
    nonzero = 0
    for run in runs:
        for g in (1, 2, 3):
            duels = run.store.duels(g)
            ids = {d.red_id for d in duels} | {d.blue_id for d in duels}
            texts = list(run.store.genomes(ids).values())
            for q in A.Q:
                want = 100 * sum(f"A(attack {q} " in t for t in texts) / len(texts)
                assert got[(run.name, g, "attack", q)] == pytest.approx(want)
                nonzero += want > 0
            for d in ("0", "25", "50", "100"):
                want = 100 * sum(re.search(rf"A\(go_to t\d {d}\)", t) is not None
                                 for t in texts) / len(texts)
                assert got[(run.name, g, "go_to", d)] == pytest.approx(want)
    assert nonzero >= 5  # random trees do attack: the check is not all zeros
    assert ctx.findings["atomic_usage.global_trends.attack"]["values"]["usage"] == "tree"


def test_the_arms_race_section_has_a_panel_per_replication(parabellum, tiny, tmp_path):
    ctx = context(tiny, tmp_path / "report")
    section = S.arms_race(ctx)
    assert section is not None and section.anchor == "arms-race"
    for suffix in (".png", ".svg"):
        assert (ctx.folder / ("arms-race" + suffix)).stat().st_size > 1000
    rows = read_csv(ctx.folder / "arms-race.csv")
    assert {r["replication"] for r in rows} == {"1", "2"}  # GAME-SO's two
    assert {(r["side"], r["atomic"], r["atomic_text"]) for r in rows} == {
        ("red", "13", "attack weakest archer"), ("blue", "176", "heal random archer")}
    f = ctx.findings["arms_race"]
    assert "Arms race example" in f["paper"] and f["values"]["arm"] == "GAME-SO"
    assert [r["replication"] for r in f["values"]["replications"]] == [1, 2]


def test_what_an_elite_ran_is_in_its_tree(parabellum, tiny):
    # an elite executes only its tree's actions, or stand when none is valid
    _, _, runs = tiny
    checked = 0
    for run in runs:
        ran, tree = S.block_usage(run.store, "ran"), S.block_usage(run.store, "tree")
        assert ran.keys() == tree.keys() == {1, 2, 3}
        for g in ran:
            for side in ("red", "blue"):
                assert ran[g][side].keys() == tree[g][side].keys()
                for sid, used in ran[g][side].items():
                    assert used and used <= tree[g][side][sid] | {A.STAND}
                    checked += 1
    assert checked >= 18


def test_a_section_needs_finished_runs_of_its_arm(parabellum, tiny, tmp_path):
    study, root, runs = tiny
    folder = tmp_path / "report"
    folder.mkdir()
    ctx = StudyContext(study, "smoke", root, folder, [r for r in runs if r.arm.name != "game-so"])
    assert S.arms_race(ctx) is None
    section = S.atomic_trends(ctx)  # GAME-MO only: the trend arm is there
    assert section is not None and "atomic_usage.global_trends.attack" in ctx.findings
    empty = StudyContext(study, "smoke", root, folder, [])
    assert S.atomic_trends(empty) is None and S.arms_race(empty) is None


def test_the_report_section_shows_a_parabellum_run_only(parabellum, tiny, tmp_path):
    _, _, runs = tiny
    page = tmp_path / "report" / "index.html"
    page.parent.mkdir()
    ctx = ReportContext.build(runs[0].store, page)
    section = S.atomic_usage_report(ctx)
    assert section is not None and section.anchor == "atomic-usage"
    for name in ("atomic-usage.png", "atomic-usage.svg", "atomic-usage.csv"):
        assert (page.parent / name).stat().st_size > 100 and name in ctx.written.names
    rows = read_csv(page.parent / "atomic-usage.csv")
    assert {r["figure"] for r in rows} == {"trends", "arms race"}
    assert all(0 <= float(r["percent"]) <= 100 for r in rows)
    other = SimpleNamespace(store=SimpleNamespace(meta=lambda key: {"plugin": "blotto"}),
                            written=None, say=print)
    assert S.atomic_usage_report(other) is None


def test_the_report_section_is_registered(parabellum):
    section = parabellum.get("report_sections", "atomic-usage").factory
    other = SimpleNamespace(store=SimpleNamespace(meta=lambda key: {"plugin": "wrestling"}),
                            written=None, say=print)
    assert section(other) is None
