"""The GAME loop as the paper specifies it, observed through the run store."""

import numpy as np
import pytest
from game import hookimpl, plugins
from game.archives import Elites
from game.coevolution import Game, select_tasks, side_of
from game.config import PRESETS, resolve
from game.evaluation import Reporter
from game.model import Outcome
from game.store import RunStore
from game.testing import run_content as content


def run(tmp_path, name="run", executor="serial", workers=None, presets=(), domain=None,
        components=None, reporter=None, **core):
    core.setdefault("n_gen", 2)
    core.setdefault("budget", 150)
    core.setdefault("batch_size", 16)
    overrides = dict(core)
    if domain:
        overrides["domain"] = domain
    if components:
        overrides["components"] = components
    config = resolve("blotto", presets, overrides=overrides)
    store = RunStore.create(tmp_path / name, {"config": config.to_dict()})
    Game(config, store, executor=executor, workers=workers, reporter=reporter).run()
    return store


@pytest.mark.slow
def test_same_result_with_any_executor_and_worker_count(tmp_path):
    serial = content(run(tmp_path, "serial", seed=4))
    for workers in (1, 2):
        other = content(run(tmp_path, f"process{workers}", executor="process", workers=workers,
                            seed=4))
        assert other == serial


def test_sides_alternate_and_tasks_come_from_the_evolved_side(tmp_path):
    store = run(tmp_path, n_gen=3)
    rows = store.generation_rows()
    assert [r.side for r in rows] == ["blue", "red", "blue", "red"]
    assert [side_of(g) for g in range(4)] == ["blue", "red", "blue", "red"]
    for g in range(4):
        tasks = store.tasks(g)
        assert len(tasks) == 10 and len(set(tasks)) == 10
        assert {store.solution(t).side for t in tasks} == {rows[g].side}
    # generation 0: the random Blue tasks, created before anything else
    assert store.tasks(0) == list(range(10))


def test_budget_counts_only_new_evaluations_and_tournament_is_new_vs_previous(tmp_path):
    store = run(tmp_path, n_gen=2, budget=150)
    for g in (1, 2):
        row = store.generation_rows()[g]
        assert row.evaluations == 150
        duels = store.duels(g)
        new, previous = store.tasks(g), store.tasks(g - 1)
        assert len(duels) == len(new) * len(previous)
        pairs = {(d.red_id, d.blue_id) if row.side == "red" else (d.blue_id, d.red_id)
                 for d in duels}
        assert pairs == {(a, b) for a in new for b in previous}
    # solution ids are allocated for every candidate: 10 initial + 150 per generation
    assert store.meta("next_id") == 10 + 2 * 150


def test_bootstrap_inserts_the_previous_tournament(tmp_path):
    with_bootstrap = run(tmp_path, "on", n_gen=2)
    without = run(tmp_path, "off", n_gen=2, presets=("no-bootstrap",))
    gen2 = with_bootstrap.generation_rows()[2]
    assert gen2.bootstrap > 0  # the generation-0 tasks re-entered generation 2's archives
    assert without.generation_rows()[2].bootstrap == 0
    assert with_bootstrap.generation_rows()[1].bootstrap == 0  # no tournament before gen 1
    # the bootstrapped candidates are the previous Blue tasks, with the tournament's fitness
    elites = with_bootstrap.elites(2)
    old = set(with_bootstrap.tasks(0))
    duels = {(d.blue_id, d.red_id): d for d in with_bootstrap.duels(1)}
    tasks2 = with_bootstrap.tasks(1)
    kept = [e for e in elites if e.solution_id in old]
    for e in kept:
        assert e.fitness == duels[(e.solution_id, tasks2[e.task])].fitness_blue


