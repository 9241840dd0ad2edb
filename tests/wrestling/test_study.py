"""The study ``wrestling-variants``: its definition (the paper's arms and settings), the duel's
``speed`` feature that colours its PCA, the helpers of its sections on hand-made cases, and
each of its domain sections on tiny runs of every arm made here (figures as PNG and SVG,
CSV tables, findings)."""

import csv
import json
import os

import numpy as np
import pytest
from game import Matchup, plugins
from game.config import nest_sets, resolve
from game.store import RunStore
from game.studies import StudyContext, StudyRun
from game_wrestling import Duel
from game_wrestling.physics import TIMESTEP, plan_body
from game_wrestling.study import (
    ancestry,
    changed_voxels,
    code_text,
    draw_morphology,
    frames_robustness,
    lineage,
    pca_2d,
    speciation,
    velocity_pca,
    wrestling_variants,
)


def config_of(study, scale, arm):
    spec = next(s for s in study.runs(scale) if s.arm.name == arm)
    return resolve(study.plugin, spec.presets, None, nest_sets(spec.settings), {"seed": spec.seed})


def test_the_study_is_the_papers(game_plugins):
    reg = game_plugins("game-wrestling", "game-clip")
    study = reg.get("studies", "wrestling-variants").factory()
    assert study.name == "wrestling-variants" and study.plugin == "wrestling"
    assert [a.name for a in study.arms] == ["game", "game-cvt", "mtmb-me", "random"]
    assert [a.title for a in study.arms] == ["GAME", "GAME-CVT", "MTMB-ME", "Random"]
    assert study.robustness_arm == ""  # the paper reports none for Wrestling
    # the paper's scale: "N_budget = 20000, N_task = 50, N_gen = 10, and N_cell = 20", CLIP,
    # "3 replications for each of these 4 variants"
    assert study.scale("paper").seeds == 3
    for arm in ("game", "game-cvt", "mtmb-me", "random"):
        c = config_of(study, "paper", arm)
        assert (c.n_gen, c.budget, c.n_task, c.n_cell) == (10, 20000, 50, 20)
        assert c.components["descriptor"] == "clip"
        assert c.descriptor["frames"] == 5
    assert config_of(study, "paper", "game-cvt").archive == "cvt"
    assert config_of(study, "paper", "mtmb-me").sides == "each-once"
    assert config_of(study, "paper", "random").n_init == 2**31 - 1
    game = config_of(study, "paper", "game")
    assert (game.archive, game.sides, game.fitness, game.bootstrap) == ("growing", "alternate",
                                                                        "so", True)
    # at every scale Random never varies (n_init above the archives' capacity) and the other
    # arms do (a scale's n_init must not override the random preset's)
    for scale in ("smoke", "small", "paper"):
        for arm in ("game", "game-cvt", "mtmb-me", "random"):
            c = config_of(study, scale, arm)
            assert (c.n_init > c.n_task * c.n_cell) == (arm == "random"), (scale, arm)
    # small: EfficientNet-Lite0 stands in for CLIP, and the report says so
    assert config_of(study, "small", "game").components["descriptor"] == "efficientnet-lite0"
    assert any("EfficientNet-Lite0" in n and "CLIP" in n for n in study.notes)
    assert study.scale("small").seeds >= 1
    assert tuple(study.scale("paper").options["frames"]) == (1, 2, 3, 4, 5)
    assert study.scale("paper").options["frame_replications"] == 20
    assert study.scale("paper").options["species"] == 5
    names = [getattr(s, "__name__", "") for s in study.sections]
    for name in ("overview", "joint_coverage", "joint_elo", "velocity_pca", "lineage",
                 "speciation", "frames_robustness"):
        assert name in names


def test_speed_is_the_mean_absolute_horizontal_motion(walker, twitcher):
    duel = Duel()
    (o,) = duel.evaluate([Matchup(walker, twitcher, 0)])
    assert set(o.features) == set(duel.features) and duel.features["speed"] == 2
    for k, (body, points) in enumerate(((walker, o.trajectory.red), (twitcher,
                                                                     o.trajectory.blue))):
        plan = plan_body(body, duel.params)
        com = (points.astype(np.float64) * (plan.mass / plan.mass.sum())[None, :, None]).sum(1)
        assert o.features["speed"][k] == pytest.approx(
            np.abs(np.diff(com[:, 0])).mean() / TIMESTEP, rel=1e-4, abs=1e-3)
        # the mean absolute motion is at least the net motion
        assert o.features["speed"][k] >= abs(o.features["velocity"][k]) - 1e-9
    # the walker gallops to the centre, the twitcher stays where it is
    assert o.features["speed"][0] > 3 * o.features["speed"][1]


