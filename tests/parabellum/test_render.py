"""Frames and descriptors: dots where the units are, behaviours of the declared size."""

import numpy as np
import pytest
from game.model import Matchup
from game_parabellum import Battle, BattleRecord, Handcrafted, MapRenderer, Positions, parse
from game_parabellum.render import COLOURS, GROUND

ATTACKER = ("F(A(attack closest any), A(move toward closest enemy any), "
            "A(move away closest ally any))")


def record(positions, health, types, sides):
    return BattleRecord(np.asarray(positions, np.float16)[None],
                        np.asarray(health, np.uint8)[None], np.asarray(types, np.int8),
                        np.asarray(sides, np.int8))


def test_each_living_unit_is_a_dot_of_its_side_and_type():
    r = MapRenderer(frame_size=100, dot=1)
    rec = record([[10, 90], [50, 50], [80, 20]], [5, 3, 0], [0, 1, 4], [0, 1, 1])
    img = r.render(rec, [0])[0]
    assert img.shape == (100, 100, 3) and img.dtype == np.uint8
    # y points up: a unit at y = 90 m is near the top of the frame
    assert tuple(img[10, 10]) == tuple(COLOURS[0, 0])  # red spearman
    assert tuple(img[50, 50]) == tuple(COLOURS[1, 1])  # blue archer
    assert tuple(img[80, 80]) == tuple(GROUND)  # the dead grenadier is not drawn
    drawn = (img != GROUND).any(-1)
    assert len(r._offsets) == 9 and drawn.sum() == 2 * 9  # two 3 x 3 dots


def test_all_ten_colours_differ():
    flat = [tuple(c) for c in COLOURS.reshape(-1, 3)]
    assert len(set(flat)) == 10 and tuple(GROUND) not in flat


@pytest.fixture(scope="module")
def battle():
    ev = Battle(units=4, steps=30, probes=3, batch=8)
    (o,) = ev.evaluate([Matchup(parse(ATTACKER), parse("A(stand)"), 0)])
    return ev, o


def test_frames_follow_the_battle(battle):
    ev, o = battle
    r = MapRenderer(frame_size=64)
    frames = r.render(o, [0, 15, 30])
    assert frames.shape == (3, 64, 64, 3)
    assert not np.array_equal(frames[0], frames[2])  # units moved and died
    # the trajectory keeps the whole battle, compactly
    assert o.trajectory.positions.shape == (31, 40, 2) and o.trajectory.positions.dtype \
        == np.float16
    assert o.trajectory.health.dtype == np.uint8
    np.testing.assert_allclose(o.trajectory.positions[1:].astype(np.float32),
                               ev.play_raw([(parse(ATTACKER), parse("A(stand)"))], [0])[0][0],
                               atol=0.05)


def test_positions_are_every_unit_at_the_probe_steps_in_map_widths(battle):
    ev, o = battle
    d = Positions()
    d.bind(ev, None)
    b = d.describe([o, o], None)
    assert d.dim == 3 * 40 * 2 and b.shape == (2, d.dim) and b.dtype == np.float32
    assert ev.probe_steps == (10, 20, 30)
    expected = o.trajectory.positions[[10, 20, 30]].astype(np.float32) / 100
    np.testing.assert_allclose(b[0].reshape(3, 40, 2), expected, atol=1e-3)
    assert (b >= 0).all() and (b <= 1).all()
    # the paper's 2560 dimensions for the full battle
    full = Positions()
    full.bind(Battle(), None)
    assert full.dim == 4 * 320 * 2


def test_handcrafted_is_remaining_health_and_time_to_the_end(battle):
    ev, o = battle
    health = o.trajectory.health.astype(float)  # row 0: the start, row t: after step t
    end = int(o.features["end_step"][0])
    # the reference's: each side's mean unit share of its health at the end step, and the time
    d = Handcrafted()
    d.bind(ev, None)
    (b,) = d.describe([o], None)
    share = health[end] / health[0]
    half = share.size // 2
    assert b.tolist() == pytest.approx([share[:half].mean(), end / 30, share[half:].mean(),
                                        end / 30], abs=1e-6)
    assert ((0 <= b) & (b <= 1)).all() and b[1] > 0
    # ours: both sides' remaining health at the end, and the time
    ours = Handcrafted(variant="ours")
    ours.bind(ev, None)
    (b,) = ours.describe([o], None)
    assert b[0] == pytest.approx(health[-1].sum() / health[0].sum(), abs=1e-6)
    assert b[1] == pytest.approx(end / 30)
    assert 0 <= b[0] <= 1 and 0 < b[1] <= 1
    assert ours.describe([], None).shape == (0, 2)


def test_vision_descriptors_get_five_frames_at_steps_20_to_100(parabellum):
    from game.config import build, resolve
    from game.executors import EvaluationJob

    from .conftest import SMALL

    comps = build(resolve("parabellum", overrides={"components": {"descriptor": "pixels"}}))
    assert comps.timesteps == (20, 40, 60, 80, 100)
    small = build(resolve("parabellum", overrides={"components": {"descriptor": "pixels"},
                                                   "domain": SMALL}))
    job = EvaluationJob(small.evaluator, small.renderer, small.timesteps)
    (o,) = job([Matchup(parse(ATTACKER), parse("A(stand)"), 0)])
    assert o.frames.shape == (5, 64, 64, 3)
    np.testing.assert_array_equal(o.frames[-1], small.renderer.render(o, [30])[0])
    (b,) = small.descriptor.describe([o], o.frames[None])
    assert b.shape == (small.descriptor.dim,) and np.isfinite(b).all()
