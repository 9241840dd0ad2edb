"""The archive conformance suite (game.testing.ArchiveConformance) over every registered
archive, and the suite failing, in words, on archives broken the ways it must catch.

The archives come from the plugin registry, loaded as tests/conftest.py loads it
(``GAME_LOAD_PLUGINS=game-blotto`` and the built-ins), at collection: one test class per
archive, so an archive registered tomorrow is tested tomorrow. The broken archives are
registered through a toy plugin and the checks called directly."""

import os

import numpy as np
import pytest
from game import hookimpl, plugins
from game.archives import REJECTED, GrowingArchive, SingleArchive
from game.testing import ArchiveConformance, ArchiveRows, state_from_json, state_to_json

#: what tests/conftest.py loads for every test
LOADED = "game-blotto"
#: what the suite cannot know of a built-in archive
KNOWN = {"single": {"cells_per_task": 1}}


def registered_archives() -> list[str]:
    """The archives of the plugins the tests load, read at collection."""
    before = os.environ.get("GAME_LOAD_PLUGINS")
    os.environ["GAME_LOAD_PLUGINS"] = LOADED
    plugins.reset()
    try:
        return plugins.registry().names("archives")
    finally:
        if before is None:
            os.environ.pop("GAME_LOAD_PLUGINS")
        else:
            os.environ["GAME_LOAD_PLUGINS"] = before
        plugins.reset()


ARCHIVE_NAMES = registered_archives()
for _name in ARCHIVE_NAMES:
    _cls = type(f"TestArchive_{_name.replace('-', '_')}", (ArchiveConformance,),
                {"archive": _name, "plugins": LOADED, **KNOWN.get(_name, {})})
    globals()[_cls.__name__] = _cls


def test_every_registered_archive_has_its_conformance_tests():
    assert set(ARCHIVE_NAMES) >= {"growing", "cvt", "cvt-data", "single"}
    assert plugins.registry().names("archives") == ARCHIVE_NAMES  # what conftest loads
    for name in ARCHIVE_NAMES:
        cls = globals()[f"TestArchive_{name.replace('-', '_')}"]
        assert issubclass(cls, ArchiveConformance) and cls.archive == name


# -- broken archives: the suite must say what is wrong ------------------------------------------

class ReversedBatch(SingleArchive):
    """Inserts a batch of several rows last row first: right for one row at a time only."""

    def _add_rows(self, t, sid, fit, size, beh, status):
        order = np.arange(t.shape[0])[::-1]
        out = np.empty_like(status)
        super()._add_rows(t[order], sid[order], fit[order], size[order], beh[order], out)
        status[order] = out


class ForgetfulLoad(GrowingArchive):
    """load_state drops the elites of the last task."""

    def load_state(self, state):
        super().load_state(state)
        self._occupied[-1] = False


class RejectTouches(SingleArchive):
    """A rejected row still overwrites the elite's size (a change the replay would miss)."""

    def _add_rows(self, t, sid, fit, size, beh, status):
        super()._add_rows(t, sid, fit, size, beh, status)
        for i in np.flatnonzero(status == REJECTED).tolist():
            self._esize[t[i], 0] = size[i]


class AlwaysImproves(SingleArchive):
    """Any newcomer replaces the elite, worse ones included (fitness never read)."""

    def _add_rows(self, t, sid, fit, size, beh, status):
        for i, ti in enumerate(t.tolist()):
            status[i] = 1 if self._occupied[ti, 0] else 2
            self._occupied[ti, 0] = True
            self._esid[ti, 0], self._efit[ti, 0] = sid[i], fit[i]
            self._esize[ti, 0], self._eraw[ti, 0] = size[i], beh[i]


class NoHoleRepair(GrowingArchive):
    """The growing archive without hole repair: an elite can end nearer another centroid."""

    def _setup(self, **options):
        super()._setup(**options)
        # growth measures no pooled elite against the new centroid, so none falls back
        self._dist_pool = lambda pool, u: np.full(pool.shape[0], np.inf, np.float32)


class PickledState(SingleArchive):
    """state() holds a Python object that only pickle could store."""

    def state(self):
        return {**super().state(), "rng": np.array([object()], dtype=object)}

    def load_state(self, state):
        super().load_state({k: v for k, v in state.items() if k != "rng"})