def test_candidates_are_random_until_n_init_elites_then_varied(tmp_path):
    store = run(tmp_path, n_gen=1, budget=200, n_init=30, store_all=True)
    rows = store.conn.execute(
        "SELECT id, parents FROM solutions WHERE generation = 1 ORDER BY id").fetchall()
    parents = [p != "[]" for _, p in rows]
    assert not parents[0] and parents[-1]
    first_varied = parents.index(True)
    assert all(parents[first_varied:])  # once varied, always varied (elites never shrink)
    # parents are elites drawn from the archive: stored solutions of this run
    for _, p in rows[first_varied:first_varied + 20]:
        for parent in __import__("json").loads(p):
            assert store.solution(parent) is not None


@pytest.mark.parametrize(("batch_size", "n_random"), [(1, 10), (4, 12)])
def test_exactly_the_candidates_made_below_n_init_elites_are_random(tmp_path, batch_size,
                                                                     n_random):
    # 2 tasks of 20 cells: until a task holds 20 cells every (always valid) Blotto duel founds
    # a cell, so after k candidates the multi-task archive holds exactly k elites. With
    # n_init = 10 and one candidate per batch, candidates 1-10 are made while it holds 0-9
    # elites (random), the 11th on sees 10 (varied). With batches of 4, a batch is made from
    # the state at its start: 0, 4, 8 elites (random, 12 candidates), then 12 (varied).
    store = run(tmp_path, n_gen=1, n_task=2, n_cell=20, n_init=10, budget=40,
                batch_size=batch_size, store_all=True)
    rows = store.conn.execute(
        "SELECT s.parents, e.valid, e.status FROM solutions s JOIN evaluations e "
        "ON e.solution_id = s.id WHERE s.generation = 1 ORDER BY s.id").fetchall()
    assert len(rows) == 40 and all(valid and status == 2 for _, valid, status in rows[:n_random])
    random = [p == "[]" for p, _, _ in rows]
    assert random == [True] * n_random + [False] * (40 - n_random)


def test_parents_are_drawn_from_the_elites_of_every_task(tmp_path):
    # parents are two elites drawn uniformly from the whole multi-task archive: with 5 tasks a
    # parent comes from another task's archive than its child's 4 times in 5 (about; the
    # archives fill unevenly), never from one archive only
    store = run(tmp_path, n_gen=1, n_task=5, n_cell=10, n_init=10, budget=400, batch_size=8,
                store_all=True)
    task = dict(store.conn.execute("SELECT solution_id, task FROM evaluations "
                                   "WHERE generation = 1"))
    pairs = [(task[sid], task[parent])
             for sid, parents in store.conn.execute(
                 "SELECT id, parents FROM solutions WHERE generation = 1")
             for parent in __import__("json").loads(parents)]
    assert len(pairs) > 600
    assert {theirs for _, theirs in pairs} == set(range(5))
    other = sum(mine != theirs for mine, theirs in pairs) / len(pairs)
    assert 0.65 < other < 0.95, f"{other:.0%} of parents came from another task's archive"
    # nor from one archive per batch: the 16 parents of a batch of 8 children all come from
    # the same one of 5 archives with a probability of about 5 * 0.2^16
    first = min(task)
    batches = {}
    for sid, parents in store.conn.execute("SELECT id, parents FROM solutions "
                                           "WHERE generation = 1 AND parents != '[]'"):
        batches.setdefault((sid - first) // 8, set()).update(
            task[p] for p in __import__("json").loads(parents))
    assert len(batches) > 40 and all(len(archives) > 1 for archives in batches.values())


def test_random_preset_never_varies(tmp_path):
    store = run(tmp_path, n_gen=1, presets=("random",), store_all=True)
    parents = {p for (p,) in store.conn.execute("SELECT parents FROM solutions")}
    assert parents == {"[]"}


def test_stored_solutions_carry_full_lineage(tmp_path):
    store = run(tmp_path, n_gen=3)
    for g in (1, 2, 3):
        for sid in store.tasks(g):
            stack = [sid]
            while stack:
                row = store.solution(stack.pop())
                assert row is not None, "an ancestor of a task is missing from the store"
                stack.extend(row.parents)


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_every_preset_runs(tmp_path, preset):
    store = run(tmp_path, presets=(preset,), n_gen=1, budget=120)
    config = store.meta("config")
    for key, value in PRESETS[preset].items():
        if key != "n_gen":
            assert config[key] == value
    assert store.meta("status") == "done"
    assert len(store.tasks(config["n_gen"])) >= 1


