"""On a real domain (wrestling), every executor gives the same run: serial, process, dask."""

import pytest

pytest.importorskip("distributed")
pytest.importorskip("game_wrestling")

from game.coevolution import Game  # noqa: E402
from game.config import resolve  # noqa: E402
from game.store import RunStore  # noqa: E402
from game.testing import run_content as content  # noqa: E402

SETTINGS = {"n_gen": 2, "n_task": 3, "n_cell": 3, "budget": 24, "n_init": 6, "batch_size": 8,
            "seed": 2}


@pytest.mark.slow
def test_wrestling_runs_are_identical_with_serial_process_and_dask(tmp_path, game_plugins):
    game_plugins("game-wrestling")
    results = {}
    for executor in ("serial", "process", "dask"):
        config = resolve("wrestling", overrides=SETTINGS)
        store = RunStore.create(tmp_path / executor, {"config": config.to_dict()})
        Game(config, store, executor=executor, workers=2).run()
        results[executor] = content(store)
    assert results["process"] == results["serial"]
    assert results["dask"] == results["serial"]
    assert len(results["serial"]["tournament"]) == 2 * 9