def test_draw_morphology_uses_the_papers_colours():
    from matplotlib.colors import to_rgba
    from matplotlib.figure import Figure

    grid = np.array([[0, 1, 2, 3, 4], [5, 6, 0, 0, 0]] + [[0] * 5] * 3)
    ax = Figure().subplots()
    draw_morphology(ax, grid, "x")
    image = np.asarray(ax.images[0].get_array())
    assert image[0, 0, 3] == 0  # empty: transparent
    for (r, c), colour in {(0, 1): "black", (0, 2): "gray", (0, 3): "orange",
                           (0, 4): "royalblue", (1, 0): "gold", (1, 1): "skyblue"}.items():
        np.testing.assert_allclose(image[r, c], to_rgba(colour))
    assert code_text(grid) == "01234/56000/00000/00000/00000"


class FakeStore:
    """Solutions with parents: 5 <- 3 <- 1 (random), 4 <- 2."""

    class Row:
        def __init__(self, id, parents, genome):
            self.id, self.parents, self.genome, self.generation = id, parents, genome, id

    def __init__(self):
        self.rows = {1: self.Row(1, (), [[1, 1], [0, 3]]), 3: self.Row(3, (1,), [[1, 2], [0, 3]]),
                     5: self.Row(5, (3,), [[2, 2], [4, 3]]), 2: self.Row(2, (), [[3]]),
                     4: self.Row(4, (2,), [[4]])}

    def solution(self, sid):
        return self.rows.get(sid)


def test_ancestry_runs_back_to_the_random_origin():
    store = FakeStore()
    assert [r.id for r in ancestry(store, 5)] == [1, 3, 5]
    assert [r.id for r in ancestry(store, 1)] == [1]
    chain = ancestry(store, 5)
    assert [changed_voxels(a.genome, b.genome) for a, b in zip(chain[:-1], chain[1:],
                                                               strict=True)] == [1, 2]


def test_pca_2d_of_points_on_a_line():
    x = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0], [3.0, 3.0]])
    pts, ratio = pca_2d(x)
    assert ratio == pytest.approx((1.0, 0.0))
    # distances along the line are kept: consecutive points sqrt(2) apart
    np.testing.assert_allclose(np.abs(np.diff(pts[:, 0])), np.sqrt(2))


# -- the domain's sections on tiny runs of every arm (slow: four runs, about a minute) ---------

@pytest.fixture(scope="module")
def tiny_study(tmp_path_factory):
    """Every arm of the study at its smoke scale, run and analysed (serial), in one folder."""
    import game

    root = tmp_path_factory.mktemp("wrestling-study")
    before = os.environ.get("GAME_LOAD_PLUGINS")
    os.environ["GAME_LOAD_PLUGINS"] = "game-wrestling"
    plugins.reset()
    try:
        study = wrestling_variants()
        for spec in study.runs("smoke"):
            path = root / "runs" / spec.folder
            game.run(study.plugin, presets=spec.presets, settings=spec.settings,
                     seed=spec.seed, out=path, executor="serial").close()
            with RunStore.open(path) as store:
                game.analyze(store, executor="serial")
    finally:
        if before is None:
            os.environ.pop("GAME_LOAD_PLUGINS", None)
        else:
            os.environ["GAME_LOAD_PLUGINS"] = before
        plugins.reset()
    return study, root


@pytest.fixture
def ctx(tiny_study, game_plugins, tmp_path):
    """A report context over the tiny runs, writing into a fresh folder."""
    from game.analysis.pipeline import stored

    game_plugins("game-wrestling")
    study, root = tiny_study
    runs = []
    for spec in study.runs("smoke"):
        path = root / "runs" / spec.folder
        store = RunStore.open(path, mode="read")
        runs.append(StudyRun(spec, path, store, stored(store), "done"))
    folder = tmp_path / "report"
    folder.mkdir()
    yield StudyContext(study, "smoke", root, folder, runs)
    for r in runs:
        r.store.close()


def written(ctx, *stems):
    for stem in stems:
        for suffix in (".png", ".svg"):
            path = ctx.folder / (stem + suffix)
            assert path.exists() and path.stat().st_size > 500, path


def table(ctx, name):
    with open(ctx.folder / (name + ".csv"), newline="") as f:
        return list(csv.DictReader(f))


