"""Studies: the data model, `game study run` (resumable, failures isolated) and `game study
report` (page, PNG+SVG figures, CSV tables, findings.json), on the tutorial domain's
``blotto-variants`` study at smoke scale (seconds)."""

import json
import math
from pathlib import Path

import pytest
from click.testing import CliRunner
from game.cli import cli
from game.errors import ConfigError
from game.search import GenerationSearch
from game.studies import Arm, Scale, Study, StudyMatchup
from game.studies.report import FINDINGS_SCHEMA
from game.studies.runner import run_study
from game.studies.stats import band, mann_whitney, stars
from game.testing import run_content

SCALES = {"smoke": Scale(seeds=2, settings={"n_gen": 2}), "small": Scale(), "paper": Scale()}


def invoke(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


# -- the data ----------------------------------------------------------------------------------

def test_an_arm_that_sets_its_variants_key_again_keeps_it():
    study = Study("toy", "blotto", arms=(Arm("r", presets=("random",),
                                              settings={"n_init": 2**31 - 1}),),
                  scales={**SCALES, "small": Scale(settings={"n_init": 10})})
    (spec,) = study.runs("small")
    assert spec.settings["n_init"] == 2**31 - 1


def test_settings_are_layered_scale_then_arm_then_arm_at_scale_then_matchup():
    study = Study(
        "toy", "blotto",
        arms=(Arm("a", presets=("mtmb-me",), settings={"n_gen": 3, "budget": 10},
                  scales={"smoke": {"budget": 20}}),),
        matchups=(StudyMatchup("m", settings={"budget": 30, "domain.fields": 3}),
                  StudyMatchup("n")),
        scales={**SCALES, "smoke": Scale(seeds=2, presets=("quick",), seed0=5,
                                         settings={"n_gen": 2, "n_task": 4, "budget": 5})})
    runs = study.runs("smoke")
    assert [r.folder for r in runs] == ["a--m--seed-5", "a--m--seed-6", "a--n--seed-5",
                                        "a--n--seed-6"]
    assert runs[0].presets == ("quick", "mtmb-me")  # the scale's presets, then the arm's
    # n_gen: the arm's over the scale's; budget: the match-up's over the arm's at this scale
    assert runs[0].settings == {"n_gen": 3, "n_task": 4, "budget": 30, "domain.fields": 3}
    assert runs[2].settings == {"n_gen": 3, "n_task": 4, "budget": 20}
    assert [r.seed for r in study.runs("smoke", seeds=3)][:3] == [5, 6, 7]


@pytest.mark.parametrize("change, message", [
    ({"name": "Bad Name"}, "a study name is lower-case"),
    ({"arms": ()}, "has no arms"),
    ({"arms": (Arm("a"), Arm("a"))}, "two arms share a name"),
    ({"arms": (Arm("a--b"),)}, "bad arm name 'a--b'"),
    ({"scales": {"smoke": Scale(), "small": Scale()}}, "has no scale 'paper'"),
    ({"scales": {**SCALES, "huge": Scale()}}, "unknown scale 'huge'"),
    ({"robustness_arm": "b"}, "robustness_arm 'b' is not one of its arms"),
    # a scale's n_init would turn the random preset's arm into GAME
    ({"arms": (Arm("r", presets=("random",)),),
      "scales": {**SCALES, "small": Scale(settings={"n_init": 10})}},
     "scale 'small' sets n_init, which arm 'r''s variant preset 'random' defines"),
])
def test_a_malformed_study_is_one_line(change, message):
    given = {"name": "toy", "plugin": "blotto", "arms": (Arm("a"),), "scales": SCALES, **change}
    with pytest.raises(ConfigError, match=message) as err:
        Study(**given)
    assert "\n" not in str(err.value)


# -- statistics --------------------------------------------------------------------------------

def test_band_is_median_min_max_over_the_replications_that_have_the_generation():
    b = band([{1: 1.0, 2: 4.0}, {1: 3.0, 2: 2.0}, {1: 2.0}])
    assert b.generations == (1, 2)
    assert (b.median, b.low, b.high, b.n) == ((2.0, 3.0), (1.0, 2.0), (3.0, 4.0), (3, 2))


def test_stars_follow_the_papers_caption():
    assert [stars(p) for p in (0.0009, 0.001, 0.0099, 0.01, 0.049, 0.05, None)] == [
        "***", "**", "**", "*", "*", "ns", "n/a"]


def test_mann_whitney_is_two_sided_and_bonferroni_corrected():
    # fully separated groups of 3: U = 0; the exact two-sided p is 2 / C(6, 3) = 0.1
    (t,) = mann_whitney({"a": [1, 2, 3], "b": [4, 5, 6]}, n_tests=3)
    assert (t.u, t.median_a, t.median_b) == (0.0, 2.0, 5.0)
    assert math.isclose(t.p, 0.1) and math.isclose(t.p_corrected, 0.3) and t.stars == "ns"
    tests = mann_whitney({"a": [1, 2, 3], "b": [4, 5, 6], "c": [7, 8, 9]})
    assert [(x.a, x.b) for x in tests] == [("a", "b"), ("a", "c"), ("b", "c")]
    assert all(math.isclose(x.p_corrected, 0.3) for x in tests)  # 3 pairs tested


# -- run and report ----------------------------------------------------------------------------

def figures_of(folder: Path) -> list[str]:
    return sorted(p.stem for p in folder.glob("*.png"))


@pytest.fixture(scope="module")
def smoke(tmp_path_factory):
    """blotto-variants at smoke scale, one run killed inside its search and the study rerun
    (which resumes it), then reported."""
    from game import plugins

    root = tmp_path_factory.mktemp("study") / "blotto"
    original = GenerationSearch._checkpoint
    state = {"killed": False}

    def checkpoint_then_die(self):
        original(self)
        # the fourth run (mtmb-me, 3 battlefields, seed 1) dies in its Blue search
        if (not state["killed"] and "mtmb-me--fields-3--seed-1" in str(self.ctx.store.path)
                and self.generation == 3 and self.counters["evaluations"] >= 20):
            state["killed"] = True
            raise KeyboardInterrupt

    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-blotto")
        plugins.reset()
        mp.setattr(GenerationSearch, "_checkpoint", checkpoint_then_die)
        first = invoke("study", "run", "blotto-variants", "--scale", "smoke", "--out", root,
                       "--executor", "serial", "--quiet")
        mp.undo()
        plugins.reset()
        mp.setenv("GAME_LOAD_PLUGINS", "game-blotto")
        again = invoke("study", "run", "blotto-variants", "--scale", "smoke", "--out", root,
                       "--executor", "serial", "--quiet")
        report = invoke("study", "report", root, "--executor", "serial", "--quiet")
        plugins.reset()
    return {"root": root, "first": first, "again": again, "report": report,
            "killed": state["killed"]}


def test_a_killed_study_continues_where_it_stopped(smoke, tmp_path):
    assert smoke["killed"]
    assert smoke["first"].exit_code == 130
    assert "continue with: game study run blotto-variants --scale smoke" in smoke["first"].output
    out = smoke["again"].output
    assert smoke["again"].exit_code == 0, out
    assert "[1/16] game--fields-3--seed-0: done\n" in out  # finished before: skipped
    assert "[4/16] mtmb-me--fields-3--seed-1: continuing" in out
    assert "16 of 16 runs finished and analysed" in out
    # the resumed run holds exactly what an uninterrupted run of the same settings holds
    fresh = tmp_path / "fresh"
    assert invoke("study", "run", "blotto-variants", "--scale", "smoke", "--out", fresh,
                  "--executor", "serial", "--quiet").exit_code == 0
    name = "runs/mtmb-me--fields-3--seed-1"
    assert run_content(smoke["root"] / name) == run_content(fresh / name)


def test_the_report_writes_every_figure_as_png_and_svg_and_findings(smoke):
    assert smoke["report"].exit_code == 0, smoke["report"].output
    folder = smoke["root"] / "report"
    page = (folder / "index.html").read_text()
    stems = figures_of(folder)
    assert {"joint-elo--fields-3", "joint-elo--fields-5", "joint-coverage--fields-3",
            "pca-panels--fields-5", "measures-elo-novelty--fields-3",
            "generations--fields-3"} <= set(stems)
    for stem in stems:
        for suffix in (".png", ".svg"):
            assert (folder / f"{stem}{suffix}").stat().st_size > 1000, stem
        assert f'src="{stem}.png"' in page and f'href="{stem}.svg"' in page
    for name in ("runs", "arms", "joint-elo", "joint-elo-tests", "joint-coverage", "generations",
                 "measures-elo-novelty", "seed-robustness"):
        lines = (folder / f"{name}.csv").read_text().splitlines()
        assert len(lines) >= 2, name
    assert "This section failed" not in page
    findings = json.loads((folder / "findings.json").read_text())
    assert set(findings) == set(FINDINGS_SCHEMA["top"])
    assert findings["study"] == "blotto-variants" and findings["scale"] == "smoke"
    assert findings["errors"] == {}
    assert len(findings["runs"]) == 16
    for run in findings["runs"]:
        assert set(run) == set(FINDINGS_SCHEMA["run"]) and run["status"] == "done"
    assert {"runs", "measures.elo", "measures.novelty", "coverage.final", "elo.top",
            "generations", "seed_robustness"} <= set(findings["findings"])
    for f in findings["findings"].values():
        assert set(f) == set(FINDINGS_SCHEMA["finding"]) and f["paper"]
    gens = findings["findings"]["generations"]["values"]["fields-3"]
    # the arms of more than one generation a side; MTMB-ME's one against one is left out
    assert set(gens) == {"game", "random", "pixels"}
    assert (gens["game"]["red"], gens["game"]["blue"]) == ([1, 3], [2])


def test_an_arm_of_another_descriptor_is_measured_on_the_first_arms_plane(smoke):
    folder = smoke["root"] / "report"
    page = (folder / "index.html").read_text()
    assert "GAME (pixels): the tournament described again with <code>features</code>" in page
    assert "own plane" not in page
    findings = json.loads((folder / "findings.json").read_text())
    cover = findings["findings"]["coverage.final"]["values"]["fields-3"]["coverage_cumulative"]
    assert set(cover) == {"game", "mtmb-me", "random", "pixels"}
    # the measure tournament holds every duel of the analysed one, described with features
    import sqlite3

    conn = sqlite3.connect(smoke["root"] / "runs/pixels--fields-3--seed-0/run.sqlite")
    counts = dict(conn.execute("SELECT tag, COUNT(*) FROM analysis_duels GROUP BY tag"))
    lengths = dict(conn.execute("SELECT tag, LENGTH(behaviour) FROM analysis_duels"
                                " WHERE valid = 1 GROUP BY tag"))
    # the same duels (same genomes and duel seed): the same fitness, only described otherwise
    fitness = {tag: sorted(conn.execute(
        "SELECT red_id, blue_id, fitness_red, fitness_blue, valid FROM analysis_duels"
        " WHERE tag = ?", (tag,))) for tag in ("main", "measure")}
    assert fitness["main"] == fitness["measure"]
    (red,) = conn.execute("SELECT COUNT(DISTINCT solution_id) FROM tasks WHERE generation IN "
                          "(1, 3)").fetchone()
    (blue,) = conn.execute("SELECT COUNT(DISTINCT solution_id) FROM tasks WHERE generation = 2"
                           ).fetchone()
    assert counts["measure"] == counts["main"] == red * blue
    conn.close()
    # float32 behaviours: pixels 5 frames x 16 x 16 x RGB; features 3 margins + 2 x 3 troops
    assert lengths["main"] == 4 * 5 * 16 * 16 * 3 and lengths["measure"] == 4 * (3 + 6)


def test_the_joint_tournament_tests_every_pair_of_arms_per_matchup(smoke):
    findings = json.loads((smoke["root"] / "report" / "findings.json").read_text())
    elo = findings["findings"]["elo.top"]["values"]
    assert set(elo) == {"fields-3", "fields-5"}
    for m in elo.values():
        # 4 arms x 2 seeds x top 3 of each side: 6 picks a side and arm, 24 x 24 duels
        assert m["duels"] == 24 * 24
        assert {a: v["n"] for a, v in m["elo"].items()} == {"game": 12, "mtmb-me": 12,
                                                            "random": 12, "pixels": 12}
        assert [(t["a"], t["b"]) for t in m["mann_whitney"]] == [
            ("game", "mtmb-me"), ("game", "random"), ("game", "pixels"),
            ("mtmb-me", "random"), ("mtmb-me", "pixels"), ("random", "pixels")]
        for t in m["mann_whitney"]:
            assert t["p_corrected"] == pytest.approx(min(1.0, 6 * t["p"]))
    robust = findings["findings"]["seed_robustness"]["values"]
    assert set(robust) == {"fields-3", "fields-5"} and robust["fields-3"]["seed"] == 7
    # each side's rho: computed by the section from the stored tournaments, and by the
    # analysis when it replayed them (two ways to one number)
    from game import open_run
    from game.analysis.pipeline import stored

    with open_run(smoke["root"] / "runs/game--fields-3--seed-0") as store:
        s = stored(store).seed_robustness
    for side in ("red", "blue"):
        assert robust["fields-3"][f"elo_spearman_{side}"] == pytest.approx(
            s.side_spearman.of(side))
        assert robust["fields-3"][f"elo_spearman_p_{side}"] == pytest.approx(
            s.side_spearman_p.of(side))


def test_a_second_report_reuses_the_joint_tournaments(smoke, monkeypatch):
    import game.studies.play as play

    def no_duels(*args, **kwargs):
        raise AssertionError("the cached tournament was played again")

    monkeypatch.setattr(play, "executor_for", no_duels)
    result = invoke("study", "report", smoke["root"], "--executor", "serial", "--quiet")
    assert result.exit_code == 0, result.output
    assert "This section failed" not in (smoke["root"] / "report" / "index.html").read_text()


def test_a_failing_run_is_one_line_and_the_others_go_on(tmp_path, monkeypatch):
    from game import studies
    from game.studies.runner import load_study

    study = load_study("blotto-variants")
    original = GenerationSearch.run

    def broken(self, *args, **kwargs):
        if "random--fields-3--seed-0" in str(self.ctx.store.path):
            raise RuntimeError("a plugin's bug\nwith a second line")
        return original(self, *args, **kwargs)

    monkeypatch.setattr(GenerationSearch, "run", broken)
    lines = []
    results = run_study(study, "smoke", tmp_path / "s", executor="serial", say=lines.append,
                        only=lambda spec: spec.matchup.name == "fields-3")
    assert [r.status for r in results] == ["ran"] * 4 + ["failed"] + ["ran"] * 3
    assert ("[5/16] random--fields-3--seed-0: failed: RuntimeError: a plugin's bug with a "
            "second line") in lines
    assert studies  # the package is importable as plugins import it


def test_a_directory_of_another_scale_or_a_bad_setting_is_refused_before_writing(tmp_path):
    root = tmp_path / "s"
    (root).mkdir()
    (root / "study.json").write_text('{"study": "blotto-variants", "scale": "small", '
                                     '"seeds": 3}')
    result = invoke("study", "run", "blotto-variants", "--scale", "smoke", "--out", root)
    assert result.exit_code == 2
    assert result.output.strip().splitlines() == [
        f"Error: {root} holds study 'blotto-variants' at scale 'small', not 'blotto-variants' "
        "at 'smoke'; use another --out"]
    assert not (root / "runs").exists()
    unknown = invoke("study", "run", "no-such-study", "--out", tmp_path / "x")
    assert unknown.exit_code == 2 and "unknown study 'no-such-study'" in unknown.output
    assert not (tmp_path / "x").exists()
    missing = invoke("study", "report", tmp_path / "empty")
    assert missing.exit_code == 2 and "holds no study" in missing.output


def test_study_list_shows_arms_and_work_per_scale():
    result = invoke("study", "list", "--json")
    assert result.exit_code == 0, result.output
    (item,) = [s for s in json.loads(result.output) if s["name"] == "blotto-variants"]
    assert [a["label"] for a in item["arms"]] == ["GAME", "MTMB-ME", "Random", "GAME (pixels)"]
    smoke = item["scales"]["smoke"]
    # 16 runs; GAME: 3 generations x 60; MTMB-ME: 2 sides x (3 x 60 // 2); the others as GAME
    assert smoke["runs"] == 16 and smoke["evaluations"] == 2 * 2 * (4 * 180)
    # analysis: GAME, Random, pixels: 2 Red generations x 4 tasks against 1 Blue x 4;
    # MTMB-ME: its one Red generation's 4 tasks against its one Blue generation's 4
    assert smoke["analysis_duels"] == 2 * 2 * (3 * 8 * 4 + 4 * 4)


def test_a_stored_run_of_other_settings_is_refused_but_a_newer_option_is_not_a_change(tmp_path):
    """A run stored before a plugin added an option (its stored config lacks the key, the
    default applies) continues; a run whose stored settings differ is refused in one line."""
    import sqlite3

    from game.studies.runner import load_study

    study = load_study("blotto-variants")
    root = tmp_path / "s"

    def first(spec):
        return spec.folder == "game--fields-3--seed-0"

    assert [r.status for r in run_study(study, "smoke", root, executor="serial",
                                        say=lambda _: None, only=first)] == ["ran"]
    path = root / "runs" / "game--fields-3--seed-0" / "run.sqlite"

    def edit(change):
        with sqlite3.connect(path) as conn:
            config = json.loads(conn.execute("SELECT value FROM meta WHERE key = 'config'"
                                             ).fetchone()[0])
            change(config["domain"])
            conn.execute("UPDATE meta SET value = ? WHERE key = 'config'", (json.dumps(config),))

    edit(lambda domain: domain.pop("work_ms"))  # stored before the option existed
    lines = []
    assert [r.status for r in run_study(study, "smoke", root, executor="serial",
                                        say=lines.append, only=first)] == ["done"]
    edit(lambda domain: domain.update(noise=0.5))  # the study's noise is 0.2
    lines = []
    assert [r.status for r in run_study(study, "smoke", root, executor="serial",
                                        say=lines.append, only=first)] == ["failed"]
    assert any("holds a run of other settings than this study's" in line for line in lines)