def test_quality_only_keeps_one_elite_per_task(tmp_path):
    store = run(tmp_path, presets=("quality-only",), n_gen=1)
    cells = {(e.task, e.cell) for e in store.elites(1)}
    assert {c for _, c in cells} == {0} and len(cells) == 10


def _elites(behaviour, fitness, sid=None, size=None):
    n = len(fitness)
    return Elites(task=np.zeros(n, np.int64), cell=np.arange(n),
                  solution_id=np.asarray(sid if sid is not None else np.arange(n), np.int64),
                  fitness=np.asarray(fitness, float),
                  size=np.asarray(size if size is not None else np.zeros(n), float),
                  behaviour=np.asarray(behaviour, np.float32))


def test_select_tasks_takes_the_fittest_of_each_cluster():
    # two well separated clusters: the fittest of each is chosen
    b = [[0, 0], [0.1, 0], [10, 10], [10.1, 10]]
    chosen, messages = select_tasks(_elites(b, [0.1, 0.9, 0.5, 0.2]), 2, "euclidean", "so", 0)
    assert sorted(chosen) == [1, 2] and messages == []


def test_select_tasks_mo_breaks_fitness_ties_by_size():
    b = [[0, 0], [0.1, 0]]
    chosen, _ = select_tasks(_elites(b, [0.5, 0.5], size=[7, 3]), 1, "euclidean", "mo", 0)
    assert chosen == [1]
    chosen, _ = select_tasks(_elites(b, [0.5, 0.5], size=[7, 3]), 1, "euclidean", "so", 0)
    assert chosen == [0]


def test_select_tasks_fills_up_when_clusters_are_empty_or_repeat_solutions():
    # the same solution is elite in several archives (bootstrap): 4 entries, 3 distinct ids,
    # and a duplicated behaviour, so K-means cannot give 3 clusters with distinct winners
    b = [[0, 0], [0, 0], [0, 0], [5, 5]]
    elites = _elites(b, [0.9, 0.8, 0.7, 0.1], sid=[7, 7, 8, 9])
    chosen, messages = select_tasks(elites, 3, "euclidean", "so", 0)
    assert sorted(chosen) == [7, 8, 9]
    assert any("filled the task set" in m for m in messages)


def test_select_tasks_clusters_directions_under_cosine():
    # two rays 20 degrees apart, a short and a long point on each: by direction (cosine,
    # unit-normalised) the clusters are {0, 1} (0 degrees) and {2, 3} (20 degrees); by raw
    # distance they would be the short points {0, 2} (0.35 apart) and the long ones {1, 3}
    # (3.5 apart), 9 from the short ones
    c, s = np.cos(np.radians(20)), np.sin(np.radians(20))
    b = [[1, 0], [10, 0], [c, s], [10 * c, 10 * s]]
    fitness = [0.9, 0.8, 0.1, 0.2]
    # cosine: the fittest of each ray, 0 (0.9) and 3 (0.2); raw: 0 (0.9) and 1 (0.8)
    for seed in range(5):
        chosen, messages = select_tasks(_elites(b, fitness), 2, "cosine", "so", seed)
        assert sorted(chosen) == [0, 3] and messages == []
        chosen, _ = select_tasks(_elites(b, fitness), 2, "euclidean", "so", seed)
        assert sorted(chosen) == [0, 1]


def test_select_tasks_fills_up_with_the_best_remaining_elites():
    # five elites with one behaviour: K-means finds one cluster, the fittest (id 1, 0.9) is
    # its task; the two missing tasks are the next best, 3 (0.7) and 0 (0.5), never the worst
    # 4 (0.3) and 2 (0.1)
    elites = _elites([[1, 1]] * 5, [0.5, 0.9, 0.1, 0.7, 0.3])
    chosen, messages = select_tasks(elites, 3, "euclidean", "so", 0)
    assert chosen[0] == 1 and sorted(chosen) == [0, 1, 3]
    assert any("filled the task set with 2 best remaining elites" in m for m in messages)
    # mo: among equal fitness the smaller size fills first, then the lower id
    elites = _elites([[1, 1]] * 4, [0.5, 0.5, 0.5, 0.5], size=[9, 3, 3, 1])
    chosen, _ = select_tasks(elites, 3, "euclidean", "mo", 0)
    assert chosen == [3, 1, 2]


