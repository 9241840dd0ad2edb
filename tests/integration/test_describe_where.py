"""Where the descriptor runs (core keys ``describe_where``, ``describe_chunk``): in the main
process on the frames the workers send back, or on the workers, which then send back only
behaviours. The run store is the same either way, for any executor and number of workers."""

import logging
import os
import pickle
import re
import signal
import time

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


class Logged(ChunkSensitive):
    """ChunkSensitive, noting the Dask worker of each call (``main`` outside one) in the file
    ``$GAME_TEST_DESCRIBE_LOG`` names."""

    def describe(self, outcomes, frames):
        """As ChunkSensitive, after a line in the log."""
        if os.environ.get(LOG):
            try:
                from distributed import get_worker

                name = get_worker().name
            except (ImportError, ValueError):
                name = "main"
            with open(os.environ[LOG], "a") as log:
                log.write(f"{name}\n")
        return super().describe(outcomes, frames)


LOG = "GAME_TEST_DESCRIBE_LOG"


class KillsItsWorker(ChunkSensitive):
    """Ends the Dask worker process that describes (SIGKILL); elsewhere ChunkSensitive."""

    def describe(self, outcomes, frames):
        """Kill this worker, outside one as ChunkSensitive."""
        from distributed import get_worker

        try:
            get_worker()
        except ValueError:  # not in a worker: never the test process
            return super().describe(outcomes, frames)
        os.kill(os.getpid(), signal.SIGKILL)


class TestDescriptors:
    @hookimpl
    def register_descriptors(register):
        """The test descriptors."""
        register("chunk-sensitive", ChunkSensitive)
        register("main-only", MainOnly)
        register("logged", Logged)
        register("kills-its-worker", KillsItsWorker)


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
        game_plugins, caplog):
    game_plugins("game-blotto")
    comps = build(resolve("blotto", overrides={"describe_where": "workers",
                                               "descriptor": {"frames": 3},
                                               "components": {"descriptor": "pixels"}}))
    job = make_executor(comps, "serial").job
    assert job.descriptor.get(job.evaluator, job.renderer) is comps.descriptor
    copy = pickle.loads(pickle.dumps(job.descriptor))
    assert copy._built is None
    with caplog.at_level(logging.WARNING, logger="game.workers"):
        made = copy.get(job.evaluator, job.renderer)
        assert copy.get(job.evaluator, job.renderer) is made  # made once
    assert made is not comps.descriptor and made.n_frames == 3 and made.dim == comps.descriptor.dim
    # the worker said once how long it took to make it (a VEM's model load)
    assert len(caplog.messages) == 1
    assert re.fullmatch(r"game: worker process \d+ made descriptor 'pixels' in \d+\.\d s "
                        r"\(once per worker: a VEM loads its model then\)", caplog.messages[0])


GPU_WORKER = {"a": {"resources": {}}, "b": {"resources": {"GPU": 1}}}
ONE_STAGE = [("_run_chunk", n, {}) for n in (2, 3, 3, 2)]
TWO_STAGE = ([("_simulate_chunk", n, {"workers": ["a"], "allow_other_workers": True})
              for n in (4, 4, 2)] + [("_describe_chunk", n, {"resources": {"GPU": 1}})
                                     for n in (4, 4, 2)])


