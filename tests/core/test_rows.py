"""Rows cross the run store's boundary as the frozen classes of ``game.rows`` (issue #14): every
read returns them with the stored values, every write takes them and refuses anything else."""

import ast
import json
import sqlite3
from pathlib import Path

import attrs
import numpy as np
import pytest
from game import rows as rows_module
from game.analysis.replay import Replayer
from game.components import archive_dim
from game.config import build, resolve
from game.model import canonical_json, digest
from game.rows import (
    DuelRow,
    EliteRow,
    EvaluationRow,
    EventRow,
    GenerationRow,
    InsertRow,
    SolutionRow,
)
from game.search import GenerationSearch
from game.store import RunStore
from game.testing import make_run

#: 3 tasks, 2 cells, 24 evaluations per generation: generation 1 (Red) meets generation 0's
#: 3 random Blue tasks, so its tournament is 3 x 3 duels, as is generation 2's
SETTINGS = {"n_gen": 2, "n_task": 3, "n_cell": 2, "budget": 24, "n_init": 4, "batch_size": 8,
            "seed": 3}
ROW_CLASSES = (SolutionRow, GenerationRow, EliteRow, InsertRow, EvaluationRow, DuelRow, EventRow)


@pytest.fixture
def run(tmp_path):
    store = make_run(tmp_path / "run", "blotto", **SETTINGS)
    yield store
    store.close()


def raw(store, sql, *params):
    """What the table holds, read past the store (its own connection, plain sqlite3)."""
    conn = sqlite3.connect(store.path)
    try:
        return conn.execute(sql, params).fetchall()
    finally:
        conn.close()


def dims():
    descriptor = build(resolve("blotto", overrides=SETTINGS)).descriptor
    return descriptor.dim, archive_dim(descriptor)


# -- reads of a real run ---------------------------------------------------------------------

def test_generation_rows_are_typed_with_each_generations_values(run):
    rows = run.generation_rows()
    assert all(type(r) is GenerationRow for r in rows)
    assert [(r.generation, r.side, r.phase) for r in rows] == [
        (0, "blue", "done"), (1, "red", "done"), (2, "blue", "done")]
    assert [r.evaluations for r in rows] == [0, 24, 24]
    assert rows[0].summary == {} and rows[0].timings == {}
    for r in rows[1:]:
        assert r.summary["num_elites"] == len(run.elites(r.generation)) > 0
        assert r.invalid == sum(r.summary["invalid_reasons"].values())
        assert r.timings["search"] > 0 and r.timings["tournament"] > 0
    assert rows[1].bootstrap == 0 and rows[2].bootstrap > 0  # no tournament before generation 1


def test_elites_hold_the_stored_columns_and_fitness_a_replay_gives(run):
    _, dim = dims()
    replayer = Replayer.from_store(run)
    for g, side in ((1, "red"), (2, "blue")):
        elites = run.elites(g)
        stored = raw(run, "SELECT task, cell, solution_id, fitness, size, behaviour FROM elites"
                          " WHERE generation = ? ORDER BY task, cell", g)
        assert len(elites) == len(stored) > 0
        opponents = run.tasks(g - 1)
        for e, (task, cell, sid, fitness, size, blob) in zip(elites, stored, strict=True):
            assert type(e) is EliteRow
            assert (e.generation, e.task, e.cell, e.solution_id, e.fitness, e.size) == (
                g, task, cell, sid, fitness, size)
            assert e.behaviour.dtype == np.float32 and e.behaviour.shape == (dim,)
            assert e.behaviour.tobytes() == blob
            # the elite's fitness is its duel against its task, played again
            red, blue = (sid, opponents[task]) if side == "red" else (opponents[task], sid)
            assert replayer.play(red, blue).fitness(side) == e.fitness
            assert run.solution(sid).size == e.size