class SharedState(SingleArchive):
    """state() returns the archive's own arrays, which later inserts change."""

    def state(self):
        return {**self._config(), **self._state_arrays()}


class RuleIgnored(SingleArchive):
    """Keeps the best fitness whatever ``fitness=`` asks (always the 'so' rule)."""

    def __init__(self, **kwargs):
        super().__init__(**{**kwargs, "fitness": "so"})


class NoFlush(SingleArchive):
    """An archive of the time before flush() was part of the contract."""

    flush = None


BROKEN = {"reversed-batch": ReversedBatch, "forgetful-load": ForgetfulLoad,
          "reject-touches": RejectTouches, "always-improves": AlwaysImproves,
          "no-hole-repair": NoHoleRepair, "pickled-state": PickledState,
          "shared-state": SharedState, "rule-ignored": RuleIgnored, "no-flush": NoFlush}


@pytest.fixture
def broken():
    class Toy:
        @hookimpl
        def register_archives(register):
            for name, cls in BROKEN.items():
                register(name, cls)

    plugins.register_plugin(Toy, "toy-archives", "game-toy-archives", "0.1")
    yield lambda name: type("Check", (ArchiveConformance,), {"archive": name})()
    plugins.unregister_plugin("toy-archives")


def failure(check, metric="euclidean", fitness="so"):
    with pytest.raises(AssertionError) as e:
        check(metric, fitness)
    return str(e.value)


def test_a_batch_inserted_in_another_order_fails_the_batch_check(broken):
    check = broken("reversed-batch")
    message = failure(check.test_a_batch_gives_what_the_same_rows_give_one_at_a_time)
    assert message.startswith("archive 'reversed-batch' (metric euclidean, fitness so): adding "
                              "240 rows in one batch and one at a time gave different results")
    assert "row 0: status rejected vs new cell" in message
    assert "same result in one batch as one row at a time" in message
    check.test_a_rejected_row_changes_nothing_and_a_stored_one_is_an_elite("euclidean", "so")


def test_a_load_state_that_drops_elites_fails_the_round_trip(broken):
    check = broken("forgetful-load")
    message = failure(check.test_state_is_json_and_a_restored_archive_continues_identically,
                      "cosine", "mo")
    assert message.startswith("archive 'forgetful-load' (metric cosine, fitness mo): state() "
                              "after 30 rows, and the archive restored from it as JSON, gave "
                              "different results")
    assert "state()['occupied'] differs" in message
    assert "elites vs" in message and "only in the second" in message
    check.test_a_batch_gives_what_the_same_rows_give_one_at_a_time("cosine", "mo")


def test_a_rejected_row_that_changes_the_archive_fails(broken):
    check = broken("reject-touches")
    message = failure(check.test_a_rejected_row_changes_nothing_and_a_stored_one_is_an_elite)
    assert message.startswith("archive 'reject-touches' (metric euclidean, fitness so), adding "
                              "240 rows one at a time: ")
    assert "was rejected but changed state()['elite_size']" in message
    message = failure(check.test_a_worse_row_in_a_full_cell_is_rejected_and_changes_nothing)
    assert "a worse row in task 0, cell 0 was rejected but changed state()['elite_size']" \
        in message


def test_an_archive_that_keeps_worse_rows_fails_the_worse_row_check(broken):
    check = broken("always-improves")
    message = failure(check.test_a_worse_row_in_a_full_cell_is_rejected_and_changes_nothing,
                      "cosine", "diversity")
    assert "a worse row in task 0, cell 0 got status improved" in message
    assert "a full cell keeps its better elite" in message


def test_an_archive_that_ignores_the_fitness_rule_fails_the_rule_check(broken):
    check = broken("rule-ignored")
    check.test_the_fitness_rule_decides_who_keeps_a_full_cell("cosine", "so")
    message = failure(check.test_the_fitness_rule_decides_who_keeps_a_full_cell, "cosine", "mo")
    assert message.startswith("archive 'rule-ignored' (metric cosine, fitness mo), adding rows "
                              "to full cells")
    assert "a row of equal fitness and smaller size in task 1, cell 0 (elite fitness" in message
    assert "got status rejected, not improved" in message
    message = failure(check.test_the_fitness_rule_decides_who_keeps_a_full_cell, "euclidean",
                      "diversity")
    assert "a better row in task 0, cell 0 (elite fitness" in message
    assert "got status improved, not rejected" in message
    assert "'diversity' never" in message