def test_select_tasks_with_too_few_elites_says_so():
    chosen, messages = select_tasks(_elites([[0, 0], [1, 1]], [0.2, 0.3]), 5, "euclidean", "so", 0)
    assert sorted(chosen) == [0, 1]
    assert any("next generation has 2 tasks instead of 5" in m for m in messages)


def test_a_short_task_set_is_written_to_the_run_log(tmp_path):
    # one cell per task and a tiny budget: the bootstrap puts the same generation-0 solutions
    # into many archives, so generation 2 has fewer distinct elites than tasks
    store = run(tmp_path, n_gen=2, n_cell=1, budget=3, n_init=1)
    distinct = {e.solution_id for e in store.elites(2)}
    assert len(distinct) < 10
    assert sorted(store.tasks(2)) == sorted(distinct)
    log = [e.message for e in store.events() if e.generation == 2]
    assert f"only {len(distinct)} distinct elites: the next generation has {len(distinct)} " \
           "tasks instead of 10" in log


def test_a_generation_without_elites_stops_the_run_with_a_clear_error(tmp_path):
    from game.errors import RunError

    class AllInvalid(__import__("game_blotto").Duel):
        def evaluate(self, matchups):
            return [Outcome.invalid("blew up") for _ in matchups]

    class P:
        @hookimpl
        def register_evaluators(register):
            register("all-invalid", AllInvalid, options={"fields": 5})

    plugins.register_plugin(P, "all-invalid-plugin")
    try:
        with pytest.raises(RunError, match="^generation 1 produced no valid elites, so no "
                                           "tasks"):
            run(tmp_path, n_gen=2, budget=20, components={"evaluator": "all-invalid"})
    finally:
        plugins.unregister_plugin("all-invalid-plugin")


class Flaky(__import__("game_blotto").Duel):
    """Blotto where a duel 'blows up' when Red puts over 60 % on the first field."""

    def evaluate(self, matchups):
        out = super().evaluate(matchups)
        return [Outcome.invalid("blew up") if m.red[0] > 0.6 else o
                for m, o in zip(matchups, out, strict=True)]


@pytest.fixture
def flaky():
    class P:
        @hookimpl
        def register_evaluators(register):
            register("flaky", Flaky, options={"fields": 5})

    plugins.register_plugin(P, "flaky-plugin")
    yield
    plugins.unregister_plugin("flaky-plugin")


def test_invalid_outcomes_are_counted_and_never_inserted(tmp_path, flaky):
    store = run(tmp_path, n_gen=1, budget=300, components={"evaluator": "flaky"}, store_all=True)
    row = store.generation_rows()[1]
    assert row.evaluations == 300
    assert row.invalid > 0
    assert row.summary["invalid_reasons"] == {"blew up": row.invalid}
    invalid = {sid for sid, v in store.conn.execute(
        "SELECT solution_id, valid FROM evaluations") if not v}
    assert len(invalid) == row.invalid
    elite_ids = {e.solution_id for e in store.elites(1)}
    assert not invalid & elite_ids
    for sid in elite_ids:
        assert store.solution(sid).genome[0] <= 0.6


def test_progress_is_reported(tmp_path):
    class Recorder(Reporter):
        def __init__(self):
            self.calls = []

        def start_search(self, generation, side, budget, capacity, done):
            self.calls.append(("search", generation, side, budget, capacity))

        def update_search(self, evaluations, elites, invalid):
            self.calls.append(("batch", evaluations))

        def start_tournament(self, generation, total, done):
            self.calls.append(("tournament", generation, total))

    r = Recorder()
    run(tmp_path, n_gen=1, budget=40, reporter=r)
    assert r.calls[0] == ("search", 1, "red", 40, 50)
    assert [c[1] for c in r.calls if c[0] == "batch"] == [16, 32, 40]
    assert r.calls[-1] == ("tournament", 1, 100)