@pytest.mark.parametrize("where, resources, workers, expected", [
    ("workers", "GPU", GPU_WORKER, TWO_STAGE),
    # every worker has the resource: the simulations go anywhere too
    ("workers", "GPU", {"b": GPU_WORKER["b"], "c": GPU_WORKER["b"]},
     [(f, n, {} if f == "_simulate_chunk" else k) for f, n, k in TWO_STAGE]),
    ("workers", "", GPU_WORKER, [("_run_chunk", n, {}) for n in (4, 4, 2)]),
    ("main", "GPU", GPU_WORKER, ONE_STAGE),
])
def test_describing_dask_tasks_require_the_resource_asked_for(where, resources, workers,
                                                             expected):
    pytest.importorskip("distributed")
    from game.dask_executor import DaskExecutor

    comps = build(resolve("blotto", overrides={
        "describe_where": where, "describe_resources": resources, "describe_chunk": 4,
        "components": {"descriptor": "pixels"}}))
    job = make_executor(comps, "serial").job
    submitted = []

    class Client:  # what DaskExecutor.map asks of a distributed.Client
        def scheduler_info(self, n_workers):
            return {"workers": workers}

        def submit(self, fn, chunk, pure, **kwargs):
            submitted.append((fn.__name__, len(chunk), kwargs))
            # what the task computes; a second stage's argument is the first stage's result
            return {"_run_chunk": job, "_simulate_chunk": job.simulate,
                    "_describe_chunk": job.describe}[fn.__name__](chunk)

        def gather(self, futures):
            return futures

    executor = DaskExecutor.__new__(DaskExecutor)
    executor.job, executor.client, executor.timeout = job, Client(), 1.0
    executor._gather = executor.client.gather  # the futures are their results here
    outcomes = executor.map(_batch(comps, 10))
    assert len(outcomes) == 10
    assert submitted == expected
    assert all((o.frames is None) == (where == "workers") for o in outcomes)


def _cluster(**workers):
    """A Dask cluster of worker processes named as given, each with the resources given."""
    from distributed import Nanny, Scheduler, SpecCluster
    from game.dask_executor import QUIET_SCHEDULER

    return SpecCluster(
        workers={name: {"cls": Nanny, "options": {"nthreads": 1, "resources": resources}}
                 for name, resources in workers.items()},
        scheduler={"cls": Scheduler, "options": {**QUIET_SCHEDULER, "host": "127.0.0.1"}},
        silence_logs=logging.ERROR)


@pytest.fixture(scope="module")
def gpu_cluster(tmp_path_factory):
    """A CPU worker and a "GPU" worker (a worker that declares the resource GPU=1); the test
    descriptor notes where it ran in the file ``GAME_TEST_DESCRIBE_LOG`` names."""
    pytest.importorskip("distributed")
    log = tmp_path_factory.mktemp("describe-log") / "where.txt"
    before = os.environ.get(LOG)
    os.environ[LOG] = str(log)  # the workers inherit it
    try:
        with _cluster(cpu={}, gpu={"GPU": 1}) as cluster:
            yield cluster, log
    finally:
        os.environ.pop(LOG) if before is None else os.environ.update({LOG: before})


TWO_STAGE_RUN = {"n_gen": 2, "budget": 48, "batch_size": 16, "seed": 3, "describe_chunk": 4,
                 "domain": {"frame_size": 16}, "components": {"descriptor": "logged"}}


@pytest.mark.slow
def test_with_describe_resources_only_the_resource_workers_describe_and_the_run_is_the_same(
        tmp_path, load, gpu_cluster):
    distributed = pytest.importorskip("distributed")
    cluster, log = gpu_cluster
    load("game-blotto")
    runs = {}
    for name, executor, settings, options in [
            ("main", "serial", {"describe_where": "main"}, {}),
            ("two-stage", "dask", {"describe_where": "workers", "describe_resources": "GPU"},
             {"scheduler": cluster.scheduler_address})]:
        log.write_text("")
        config = resolve("blotto", overrides={**TWO_STAGE_RUN, **settings})
        store = RunStore.create(tmp_path / name, {"config": config.to_dict()})
        with distributed.Client(cluster.scheduler_address) as client, \
                distributed.get_task_stream(client=client) as stream:
            Game(config, store, executor=executor, executor_options=options).run()
        runs[name] = content(store), log.read_text().split(), stream.data
    (reference, main_calls, _), (result, calls, tasks) = runs["main"], runs["two-stage"]
    assert set(main_calls) == {"main"} and len(main_calls) > 10
    assert set(calls) == {"gpu"}  # the CPU worker never described
    assert len(calls) >= len(main_calls)  # (tasks Dask ran twice note twice)
    assert result == reference
    names = {address: info["name"] for address, info in
             cluster.scheduler_info["workers"].items()}
    ran = {(task["key"].split("-")[0], names[task["worker"]]) for task in tasks}
    # every chunk was described on the GPU worker; chunks were played on the CPU worker
    assert ("_describe_chunk", "cpu") not in ran and ("_describe_chunk", "gpu") in ran
    assert ("_simulate_chunk", "cpu") in ran and "_run_chunk" not in {k for k, _ in ran}

    # the frames went from the CPU worker to the GPU worker, not through this process
    comps = build(resolve("blotto", overrides={**TWO_STAGE_RUN, "describe_where": "workers",
                                               "describe_resources": "GPU"}))
    matchups = _batch(comps, 12)
    with make_executor(comps, "dask", scheduler=cluster.scheduler_address) as executor:
        outcomes = executor.map(matchups)
    frames = [o.frames for o in make_executor(comps, "serial").job.simulate(matchups)]
    assert all(o.valid and o.frames is None for o in outcomes)
    expected = np.vstack([comps.descriptor.describe(outcomes[i:i + 4],
                                                    np.stack(frames[i:i + 4]))
                          for i in range(0, 12, 4)])
    assert np.array_equal(np.stack([o.behaviour for o in outcomes]), expected)