def test_a_growing_archive_without_hole_repair_fails_the_cell_check(broken):
    check = broken("no-hole-repair")
    message = failure(check.test_elites_are_inserted_rows_in_their_own_cells)
    assert message.startswith("archive 'no-hole-repair' (metric euclidean, fitness so), the "
                              "elites: ")
    assert "problems with the archive contract:" in message
    assert "from its centroid but at" in message and "nearest its own cell's centroid" in message


def test_a_state_that_needs_pickle_fails(broken):
    check = broken("pickled-state")
    message = failure(check.test_state_is_json_and_a_restored_archive_continues_identically)
    assert ("state()['rng'] is an array of dtype object, which has no JSON form (numbers, "
            "booleans and strings only)") in message
    assert "the run store keeps state as JSON, never as pickles" in message


def test_a_state_that_shares_the_archive_arrays_fails(broken):
    check = broken("shared-state")
    message = failure(check.test_state_is_json_and_a_restored_archive_continues_identically)
    assert "state() changed" in message and "must return copies" in message


def test_an_archive_without_flush_fails_the_contract_check(broken):
    check = broken("no-flush")
    message = failure(check.test_archive_is_made_with_the_core_arguments_and_starts_empty)
    assert message.startswith("archive 'no-flush' (metric euclidean, fitness so) lacks the "
                              "methods ['flush'] of the archive contract")


def test_an_unregistered_archive_is_named_with_the_choices():
    check = type("Check", (ArchiveConformance,), {"archive": "growingg"})()
    message = failure(check.test_archive_is_made_with_the_core_arguments_and_starts_empty)
    assert message.startswith("archive 'growingg' is not registered (plugins '' give: cvt, "
                              "cvt-data, growing, single)")


def test_state_json_is_exact_and_refuses_what_json_cannot_hold():
    state = {"f32": np.array([0.1, np.inf, np.nan], np.float32), "i": np.array(2**62),
             "kind": np.array("cvt-data"), "b": np.zeros((2, 0), bool), "plain": [1, "x"]}
    back = state_from_json(state_to_json(state))
    assert set(back) == set(state)
    for key in ("f32", "i", "kind", "b"):
        assert back[key].dtype == state[key].dtype and back[key].shape == state[key].shape
        np.testing.assert_array_equal(back[key], state[key])
    assert back["plain"] == [1, "x"]
    with pytest.raises(TypeError, match=r"state\(\)\['s'\] holds a set"):
        state_to_json({"s": {1}})


def test_rows_hold_ties_repeats_and_zero_vectors_under_cosine():
    check = ArchiveConformance()
    rows = check.rows("cosine")
    assert isinstance(rows, ArchiveRows) and len(rows) == check.n_rows
    assert len(np.unique(rows.solution_id)) == len(rows)
    assert len(np.unique(rows.behaviour, axis=0)) < len(rows)  # repeats
    assert (~rows.behaviour.any(axis=1)).any()  # a zero vector
    assert (rows.fitness * 4 == np.round(rows.fitness * 4)).all()  # quarters: ties
    assert rows.fitness[-60:].mean() > rows.fitness[:60].mean() + 0.5  # rising
    assert set(np.unique(rows.task)) == {0, 1, 2}


def test_a_generation_inserts_what_its_archive_held_back(tmp_path):
    from game.testing import make_run

    # 30 evaluations, fewer than cvt-data's fit_size (100): only flush() fits the cells and
    # inserts the held rows, at the end of the generation's search
    store = make_run(tmp_path / "run", "blotto", archive="cvt-data", n_gen=1, budget=30,
                     n_init=10)
    try:
        (n,) = store.conn.execute("SELECT COUNT(*) FROM elites WHERE generation = 1").fetchone()
    finally:
        store.close()
    assert n > 0
