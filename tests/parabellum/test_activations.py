"""Per-atomic activation counts: which action atomic each unit executed at each step, per side
(REFERENCE.md 3), and the core's behavioural complexity over them."""

import math

import numpy as np
import pytest
from game.analysis import measures
from game.model import Matchup
from game_parabellum import atomics as A
from game_parabellum import parse
from game_parabellum.evaluator import MAX_ATOMICS, dense_counts, sparse_counts

from .test_battle import ATTACKER, NO_GRENADES, STAND

MARK = "A(set_target t0 closest ally any)"
#: archers mark the closest ally, everybody else stands: two atomics, 1 : 4
ARCHERS_MARK = f"F(S(C(is_type archer), {MARK}), A(stand))"


def duel(ev, red, blue, positions=None):
    if positions is None:
        (o,) = ev.evaluate([Matchup(parse(red), parse(blue), 0)])
        return o
    ps, hs, acts, start, atoms = ev.play_raw([(parse(red), parse(blue))], [0],
                                             np.asarray(positions, np.float32)[None])
    return ev._outcome(ps[0], hs[0], acts[0], start[0], atoms[0])


def huddles(ev):
    """Each side's units within 3 m of each other, the two sides 80 m apart."""
    half = ev.n_units // 2
    rng = np.random.default_rng(0)
    red = np.stack([rng.uniform(48, 51, half), rng.uniform(88, 91, half)], 1)
    blue = np.stack([rng.uniform(48, 51, half), rng.uniform(8, 11, half)], 1)
    return np.concatenate([red, blue])


def counts(o, side):
    return dense_counts(o.features[f"atomic_ids_{side}"], o.features[f"atomic_counts_{side}"])


def test_a_tree_that_always_runs_one_action_counts_units_times_steps_on_it(full):
    o = duel(full, MARK, STAND, huddles(full))
    per_side = full.n_units // 2 * full.n_steps
    mark = A.IDS[("set_target", ("A", "closest", "friend", "any"))]
    red, blue = counts(o, "red"), counts(o, "blue")
    assert red[mark] == per_side and red.sum() == per_side
    assert blue[A.STAND] == per_side and blue.sum() == per_side
    ids = o.features["atomic_ids_red"]
    assert ids[0] == mark and (ids[1:] == -1).all()
    assert len(o.features["atomic_counts_red"]) == MAX_ATOMICS <= 256  # kept in the run store


def test_two_atomics_give_the_entropy_by_hand(full):
    o = duel(full, ARCHERS_MARK, STAND, huddles(full))
    steps = full.n_steps
    mark = A.IDS[("set_target", ("A", "closest", "friend", "any"))]
    red = counts(o, "red")
    assert red[mark] == full.units * steps and red[A.STAND] == 4 * full.units * steps
    by_hand = -(0.2 * math.log2(0.2) + 0.8 * math.log2(0.8))
    assert measures.entropy(o.features["atomic_counts_red"]) == pytest.approx(by_hand)
    assert measures.entropy(o.features["atomic_counts_blue"]) == 0.0


def test_every_unit_counts_at_every_step_dead_or_alive(full):
    o = duel(full, ATTACKER, NO_GRENADES)
    assert o.features["end_step"][0] < full.n_steps or o.fitness_red > 0  # units died
    assert (o.trajectory.health[-1] == 0).any()
    half = full.n_units // 2
    for side in ("red", "blue"):
        c = counts(o, side)
        assert c.sum() == half * full.n_steps
    red = {A.text(i) for i in np.flatnonzero(counts(o, "red"))}
    assert {"attack closest any", "move toward closest foe any", "stand"} <= red


def test_sparse_counts_round_trip():
    dense = np.zeros(A.N_ACTIONS, np.float32)
    dense[[0, 150, 500]] = [3, 5, 7]
    ids, c = sparse_counts(dense)
    assert ids[:4].tolist() == [0, 150, 500, -1] and c[:4].tolist() == [3, 5, 7, 0]
    np.testing.assert_array_equal(dense_counts(ids, c), dense)
