"""Where the descriptor runs (core keys ``describe_where``, ``describe_chunk``): in the main
process on the frames the workers send back, or on the workers, which then send back only
behaviours. The run store is the same either way, for any executor and number of workers."""

import pickle

import numpy as np
import pytest
from game import Descriptor, hookimpl, plugins
from game.coevolution import Game
from game.config import build, resolve
from game.errors import ConfigError
from game.evaluation import make_executor
from game.executors import split
from game.model import Matchup
from game.store import RunStore
from game.testing import run_content as content


class ChunkSensitive(Descriptor):
    """Mean brightness of each of 2 frames, plus the size of the describe call / 100: its
    behaviours change whenever the chunks a batch is described in change."""

    n_frames = 2
    dim = 3

    def describe(self, outcomes, frames):
        """``(n, 3)``: the frames' mean value / 255 and ``len(outcomes) / 100``."""
        brightness = np.asarray(frames, dtype=np.float32).mean(axis=(2, 3, 4)) / 255
        size = np.full((len(outcomes), 1), len(outcomes) / 100, dtype=np.float32)
        return np.hstack([brightness, size]).astype(np.float32)


class MainOnly(ChunkSensitive):
    """A descriptor that must stay in the main process."""

    workers_ok = False


class TestDescriptors:
    @hookimpl
    def register_descriptors(register):
        """The two test descriptors."""
        register("chunk-sensitive", ChunkSensitive)
        register("main-only", MainOnly)


@pytest.fixture
def load(game_plugins):
    """Call with distribution names: those plugins, and the test descriptors."""

    def loaded(*names):
        game_plugins(*names)
        plugins.register_plugin(TestDescriptors, "describe-where-tests", "game-describe-tests")

    yield loaded
    plugins.unregister_plugin("describe-where-tests")


def test_split_cuts_a_describing_batch_only_at_multiples_of_the_chunk():
    assert [len(c) for c in split(list(range(70)), 4, 16)] == [16, 16, 32, 6]
    assert [len(c) for c in split(list(range(8)), 4, 3)] == [3, 3, 2]
    assert [len(c) for c in split(list(range(8)), 4)] == [2, 2, 2, 2]  # unit 1: as before
    assert [x for c in split(list(range(70)), 4, 16) for x in c] == list(range(70))


WRESTLING = {"n_gen": 2, "n_task": 3, "n_cell": 3, "budget": 24, "n_init": 6, "batch_size": 8,
             "seed": 2, "describe_chunk": 3, "components": {"descriptor": "chunk-sensitive"},
             "domain": {"frame_size": 32, "steps": 60}}


@pytest.mark.slow
def test_a_wrestling_run_is_the_same_wherever_the_descriptor_runs(tmp_path, load):
    load("game-wrestling")
    results = {}
    for executor, where in [("serial", "main"), ("serial", "workers"), ("process", "main"),
                            ("process", "workers"), ("dask", "workers")]:
        config = resolve("wrestling", overrides={**WRESTLING, "describe_where": where})
        store = RunStore.create(tmp_path / f"{executor}-{where}", {"config": config.to_dict()})
        Game(config, store, executor=executor, workers=2).run()
        results[executor, where] = content(store)
    reference = results["serial", "main"]
    assert len(reference["tournament"]) == 2 * 9
    # the behaviours were described in chunks of 3 duels (or the batch's last 2): 0.03, 0.02
    sizes = {round(float(b[2]), 4) for b in _behaviours(tmp_path / "serial-main")}
    assert sizes <= {0.01, 0.02, 0.03} and 0.03 in sizes
    for key, result in results.items():
        assert result == reference, key


def _behaviours(directory):
    with RunStore.open(directory) as store:
        rows = store.conn.execute("SELECT behaviour FROM tournament").fetchall()
    return [np.frombuffer(b, dtype=np.float32) for (b,) in rows if b is not None]


def _batch(comps, n):
    space = comps.search_space
    rng = np.random.default_rng(0)
    return [Matchup(space.sample(rng, "red"), space.sample(rng, "blue"), 0) for _ in range(n)]


