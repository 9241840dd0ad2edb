"""The one-sided baselines of the paper (MTMB-ME, ME) as configurations of the one loop
(``sides = each-once``, :mod:`game.schedule`), observed through the run store."""

import numpy as np
import pytest
from game import hookimpl, plugins
from game.analysis import analyze
from game.analysis.compare import compare
from game.coevolution import Game
from game.config import ConfigError, build, resolve
from game.schedule import Step, default_generations, schedule, side_budget
from game.search import INIT
from game.store import RunStore
from game.testing import run_content as content

GAME_CONFIG = dict(n_gen=4, budget=64, n_task=6, n_cell=5, n_init=12, batch_size=16)


def run(tmp_path, name, presets=(), executor="serial", **core):
    config = resolve("blotto", presets, overrides={**GAME_CONFIG, **core})
    store = RunStore.create(tmp_path / name, {"config": config.to_dict()})
    Game(config, store, executor=executor).run()
    return store


def test_mtmb_me_of_a_game_configuration_spends_its_total_half_per_side(tmp_path):
    store = run(tmp_path, "mtmb", ("mtmb-me",))
    rows = store.generation_rows()
    assert [(r.generation, r.side, r.phase) for r in rows] == [
        (0, "blue", "done"), (1, "red", "done"), (2, "red", "done"), (3, "blue", "done")]
    # exactly the GAME run's n_gen x budget new evaluations, half per side
    assert [r.evaluations for r in rows] == [0, 128, 0, 128]
    assert sum(r.evaluations for r in rows) == 4 * 64
    # no bootstrap: the one-sided generations never see each other
    assert [r.bootstrap for r in rows] == [0, 0, 0, 0]
    # the GAME run of the same configuration spends the same total
    game = run(tmp_path, "game")
    assert sum(r.evaluations for r in game.generation_rows()) == 4 * 64


def test_both_sides_evolve_only_against_random_opponents(tmp_path):
    store = run(tmp_path, "mtmb", ("mtmb-me",), store_all=True, seed=5)
    space = build(resolve("blotto")).search_space
    for generation, side in ((0, "blue"), (2, "red")):
        # the opponents: n_task solutions of the random sampler, with no parents
        tasks = store.tasks(generation)
        assert len(tasks) == 6
        rng = np.random.default_rng(np.random.SeedSequence(5, spawn_key=(generation, INIT)))
        expected = [space.to_json(space.sample(rng, side)) for _ in tasks]
        for sid, genome in zip(tasks, expected, strict=True):
            row = store.solution(sid)
            assert (row.side, row.generation, row.parents) == (side, generation, ())
            assert np.allclose(row.genome, genome)
        assert not store.elites(generation) and store.tournament_count(generation) == 0
    for generation, side, opponents in ((1, "red", 0), (3, "blue", 2)):
        # the evolved side's tasks exist, of its side
        tasks = store.tasks(generation)
        assert tasks and {store.solution(t).side for t in tasks} == {side}
        # every duel of its search and its tournament is against its random opponents
        n_eval = store.conn.execute("SELECT COUNT(*), MAX(task) FROM evaluations WHERE "
                                    "generation = ?", (generation,)).fetchone()
        assert n_eval[0] == 128 and n_eval[1] < 6
        theirs = {d.blue_id if side == "red" else d.red_id for d in store.duels(generation)}
        assert theirs == set(store.tasks(opponents))
    # Blue never met Red's evolved solutions: its generation's duels hold no Red of generation 1
    red_evolved = {sid for (sid,) in store.conn.execute(
        "SELECT id FROM solutions WHERE generation = 1")}
    assert not red_evolved & {d.red_id for d in store.duels(3)}


def test_analyze_rates_both_sides_evolved_generations_not_their_opponents(tmp_path):
    store = run(tmp_path, "mtmb", ("mtmb-me",))
    result = analyze(store)
    assert (result.generations.red, result.generations.blue) == ((1,), (3,))
    assert set(result.elo.red) == {1} and set(result.elo.blue) == {3}
    assert np.isfinite(result.elo.red[1]) and np.isfinite(result.elo.blue[3])
    rated = set(result.ratings)
    assert rated == set(store.tasks(1)) | set(store.tasks(3))
    assert not rated & (set(store.tasks(0)) | set(store.tasks(2)))


@pytest.fixture
def named_space():
    from game_blotto import Allocations

    class WithStartingAllocation(Allocations):
        def named_genomes(self, side):
            # each side's own fixed allocation, told apart by side
            first = 0.6 if side == "red" else 0.2
            rest = (1.0 - first) / (self.fields - 1)
            return {"fixed": [np.array([first] + [rest] * (self.fields - 1))]}

    class P:
        @hookimpl
        def register_search_spaces(register):
            register("blotto-fixed", WithStartingAllocation, options={"fields": 5})

    plugins.register_plugin(P, "fixed-plugin")
    yield
    plugins.unregister_plugin("fixed-plugin")


def test_me_evolves_each_side_once_against_the_other_sides_fixed_opponent(tmp_path,
                                                                          named_space):
    # the paper's ME: one task (the GAME configuration's n_task gives way)
    store = run(tmp_path, "me", ("me",), n_task=1, init_tasks="fixed",
                components={"search_space": "blotto-fixed"})
    rows = store.generation_rows()
    assert [(r.side, r.evaluations) for r in rows] == [
        ("blue", 0), ("red", 128), ("red", 0), ("blue", 128)]
    # one task per side: the other side's named genome
    (blue_fixed,), (red_fixed,) = store.tasks(0), store.tasks(2)
    assert store.solution(blue_fixed).genome[0] == pytest.approx(0.2)
    assert store.solution(red_fixed).genome[0] == pytest.approx(0.6)
    assert store.solution(red_fixed).side == "red"
    # both sides evolved: one archive each (task 0, the fixed opponent), one task chosen
    for generation, side in ((1, "red"), (3, "blue")):
        assert {e.task for e in store.elites(generation)} == {0}
        assert len(store.tasks(generation)) == 1
        assert store.solution(store.tasks(generation)[0]).side == side
    assert {d.blue_id for d in store.duels(1)} == {blue_fixed}
    assert {d.red_id for d in store.duels(3)} == {red_fixed}