def test_duels_hold_the_tournament_and_behaviours_of_the_descriptors_dim(run):
    dim, _ = dims()
    for g in (1, 2):
        duels = run.duels(g)
        new, previous = run.tasks(g), run.tasks(g - 1)
        assert len(duels) == len(new) * len(previous) == 9
        stored = raw(run, "SELECT red_id, blue_id, fitness_red, fitness_blue, valid, reason,"
                          " features, behaviour FROM tournament WHERE generation = ? ORDER BY idx",
                     g)
        for d, (red, blue, f_red, f_blue, valid, reason, features, blob) in zip(
                duels, stored, strict=True):
            assert type(d) is DuelRow
            assert (d.red_id, d.blue_id, d.fitness_red, d.fitness_blue, d.reason) == (
                red, blue, f_red, f_blue, reason)
            assert d.valid is bool(valid) and d.valid  # blotto's duels are all valid
            assert d.features == json.loads(features) and isinstance(d.features, dict)
            assert d.behaviour.dtype == np.float32 and d.behaviour.shape == (dim,)
            assert d.behaviour.tobytes() == blob
        mine = {(d.red_id, d.blue_id) if g == 1 else (d.blue_id, d.red_id) for d in duels}
        assert mine == {(a, b) for a in new for b in previous}
    assert run.duels(9) == []


def test_a_solution_is_one_row_with_its_genome_decoded(run):
    # a varied elite of generation 2 (elites there may also be generation 0's, bootstrapped)
    sid = max(e.solution_id for e in run.elites(2))
    s = run.solution(sid)
    (stored,) = raw(run, "SELECT id, side, generation, genome, parents, size, digest"
                         " FROM solutions WHERE id = ?", sid)
    assert type(s) is SolutionRow
    assert (s.id, s.side, s.generation, s.size, s.digest) == (
        sid, "blue", 2, stored[5], stored[6])
    assert len(s.parents) == 2  # blotto's variation has two parents
    assert s.genome == json.loads(stored[3]) and canonical_json(s.genome) == stored[3]
    assert s.digest == digest(s.genome)
    assert isinstance(s.parents, tuple) and list(s.parents) == json.loads(stored[4])
    assert all(run.solution(p) is not None for p in s.parents)
    origin = run.solution(run.tasks(0)[0])
    assert (origin.side, origin.generation, origin.parents) == ("blue", 0, ())
    assert run.solution(10**9) is None


def test_events_are_typed_log_lines_in_order(run):
    events = run.events()
    assert all(type(e) is EventRow for e in events)
    stored = raw(run, "SELECT generation, message FROM events ORDER BY id")
    assert [(e.generation, e.message) for e in events] == stored
    run.log(None, "a line about the whole run")
    assert run.events()[-1] == EventRow(None, "a line about the whole run")


def test_inserts_of_a_search_in_progress_are_the_replay_log(tmp_path, monkeypatch):
    # stop the run where a killed one stops: generation 1's search checkpointed, not finished
    def killed(self, *args):
        raise KeyboardInterrupt

    monkeypatch.setattr(GenerationSearch, "finish", killed)
    with pytest.raises(KeyboardInterrupt):
        make_run(tmp_path / "run", "blotto", checkpoint_every=8, **SETTINGS)
    store = RunStore.open(tmp_path / "run", mode="read")
    try:
        inserts = store.inserts(1)
        _, dim = dims()
        # checkpoints after 8 and 16 of the 24 evaluations; the first 4 are random, into empty
        # archives of 2 cells: at least the first insert of each archive is accepted
        assert len(inserts) >= 3
        assert [r.seq for r in inserts] == list(range(len(inserts)))
        stored = raw(store, "SELECT task, solution_id, fitness, size, behaviour FROM inserts"
                            " WHERE generation = 1 ORDER BY seq")
        replayer = Replayer.from_store(store)
        for r, (task, sid, fitness, size, blob) in zip(inserts, stored, strict=True):
            assert type(r) is InsertRow and r.generation == 1
            assert (r.task, r.solution_id, r.fitness, r.size) == (task, sid, fitness, size)
            assert r.behaviour.shape == (dim,) and r.behaviour.tobytes() == blob
            assert replayer.play(sid, store.tasks(0)[task]).fitness_red == r.fitness
        assert store.inserts(2) == []
    finally:
        store.close()


# -- writes ------------------------------------------------------------------------------------

STATE = {"rng": np.random.default_rng(0).bit_generator.state, "evaluations": 0, "next_id": 3,
         "inserts": 0, "invalid": 0, "bootstrap": 0, "invalid_reasons": {}, "timings": {}}