@pytest.mark.slow
def test_with_the_descriptor_on_the_workers_no_frame_reaches_the_main_process(game_plugins):
    game_plugins("game-blotto")
    settings = {"describe_chunk": 4, "descriptor": {"frames": 5},
                "domain": {"frame_size": 224}, "components": {"descriptor": "pixels"}}
    results = {}
    for where in ("main", "workers"):
        comps = build(resolve("blotto", overrides={**settings, "describe_where": where}))
        matchups = _batch(comps, 10)
        with make_executor(comps, "process", 2) as executor:
            results[where] = executor.map(matchups)
    main, workers = results["main"], results["workers"]
    assert all(o.valid for o in main + workers)
    assert all(o.frames is not None and o.behaviour is None for o in main)
    assert all(o.frames is None and o.behaviour.dtype == np.float32 for o in workers)
    assert all(o.behaviour.shape == (comps.descriptor.dim,) for o in workers)
    expected = comps.descriptor.describe(main, np.stack([o.frames for o in main]))
    assert np.array_equal(np.stack([o.behaviour for o in workers]), expected)
    # what came back: 5 frames of 224 x 224 x 3 bytes a duel, or its 3840 float32 numbers
    per_duel = {k: len(pickle.dumps(v)) / len(v) for k, v in results.items()}
    assert per_duel["main"] > 5 * 224 * 224 * 3 > 40 * per_duel["workers"]


def test_a_descriptor_that_must_stay_in_the_main_process_is_refused_on_the_workers(load):
    load("game-blotto")
    settings = {"components": {"descriptor": "main-only"}}
    comps = build(resolve("blotto", overrides={**settings, "describe_where": "auto"}))
    with make_executor(comps, "serial") as executor:
        assert executor.job.descriptor is None
    comps = build(resolve("blotto", overrides={**settings, "describe_where": "workers"}))
    with pytest.raises(ConfigError, match="^describe_where is workers, but descriptor "
                                          "'main-only' cannot run on the workers: it declares "
                                          "workers_ok = False; use describe_where=main or auto$"):
        make_executor(comps, "serial")


@pytest.mark.parametrize("where, executor, workers, expected", [
    ("auto", "serial", None, False), ("auto", "process", 1, False),
    ("auto", "process", 2, True), ("main", "process", 2, False),
    ("workers", "serial", None, True),
])
def test_auto_describes_on_the_workers_when_there_are_several(game_plugins, where, executor,
                                                              workers, expected):
    game_plugins("game-blotto")
    comps = build(resolve("blotto", overrides={"describe_where": where,
                                               "components": {"descriptor": "pixels"}}))
    with make_executor(comps, executor, workers) as engine:
        assert (engine.job.descriptor is not None) is expected
        assert engine.job.split_unit == (16 if expected else 1)


def test_the_worker_copy_of_a_descriptor_is_pickled_as_its_recipe_not_its_instance(
        game_plugins):
    game_plugins("game-blotto")
    comps = build(resolve("blotto", overrides={"describe_where": "workers",
                                               "descriptor": {"frames": 3},
                                               "components": {"descriptor": "pixels"}}))
    job = make_executor(comps, "serial").job
    assert job.descriptor.get(job.evaluator, job.renderer) is comps.descriptor
    copy = pickle.loads(pickle.dumps(job.descriptor))
    assert copy._built is None
    made = copy.get(job.evaluator, job.renderer)
    assert made is not comps.descriptor and made.n_frames == 3 and made.dim == comps.descriptor.dim


@pytest.mark.parametrize("where, resources, expected", [
    ("workers", "GPU", {"resources": {"GPU": 1}}), ("workers", "", {}), ("main", "GPU", {}),
])
def test_describing_dask_tasks_require_the_resource_asked_for(where, resources, expected):
    pytest.importorskip("distributed")
    from game.dask_executor import DaskExecutor

    comps = build(resolve("blotto", overrides={
        "describe_where": where, "describe_resources": resources, "describe_chunk": 4,
        "components": {"descriptor": "pixels"}}))
    job = make_executor(comps, "serial").job
    submitted = []

    class Client:  # what DaskExecutor.map asks of a distributed.Client
        def scheduler_info(self, n_workers):
            return {"workers": {"a": {}, "b": {}}}

        def submit(self, fn, chunk, pure, **kwargs):
            submitted.append((len(chunk), kwargs))
            return job(chunk)

        def gather(self, futures):
            return futures

    executor = DaskExecutor.__new__(DaskExecutor)
    executor.job, executor.client = job, Client()
    outcomes = executor.map(_batch(comps, 10))
    assert len(outcomes) == 10
    sizes = [4, 4, 2] if where == "workers" else [2, 3, 3, 2]
    assert submitted == [(n, expected) for n in sizes]
