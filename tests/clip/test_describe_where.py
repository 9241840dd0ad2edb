"""The tiny CLIP on the evaluation workers (core key ``describe_where``): each worker loads its
own copy from the checkpoint and returns behaviours, not frames; the run store is the one the
main process makes."""

import pickle

import numpy as np
import pytest
from game.coevolution import Game
from game.config import build, resolve
from game.evaluation import make_executor
from game.model import Matchup
from game.store import RunStore
from game.testing import run_content as content

SETTINGS = {"n_gen": 2, "n_task": 3, "n_cell": 3, "budget": 24, "n_init": 6, "batch_size": 8,
            "seed": 2, "describe_chunk": 3, "components": {"descriptor": "clip"},
            "domain": {"frame_size": 32, "steps": 60}}


@pytest.mark.slow
def test_a_clip_run_is_the_same_with_the_model_on_the_workers(tmp_path, game_plugins,
                                                             tiny_clip, monkeypatch):
    monkeypatch.delenv("GAME_CLIP_MODEL", raising=False)
    game_plugins("game-wrestling", "game-clip")
    # one torch thread in the main process, as in every worker: the float rounding of a
    # forward pass may change with the thread count
    settings = {**SETTINGS, "descriptor": {"model": str(tiny_clip), "frames": 2, "threads": 1}}
    results = {}
    for executor, where in [("serial", "main"), ("process", "workers")]:
        config = resolve("wrestling", overrides={**settings, "describe_where": where})
        store = RunStore.create(tmp_path / where, {"config": config.to_dict()})
        Game(config, store, executor=executor, workers=2).run()
        results[where] = content(store)
    assert len(results["main"]["tournament"]) == 2 * 9
    assert results["workers"] == results["main"]

    comps = build(resolve("wrestling", overrides={**settings, "describe_where": "workers"}))
    space, rng = comps.search_space, np.random.default_rng(0)
    matchups = [Matchup(space.sample(rng, "red"), space.sample(rng, "blue"), 0)
                for _ in range(4)]
    with make_executor(comps, "process", 2) as executor:
        outcomes = executor.map(matchups)
    valid = [o for o in outcomes if o.valid]
    assert valid and all(o.frames is None and o.behaviour.shape == (2 * 16,) for o in valid)
    # the job went to the workers as the descriptor's recipe, not the model's weights
    assert len(pickle.dumps(executor.job.descriptor)) < 1000


@pytest.mark.slow
def test_an_efficientnet_run_is_the_same_with_the_model_on_the_workers(tmp_path, game_plugins):
    """The real offline VEM (its ImageNet weights ship in a wheel): main and workers, serial
    and two processes, give one run store."""
    game_plugins("game-wrestling", "game-clip")
    settings = {**SETTINGS, "n_gen": 1, "budget": 8, "n_task": 2, "n_cell": 2, "n_init": 4,
                "components": {"descriptor": "efficientnet-lite0"},
                "descriptor": {"frames": 2, "threads": 1}}
    results = {}
    for executor, where in [("serial", "main"), ("process", "workers")]:
        config = resolve("wrestling", overrides={**settings, "describe_where": where})
        store = RunStore.create(tmp_path / where, {"config": config.to_dict()})
        Game(config, store, executor=executor, workers=2).run()
        results[where] = content(store)
    assert len(results["main"]["tournament"]) == 2 * 2
    assert results["workers"] == results["main"]