def blank(tmp_path):
    """A store with generation 0's two Blue tasks and generation 1 started."""
    store = RunStore.create(tmp_path / "run", {"config": {"plugin": "blotto"}})
    store.initial_tasks("blue", [SolutionRow(0, "blue", 0, [0.5, 0.5], (), 2.0, "a"),
                                 SolutionRow(1, "blue", 0, [1.0, 0.0], (), 2.0, "b")], [0, 1], 2)
    return store


def test_written_rows_read_back_equal_and_fill_the_schemas_columns(tmp_path):
    store = blank(tmp_path)
    b = np.array([0.25, -1.5], dtype=np.float32)
    first = InsertRow(1, 0, 1, 2, 0.75, 3.0, b)
    store.begin_generation(1, "red", STATE, [first])
    red = SolutionRow(2, "red", 1, {"x": [1, 2]}, (0, 1), 3.0, "c")
    evaluation = EvaluationRow(1, 2, 1, 0.75, True, "", 2)
    store.checkpoint(1, {**STATE, "evaluations": 1, "inserts": 1}, [red], [evaluation],
                     [InsertRow(1, 1, 0, 2, 0.5, 3.0, b * 2)])
    assert store.inserts(1) == [first, InsertRow(1, 1, 0, 2, 0.5, 3.0, b * 2)]
    assert store.solution(2) == red
    assert raw(store, "SELECT * FROM solutions WHERE id = 2") == [
        (2, "red", 1, '{"x":[1,2]}', "[0, 1]", 3.0, "c")]
    assert raw(store, "SELECT * FROM evaluations") == [(1, 2, 1, 0.75, 1, "", 2)]
    elite = EliteRow(1, 1, 0, 2, 0.75, 3.0, b)
    store.end_search(1, elites=[elite], tasks=[2], solutions=[], evaluations=[],
                     counters={"evaluations": 1, "invalid": 0, "bootstrap": 0, "summary": {},
                               "timings": {}}, next_id=3)
    assert store.elites(1) == [elite] and store.inserts(1) == []
    features = {"margin": [0.0, 1.0], "fields": 2}  # stored with sorted keys, as before
    duels = [DuelRow(2, 0, 0.5, 0.5, True, "", features, np.arange(4, dtype="f4")),
             DuelRow(2, 1, 0.0, 0.0, False, "blew up", {}, None)]
    store.add_duels(1, duels[:1], start=0)
    store.add_duels(1, duels[1:], start=1)
    assert store.duels(1) == duels
    assert raw(store, "SELECT idx, valid, features, behaviour IS NULL FROM tournament") == [
        (0, 1, '{"fields": 2, "margin": [0.0, 1.0]}', 0), (1, 0, "{}", 1)]
    assert [r.phase for r in store.generation_rows()] == ["done", "tournament"]
    store.close()


@pytest.mark.parametrize("call", ["initial_tasks", "begin_generation", "checkpoint-solutions",
                                  "checkpoint-evaluations", "checkpoint-inserts",
                                  "end_search-elites", "end_search-solutions", "add_duels"])
def test_a_writer_given_a_tuple_fails_in_one_line_and_writes_nothing(tmp_path, call):
    store = blank(tmp_path)
    if call != "begin_generation":
        store.begin_generation(1, "red", STATE, [])
    before = {t: raw(store, f"SELECT * FROM {t}") for t in (
        "solutions", "generations", "inserts", "evaluations", "elites", "tournament", "tasks")}
    old = (2, "red", 1, "[]", "[]", 1.0, "d")  # a solutions row as written before typed rows
    counters = {"evaluations": 0, "invalid": 0, "bootstrap": 0, "summary": {}, "timings": {}}
    write, wanted = {
        "initial_tasks": (lambda: store.initial_tasks("red", [old], [2], 3, generation=1),
                          "SolutionRow"),
        "begin_generation": (lambda: store.begin_generation(1, "red", STATE, [old]), "InsertRow"),
        "checkpoint-solutions": (lambda: store.checkpoint(1, STATE, [old]), "SolutionRow"),
        "checkpoint-evaluations": (lambda: store.checkpoint(1, STATE, [], [old]),
                                   "EvaluationRow"),
        "checkpoint-inserts": (lambda: store.checkpoint(1, STATE, [], [], [old]), "InsertRow"),
        "end_search-elites": (lambda: store.end_search(1, elites=[old], tasks=[], solutions=[],
                                                       evaluations=[], counters=counters,
                                                       next_id=3), "EliteRow"),
        "end_search-solutions": (lambda: store.end_search(1, elites=[], tasks=[],
                                                          solutions=[old], evaluations=[],
                                                          counters=counters, next_id=3),
                                 "SolutionRow"),
        "add_duels": (lambda: store.add_duels(1, [old], start=0), "DuelRow"),
    }[call]
    name = call.split("-")[0]
    with pytest.raises(TypeError) as info:
        write()
    assert str(info.value) == f"RunStore.{name} takes {wanted} rows (game.rows), not tuple"
    assert {t: raw(store, f"SELECT * FROM {t}") for t in before} == before
    store.close()