def test_compare_takes_game_mtmb_me_and_me_runs_of_one_match_up(tmp_path):
    stores = [run(tmp_path, "game"), run(tmp_path, "mtmb", ("mtmb-me",)),
              run(tmp_path, "me", ("me",), n_task=1)]
    result = compare(stores, ["game", "mtmb-me", "me"], top=3)
    assert [row.run for row in result.table] == ["game", "mtmb-me", "me"]
    assert len(result.variants) == 3
    # each run brings its evolved sides' best: 3 + 3 per side, ME one per side
    assert [len(v) for v in result.elo.values()] == [6, 6, 2]


def test_an_interrupted_each_once_run_resumes_exactly(tmp_path):
    from game.executors import SerialExecutor

    class Crash(Exception):
        pass

    calls = {"n": 0, "limit": 0}

    class Crashing(SerialExecutor):
        def map(self, matchups):
            calls["n"] += 1
            if calls["n"] == calls["limit"]:
                raise Crash()
            return super().map(matchups)

    class P:
        @hookimpl
        def register_executors(register):
            register("crashing-once", Crashing)

    settings = dict(checkpoint_every=32, seed=3)
    reference = content(run(tmp_path, "reference", ("mtmb-me",), **settings))
    plugins.register_plugin(P, "crashing-once-plugin")
    try:
        config = resolve("blotto", ["mtmb-me"], overrides={**GAME_CONFIG, **settings})
        # executor calls: gen 1's search 1-8, its tournament 9-11 (36 duels, 16 a batch), then
        # (gen 2's opponents written) gen 3's search 12-19 and its tournament 20-22
        for limit, phase in ((5, (1, "search")), (10, (1, "tournament")), (12, (3, "search")),
                             (15, (3, "search")), (21, (3, "tournament"))):
            calls.update(n=0, limit=limit)
            directory = tmp_path / f"crashed-{limit}"
            store = RunStore.create(directory, {"config": config.to_dict()})
            with pytest.raises(Crash):
                Game(config, store, executor="crashing-once").run()
            last = store.generation_rows()[-1]
            assert (last.generation, last.phase) == phase
            calls["limit"] = -1
            Game(config, RunStore.open(directory), executor="crashing-once").run()
            assert content(RunStore.open(directory)) == reference
    finally:
        plugins.unregister_plugin("crashing-once-plugin")


def test_the_red_and_blue_halves_run_alone(tmp_path):
    both = content(run(tmp_path, "both", ("mtmb-me",), seed=2))
    red = run(tmp_path, "red", sides="red", seed=2)
    assert [(r.side, r.evaluations) for r in red.generation_rows()] == [
        ("blue", 0), ("red", 128)]
    # the same seeds: the Red run is the Red half of the each-once run
    mine = content(red)
    assert mine["tournament"] == both["tournament"][:len(mine["tournament"])]
    assert mine["elites"] == [e for e in both["elites"] if e[0] == 1]
    blue = run(tmp_path, "blue", sides="blue")
    assert [(r.side, r.evaluations) for r in blue.generation_rows()] == [
        ("red", 0), ("blue", 128)]
    # one evolved side: its analysis also takes the opponents it was evolved against
    generations = analyze(blue).generations
    assert (generations.red, generations.blue) == ((0,), (1,))


def test_the_schedule_of_each_setting():
    base = {"n_gen": 3, "budget": 5, "bootstrap": True}
    assert schedule({**base, "sides": "alternate"}) == [
        Step(0, "blue", False), Step(1, "red", True, 5, False), Step(2, "blue", True, 5, True),
        Step(3, "red", True, 5, True)]
    # n_gen x budget // 2 per side: 3 x 5 = 15 gives 7 each (one evaluation left out)
    assert side_budget(base) == 7
    assert schedule({**base, "sides": "each-once"}) == [
        Step(0, "blue", False), Step(1, "red", True, 7), Step(2, "red", False),
        Step(3, "blue", True, 7)]
    assert side_budget({"n_gen": 1, "budget": 1}) == 1
    assert default_generations({**base, "sides": "each-once"}) == [1, 3]
    assert default_generations({**base, "n_gen": 1, "sides": "alternate"}) == [0, 1]
    assert default_generations({**base, "sides": "alternate"}) == [1, 2, 3]


def test_the_presets_mean_the_papers_baselines():
    game = resolve("blotto", overrides=GAME_CONFIG)
    mtmb = resolve("blotto", ["mtmb-me"], overrides=GAME_CONFIG)
    me = resolve("blotto", ["me"], overrides={**GAME_CONFIG, "n_task": 1})
    assert game.sides == "alternate"
    assert (mtmb.sides, mtmb.n_gen, mtmb.budget, mtmb.n_task) == ("each-once", 4, 64, 6)
    assert (me.sides, me.n_task) == ("each-once", 1)
    assert resolve("blotto", ["me"]).n_task == 1
    with pytest.raises(ConfigError, match="sides.*alternate, each-once, red, blue"):
        resolve("blotto", sets={"sides": "one"})
