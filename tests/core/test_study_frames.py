"""The frame-count robustness measure (game.studies.frames): the selection overlap on
hand-made selections, the random baseline's order of magnitude, and the whole measure on a
tiny Blotto run described by the pixels descriptor (frames, no model)."""

import math

import numpy as np
import pytest
from game import AnalysisError, Elites
from game.store import RunStore
from game.studies import (
    Arm,
    Scale,
    Study,
    StudyContext,
    StudyRun,
    frame_robustness,
    overlap,
    quartiles,
    selection_overlaps,
)
from game.studies import frames as frames_module
from game.studies.frames import random_behaviours


def test_overlap_on_hand_made_selections():
    assert overlap([1, 2, 3, 4], [3, 4, 5, 6]) == 0.5  # 2 of 4 shared
    assert overlap([7, 8, 9], [7, 8, 9]) == 1.0
    assert overlap([1, 2], [3, 4]) == 0.0
    assert overlap([3, 3, 3, 1], [3, 5, 6, 7]) == 0.25  # a repeated id counts once
    assert math.isnan(overlap([1], []))


def elites(behaviour, fitness):
    n = len(fitness)
    return Elites(task=np.zeros(n, np.int64), cell=np.arange(n, dtype=np.int64),
                  solution_id=np.arange(n, dtype=np.int64),
                  fitness=np.asarray(fitness, dtype=np.float64), size=np.ones(n),
                  behaviour=np.asarray(behaviour, dtype=np.float32))


def test_the_selection_is_the_fittest_of_each_obvious_cluster():
    # three tight clusters far apart: K-means finds them whatever its seed
    behaviour = [[0, 0], [0, 0.01], [0.01, 0], [10, 0], [10, 0.01], [10.01, 0], [0, 10],
                 [0.01, 10]]
    fitness = [0.1, 0.5, 0.3, 0.9, 0.2, 0.4, 0.6, 0.7]
    e = elites(np.zeros((8, 2)), fitness)  # the behaviours given replace these
    # by hand: the fittest of each cluster are 1, 3 and 7
    assert selection_overlaps(e, np.array(behaviour), [1, 3, 7], 3, "euclidean", "so",
                              range(5)) == [1.0] * 5
    assert selection_overlaps(e, np.array(behaviour), [1, 3, 6], 3, "euclidean", "so",
                              [0]) == [pytest.approx(2 / 3)]
    with pytest.raises(ValueError, match="behaviours for"):
        selection_overlaps(e, np.zeros((3, 2)), [1], 3, "euclidean", "so", [0])


@pytest.mark.parametrize("metric", ["cosine", "euclidean"])
def test_random_behaviours_overlap_about_n_task_over_n(metric):
    """A random reference of 20 of 200 elites: by symmetry every elite is in it with
    probability 20/200, whatever the selection, so the expected overlap is 0.1."""
    rng = np.random.default_rng(3)
    n, n_task = 200, 20
    e = elites(np.zeros((n, 8)), rng.random(n))
    reference = rng.choice(n, size=n_task, replace=False)
    values = [selection_overlaps(e, random_behaviours(rng, n, 8, metric), reference, n_task,
                                 metric, "so", [s])[0] for s in range(20)]
    assert 0.03 < np.mean(values) < 0.2


def test_quartiles_by_hand():
    q = quartiles([5, 1, 4, 2, 3])
    assert (q["median"], q["q1"], q["q3"], q["n"]) == (3.0, 2.0, 4.0, 5)
    assert quartiles([np.nan])["n"] == 0


SETTINGS = {"n_gen": 2, "n_task": 6, "n_cell": 5, "budget": 90, "n_init": 10,
            "components.descriptor": "pixels", "descriptor.frames": 5,
            "descriptor.resolution": 4, "domain.frame_size": 40}


@pytest.fixture
def blotto_run(tmp_path, game_plugins):
    """A finished GAME run of Blotto with the pixels descriptor on 5 of its 10 steps, and a
    study context around it."""
    import game

    game_plugins("game-blotto")
    scales = {s: Scale(settings=SETTINGS) for s in ("smoke", "small", "paper")}
    study = Study("frames-test", "blotto", (Arm("game", "GAME"),), scales)
    spec = study.runs("smoke")[0]
    path = tmp_path / "runs" / spec.folder
    game.run("blotto", settings=spec.settings, seed=spec.seed, out=path,
             executor="serial").close()
    store = RunStore.open(path, mode="read")
    run = StudyRun(spec, path, store, None, "done")
    folder = tmp_path / "report"
    folder.mkdir()
    yield StudyContext(study, "smoke", tmp_path, folder, [run]), run
    store.close()


def test_the_measure_reproduces_the_runs_own_selection(blotto_run, monkeypatch):
    ctx, run = blotto_run
    fr = frame_robustness(ctx, run, frames=(1, 2, 3, 5), replications=6, seed=100)
    elites_ = run.store.elites(2)
    assert (fr.generation, fr.side, fr.own, fr.frames) == (2, "blue", 5, (1, 2, 3, 5))
    assert fr.n_elites == len(elites_) and fr.n_task == 6
    assert fr.seeds == tuple(range(100, 106))
    # pixels are deterministic: 5 frames picked out of the 8 rendered (the timesteps of 1,
    # 2, 3 and 5 frames of a 10-step duel) are exactly the stored behaviours, and with the
    # run's own K-means seed the selection is the run's
    assert fr.max_abs_difference == 0.0
    assert fr.own_seed_overlap == 1.0
    for n in fr.frames:
        assert len(fr.overlaps[n]) == 6
        assert all(round(6 * v) == pytest.approx(6 * v) for v in fr.overlaps[n])  # k of 6
    assert len(fr.random) == 6
    # the second call reads the cache: nothing is replayed
    monkeypatch.setattr(frames_module, "_compute",
                        lambda *a, **k: pytest.fail("replayed despite the cache"))
    assert frame_robustness(ctx, run, frames=(1, 2, 3, 5), replications=6, seed=100) == fr
    assert list((ctx.root / "cache").glob("frame-robustness--*.json"))


def test_refusals_are_one_line(blotto_run):
    ctx, run = blotto_run
    with pytest.raises(AnalysisError, match="at most 10 frames"):
        frame_robustness(ctx, run, frames=(1, 11))
    with pytest.raises(AnalysisError, match="at least 1"):
        frame_robustness(ctx, run, frames=(0, 2))
    with pytest.raises(AnalysisError, match="no elites"):
        frame_robustness(ctx, run, generation=0)


def test_a_descriptor_without_frames_is_refused(tmp_path, game_plugins):
    import game

    game_plugins("game-blotto")
    scales = {s: Scale() for s in ("smoke", "small", "paper")}
    study = Study("frames-test", "blotto", (Arm("game"),), scales)
    spec = study.runs("smoke")[0]
    settings = {"n_gen": 1, "n_task": 2, "n_cell": 2, "budget": 8, "n_init": 2}
    game.run("blotto", settings=settings, out=tmp_path / "r", executor="serial").close()
    with RunStore.open(tmp_path / "r", mode="read") as store:
        ctx = StudyContext(study, "smoke", tmp_path, tmp_path,
                           [StudyRun(spec, tmp_path / "r", store, None, "done")])
        with pytest.raises(AnalysisError, match="'features' has no frames option"):
            frame_robustness(ctx, ctx.runs[0])