def test_a_row_of_another_generation_is_refused(tmp_path):
    store = blank(tmp_path)
    b = np.zeros(2, np.float32)
    with pytest.raises(ValueError, match="begin_generation of generation 1 was given a "
                                         "InsertRow of generation 2"):
        store.begin_generation(1, "red", STATE, [InsertRow(2, 0, 0, 0, 0.0, 1.0, b)])
    store.begin_generation(1, "red", STATE, [])
    with pytest.raises(ValueError, match="given a EliteRow of generation 0"):
        store.end_search(1, elites=[EliteRow(0, 0, 0, 0, 0.0, 1.0, b)], tasks=[], solutions=[],
                         evaluations=[], counters={}, next_id=3)
    assert store.generation_rows()[1].phase == "search"
    store.close()


# -- the classes ---------------------------------------------------------------------------------

def example(cls):
    b = np.ones(3, np.float32)
    return {
        SolutionRow: SolutionRow(1, "red", 1, [0.5], (0,), 1.0, "d"),
        GenerationRow: GenerationRow(1, "red", "done", 10, 0, 0, {}, {}),
        EliteRow: EliteRow(1, 0, 0, 1, 0.5, 1.0, b),
        InsertRow: InsertRow(1, 0, 0, 1, 0.5, 1.0, b),
        EvaluationRow: EvaluationRow(1, 1, 0, 0.5, True, "", 2),
        DuelRow: DuelRow(1, 0, 0.5, 0.5, True, "", {}, b),
        EventRow: EventRow(1, "hello"),
    }[cls]


@pytest.mark.parametrize("cls", ROW_CLASSES, ids=lambda c: c.__name__)
def test_rows_are_frozen(cls):
    row = example(cls)
    field = attrs.fields(cls)[0].name
    with pytest.raises(attrs.exceptions.FrozenInstanceError):
        setattr(row, field, 99)


@pytest.mark.parametrize("cls", ROW_CLASSES, ids=lambda c: c.__name__)
def test_each_class_names_its_table_and_documents_every_field(cls):
    doc = cls.__doc__
    table = {SolutionRow: "solutions", GenerationRow: "generations", EliteRow: "elites",
             InsertRow: "inserts", EvaluationRow: "evaluations", DuelRow: "tournament",
             EventRow: "events"}[cls]
    assert f"table ``{table}``" in doc or f"tables ``{table}``" in doc
    for field in attrs.fields(cls):
        assert f"\n        {field.name}: " in doc, f"{cls.__name__}.{field.name} is undocumented"
    assert set(rows_module.__all__) == {c.__name__ for c in ROW_CLASSES}


def test_behaviours_compare_by_value():
    a = EliteRow(1, 0, 0, 1, 0.5, 1.0, np.array([1, 2], np.float32))
    assert a == EliteRow(1, 0, 0, 1, 0.5, 1.0, np.array([1, 2], np.float32))
    assert a != EliteRow(1, 0, 0, 1, 0.5, 1.0, np.array([1, 3], np.float32))
    invalid = DuelRow(1, 0, 0.0, 0.0, False, "x", {}, None)
    assert invalid == DuelRow(1, 0, 0.0, 0.0, False, "x", {}, None)
    assert invalid != DuelRow(1, 0, 0.0, 0.0, False, "x", {}, np.zeros(2, np.float32))


def test_the_rows_module_is_a_leaf():
    tree = ast.parse(Path(rows_module.__file__).read_text())
    imported = {node.module if isinstance(node, ast.ImportFrom) else alias.name
                for node in ast.walk(tree) if isinstance(node, ast.Import | ast.ImportFrom)
                for alias in node.names}
    assert imported <= {"__future__", "typing", "attrs", "numpy", "model"}