class Crash(Exception):
    pass


@pytest.mark.parametrize("archive, fitness", [("growing", "so"), ("growing", "mo"),
                                              ("cvt", "so"), ("single", "diversity")])
def test_a_crash_inside_a_generation_resumes_exactly_with_every_archive(tmp_path, archive,
                                                                         fitness):
    from game.executors import SerialExecutor

    calls = {"n": 0, "limit": 48}  # gen 1: 25 search + 13 tournament batches; then gen 2

    class Crashing(SerialExecutor):
        def map(self, matchups):
            calls["n"] += 1
            if calls["n"] == calls["limit"]:
                raise Crash()
            return super().map(matchups)

    class P:
        @hookimpl
        def register_executors(register):
            register("crashing", Crashing)

    plugins.register_plugin(P, "crashing-plugin")
    try:
        settings = dict(n_gen=3, budget=200, batch_size=8, checkpoint_every=24, archive=archive,
                        fitness=fitness, seed=9)
        reference = content(run(tmp_path, "reference", **settings))
        config = resolve("blotto", overrides=settings)
        store = RunStore.create(tmp_path / "crashed", {"config": config.to_dict()})
        with pytest.raises(Crash):
            Game(config, store, executor="crashing").run()
        # the crash came inside generation 2's search, after some of its checkpoints
        assert store.generation_rows()[-1].phase == "search"
        assert store.load_checkpoint(2)["evaluations"] >= 24
        calls["limit"] = -1
        Game(config, RunStore.open(tmp_path / "crashed"), executor="crashing").run()
        assert content(RunStore.open(tmp_path / "crashed")) == reference
    finally:
        plugins.unregister_plugin("crashing-plugin")


@pytest.fixture
def named_space():
    from game_blotto import Allocations

    class WithStartingAllocation(Allocations):
        def named_genomes(self, side):
            even = np.full(self.fields, 1.0 / self.fields)
            return {"even": [even], "broken": [np.ones(self.fields)]}

    class P:
        @hookimpl
        def register_search_spaces(register):
            register("blotto-named", WithStartingAllocation, options={"fields": 5})

    plugins.register_plugin(P, "named-plugin")
    yield
    plugins.unregister_plugin("named-plugin")


def test_init_tasks_plays_generation_one_against_the_named_genomes(tmp_path, named_space):
    store = run(tmp_path, n_gen=1, n_task=1, init_tasks="even",
                components={"search_space": "blotto-named"})
    assert store.tasks(0) == [0]
    assert store.solution(0).genome == [0.2] * 5
    # the one Red archive faced the even allocation: every elite's duel was against task 0
    assert {e.task for e in store.elites(1)} == {0}
    assert len(store.generation_rows()) == 2


def test_init_tasks_must_name_a_valid_list(tmp_path, named_space):
    from game.config import ConfigError, build

    for name, message in (("nope", "unknown init_tasks 'nope'; choose from: random, broken, even"),
                          ("broken", "init_tasks 'broken' holds an invalid genome")):
        config = resolve("blotto", overrides={"init_tasks": name,
                                              "components": {"search_space": "blotto-named"}})
        with pytest.raises(ConfigError, match=message):
            build(config)