@pytest.mark.slow
def test_a_resource_no_worker_declares_is_one_line_before_anything_runs(load, gpu_cluster):
    cluster, _ = gpu_cluster
    load("game-blotto")
    comps = build(resolve("blotto", overrides={**TWO_STAGE_RUN, "describe_where": "workers",
                                               "describe_resources": "TPU"}))
    start = time.monotonic()
    with pytest.raises(ConfigError, match=r"^no worker of the Dask scheduler at tcp://\S+ "
                       r"declares resource 'TPU' \(describe_resources\) after 1 s; start one "
                       r"with `dask worker \.\.\. --resources TPU=1`"):
        make_executor(comps, "dask", scheduler=cluster.scheduler_address, timeout=1)
    assert time.monotonic() - start < 20
    with pytest.raises(ConfigError, match="^describe_resources is 'TPU', but the workers of a "
                                          "new LocalCluster declare no resources; "):
        make_executor(comps, "dask", 2)


@pytest.mark.slow
def test_a_run_whose_last_resource_worker_leaves_ends_in_one_line(load):
    from game.errors import ExecutorLost

    load("game-blotto")
    comps = build(resolve("blotto", overrides={**TWO_STAGE_RUN, "describe_where": "workers",
                                               "describe_resources": "GPU"}))
    with _cluster(cpu={}, gpu={"GPU": 1}) as cluster, \
            make_executor(comps, "dask", scheduler=cluster.scheduler_address,
                          timeout=1) as executor:
        assert len(executor.map(_batch(comps, 4))) == 4
        cluster.scale(1)  # the GPU worker, the last of the spec, stops for good
        executor.client.wait_for_workers(1, timeout=30)
        while len(executor.client.scheduler_info(n_workers=-1)["workers"]) > 1:
            time.sleep(0.05)
        with pytest.raises(ExecutorLost, match="^no worker of the Dask scheduler at tcp://"
                           r"\S+ with resource 'GPU' \(describe_resources\) has been left "
                           "for 1 s, so the batch cannot be described; start one"):
            executor.map(_batch(comps, 8))


@pytest.mark.slow
def test_a_descriptor_that_kills_its_worker_is_named_in_one_line(load):
    from game.errors import ExecutorLost

    load("game-blotto")
    comps = build(resolve("blotto", overrides={
        **TWO_STAGE_RUN, "describe_where": "workers", "describe_resources": "GPU",
        "components": {"descriptor": "kills-its-worker"}}))
    with _cluster(cpu={}, gpu={"GPU": 1}) as cluster, \
            make_executor(comps, "dask", scheduler=cluster.scheduler_address) as executor, \
            pytest.raises(ExecutorLost) as info:
        executor.map(_batch(comps, 4))
    assert str(info.value) == (
        "a batch of descriptor 'kills-its-worker' (game-describe-tests) (describing) killed "
        "every Dask worker that ran it (a crash in native code, out of memory, or the "
        "process ended)")