@pytest.mark.slow
def test_velocity_pca_section(ctx):
    section = velocity_pca(ctx)
    assert section.anchor == "velocity-pca" and "velocity-pca.png" in section.html
    written(ctx, "velocity-pca", "velocity-pca-by-arm")
    rows = table(ctx, "velocity-pca")
    assert {r["arm"] for r in rows} == {"game", "game-cvt", "mtmb-me", "random"}
    assert all(float(r["velocity"]) >= 0 and 0 <= float(r["x"]) <= 1 for r in rows)
    values = ctx.findings["velocity.by_arm"]["values"]["all"]
    assert set(values["by_arm"]) == {"game", "game-cvt", "mtmb-me", "random"}
    assert values["feature"] == ["speed"]
    assert -1 <= values["pc1_velocity_spearman"] <= 1
    # a duel's colour is the mean of its two robots' stored speeds
    for row in rows[::7]:
        run = next(r for r in ctx.runs if r.arm.name == row["arm"])
        (text,) = run.store.conn.execute(
            "SELECT features FROM analysis_duels WHERE tag = 'main' AND red_id = ? AND "
            "blue_id = ?", (int(row["red"]), int(row["blue"]))).fetchone()
        assert float(row["velocity"]) == pytest.approx(np.mean(json.loads(text)["speed"]))
    # every valid duel of every run's tournament is a point
    for r in ctx.runs:
        assert values["by_arm"][r.arm.name]["duels"] == (r.analysis.duels
                                                         - r.analysis.invalid_duels)
        assert len([x for x in rows if x["arm"] == r.arm.name]) == (r.analysis.duels
                                                                    - r.analysis.invalid_duels)
    json.dumps(ctx.findings)


@pytest.mark.slow
def test_lineage_section(ctx):
    section = lineage(ctx)
    assert section.anchor == "lineage"
    written(ctx, "lineage-red", "lineage-blue")
    found = ctx.findings["lineage.best"]["values"]["all"]
    rows = table(ctx, "lineage")
    k = 3  # the wrestling variation's mutations per child (the paper's k = 3)
    for side in ("red", "blue"):
        best = found[side]
        assert best["max_changed_per_step"] <= k
        mine = [r for r in rows if r["side"] == side and r["which"] == "best"]
        assert len(mine) == best["ancestors"] + 1
        assert int(mine[-1]["solution"]) == best["solution"]
        assert int(mine[0]["changed_voxels"]) == 0  # the origin
        # each step's generation is never earlier than its parent's
        gens = [int(r["generation"]) for r in mine]
        assert gens == sorted(gens)
    # the origin of a lineage has no parents: a random body
    run = next(r for r in ctx.runs if r.name == found["red"]["run"])
    origin = int(next(r for r in rows if r["side"] == "red" and r["step"] == "0")["solution"])
    assert run.store.solution(origin).parents == ()


@pytest.mark.slow
def test_speciation_section(ctx):
    section = speciation(ctx)
    assert section.anchor == "speciation"
    written(ctx, "speciation-projection", "speciation-generations", "speciation-modes")
    first = ctx.findings["speciation.first_appearance"]["values"]["all"]
    k = ctx.options["species"]
    game = next(r for r in ctx.runs if r.arm.name == "game")
    for side in ("red", "blue"):
        v = first[side]
        assert v["run"] == game.name and v["k"] <= k and sum(v["sizes"]) == v["elites"]
        gens = [r.generation for r in game.store.generation_rows()
                if r.side == side and r.generation > 0]
        assert v["elites"] == sum(len(game.store.elites(g)) for g in gens)
        assert all(f in gens for f in v["first_generation"])
    rows = table(ctx, "speciation")
    # per side: one row per generation and species; its elites add up to the side's
    for side in ("red", "blue"):
        mine = [r for r in rows if r["side"] == side]
        assert sum(int(r["elites"]) for r in mine) == first[side]["elites"]
        assert sum(int(r["tasks"]) for r in mine) == sum(
            len(game.store.tasks(int(g))) for g in {r["generation"] for r in mine})
    assert "speciation.elo" in ctx.findings
    assert table(ctx, "speciation-species") and table(ctx, "speciation-points")


@pytest.mark.slow
def test_frames_robustness_section(ctx):
    section = frames_robustness(ctx)
    assert section.anchor == "frame-robustness"
    written(ctx, "frame-robustness")
    v = ctx.findings["frames.overlap"]["values"]["all"]
    assert v["own"] == 5 and set(v["overlap"]) == {"1", "2", "3", "4", "5"}
    assert v["replications"] == ctx.options["frame_replications"]
    # the pixels descriptor is deterministic: the replay gives the stored behaviours, and
    # with the run's own K-means seed the run's own selection
    assert v["max_abs_difference"] == 0.0 and v["own_seed_overlap"] == 1.0
    assert len(v["mann_whitney_vs_random"]) == 5
    rows = table(ctx, "frame-robustness")
    assert len(rows) == 6 * ctx.options["frame_replications"]  # 5 frame counts and random