def test_a_per_side_descriptor_gives_each_side_its_own_part(tmp_path):
    # blotto's `allocations` feature is Red's allocation then Blue's: per side, an archive's
    # behaviour is the allocation of the side it holds, bootstrap included
    store = run(tmp_path, n_gen=3, components={"descriptor": "features"},
                descriptor={"names": "allocations", "per_side": True})
    for generation in (1, 2, 3):
        elites = store.elites(generation)
        assert elites
        genomes = store.genomes([e.solution_id for e in elites])
        for e in elites:
            assert e.behaviour.shape == (5,)
            np.testing.assert_allclose(e.behaviour, genomes[e.solution_id], atol=1e-6)
    # the tournament keeps each duel's whole behaviour, both halves
    duel = next(d for d in store.duels(1) if d.valid)
    assert duel.behaviour.shape == (10,)
    from game.config import ConfigError, build

    with pytest.raises(ConfigError, match="margins has an odd length"):
        build(resolve("blotto", overrides={"components": {"descriptor": "features"},
                                           "descriptor": {"names": "margins",
                                                          "per_side": True}}))


def test_select_tasks_diversity_never_reads_fitness():
    # two clusters; under diversity each task is the elite closest to its cluster's centroid:
    # {[0,0],[1,0],[2,0]} has centroid [1,0] (id 1), {[10,10],[10,11],[10,13]} has [10,11.33]
    # (id 4, 0.33 away); the fitnesses make those two the worst, and reversing every fitness
    # changes nothing
    b = [[0, 0], [1, 0], [2, 0], [10, 10], [10, 11], [10, 13]]
    fitness = np.array([0.9, 0.1, 0.8, 0.7, 0.0, 0.6])
    for seed in range(5):
        chosen, messages = select_tasks(_elites(b, fitness), 2, "euclidean", "diversity", seed)
        assert sorted(chosen) == [1, 4] and messages == []
        again, _ = select_tasks(_elites(b, -fitness), 2, "euclidean", "diversity", seed)
        assert again == chosen
        # with fitness (so, mo) the fittest of each cluster: 0 (0.9) and 3 (0.7)
        for mode in ("so", "mo"):
            fittest, _ = select_tasks(_elites(b, fitness), 2, "euclidean", mode, seed)
            assert sorted(fittest) == [0, 3]


def test_select_tasks_diversity_fills_up_by_distance_not_fitness():
    # solution 3 is elite in two archives ([0,0] and [10,0]): the clusters {[0,0]}, {[10,0]}
    # and {[20,0],[20,1],[20,3]} (centroid [20,1.33]) give 3, then nothing new (3 is taken),
    # then 5 (0.33 from its centroid); the one missing task is the remaining elite closest to
    # a centroid: 4 (1.33), not 6 (1.67), however fit 6 is
    b = [[0, 0], [10, 0], [20, 0], [20, 1], [20, 3]]
    sid = [3, 3, 4, 5, 6]
    for fitness in ([0.5, 0.5, 0.1, 0.2, 0.9], [0.5, 0.5, 0.9, 0.2, 0.1]):
        chosen, messages = select_tasks(_elites(b, fitness, sid=sid), 3, "euclidean",
                                        "diversity", 0)
        assert sorted(chosen[:2]) == [3, 5] and chosen[2] == 4
        assert any("1 remaining elites closest to a centroid" in m for m in messages)
    # with fitness the fill-up takes the fittest remaining: 6 (0.9)
    chosen, _ = select_tasks(_elites(b, [0.5, 0.5, 0.1, 0.2, 0.9], sid=sid), 3, "euclidean",
                             "so", 0)
    assert 6 in chosen


@pytest.mark.parametrize("archive", ["cvt", "cvt-data"])
def test_game_cvt_cells_are_made_once_per_run(tmp_path, monkeypatch, archive):
    # game-cvt (archive cvt): every generation's archive gets the run's seed and so the same
    # uniform centroids, whatever behaviours each generation inserts; cvt-data (ours) fits
    # each generation's own
    from game.archives import CVTArchive

    made = []
    setup = CVTArchive._setup

    def spy(self, **options):
        setup(self, **options)
        made.append(self)

    monkeypatch.setattr(CVTArchive, "_setup", spy)
    run(tmp_path, archive=archive, n_gen=3)
    assert len(made) == 3 and len({a.seed for a in made}) == 1
    assert all(a.num_elites for a in made)
    same = [np.array_equal(a.centroids(), made[0].centroids()) for a in made[1:]]
    assert all(same) if archive == "cvt" else not any(same)
