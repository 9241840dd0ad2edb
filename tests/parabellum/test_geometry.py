"""The reference code's geometry (``domain.geometry = "reference"``, the default): starting
sectors, radii and the push pass, movement noise, the border rule, cooldowns (REFERENCE.md 1)."""

import numpy as np
import pytest
from game_parabellum import Battle
from game_parabellum import battle as B

from .conftest import parked, play, unit


@pytest.fixture(scope="module")
def ref():
    return Battle(units=1, steps=12, batch=1)


def test_reference_is_the_default_and_near_stays_named():
    assert Battle().geometry == "reference" and Battle(geometry="near").geometry == "near"
    with pytest.raises(ValueError, match="domain.geometry must be one of near, reference"):
        Battle(geometry="far")


def test_the_sides_start_in_the_references_sectors_about_40_m_apart():
    pos = B.start_positions(0, 32, "reference")
    red, blue = pos[:160], pos[160:]
    assert (blue[:, 0] >= 33.25).all() and (blue[:, 0] <= 66.75).all()
    assert (blue[:, 1] >= 10.25).all() and (blue[:, 1] <= 30.75).all()
    assert (red[:, 0] >= 33.25).all() and (red[:, 0] <= 66.75).all()
    assert (red[:, 1] >= 70.25).all() and (red[:, 1] <= 90.75).all()
    gap = red[:, 1].min() - blue[:, 1].max()
    assert 39.5 - 1e-4 <= gap < 41  # at least 70.25 - 30.75
    # every cell offset is in [.25, .75]
    frac = pos - np.floor(pos)
    assert (frac >= 0.25).all() and (frac <= 0.75).all()
    np.testing.assert_array_equal(pos, B.start_positions(0, 32, "reference"))


def test_the_push_pass_by_hand():
    pos = np.array([[0.0, 0.0], [0.5, 0.0], [10.0, 10.0]], np.float32)
    out = B.push_apart(pos, np.array([0.6, 0.3, 0.45], np.float32))
    # (r0 + r1) / d - 1 = 0.9 / 0.5 - 1 = 0.8; dp0 = 0.01 * (-0.5) * 0.8
    np.testing.assert_allclose(out, [[-0.004, 0], [0.504, 0], [10, 10]], atol=1e-6)
    dead = B.push_apart(pos, np.array([0.6, 0.0, 0.45], np.float32))  # a dead unit: radius 0
    np.testing.assert_allclose(dead[:2], [[-0.001, 0], [0.501, 0]], atol=1e-6)


def test_a_move_stops_before_the_first_path_sample_at_the_border():
    pos = np.array([[50.0, 3.0], [50.0, 50.0], [99.0, 50.0]], np.float32)
    step = np.array([[0.0, -6.0], [6.0, 0.0], [2.0, 0.0]], np.float32)
    out = B.border_stop(pos, step)
    # samples every 0.2 m: the 15th is at y = 0, so the unit stops at the 14th, y = 0.2
    np.testing.assert_allclose(out, [[50, 0.2], [56, 50], [99 + 2 * 14 / 30, 50]], atol=1e-5)


def test_every_unit_moves_by_noise_and_attacks_come_every_other_step(ref):
    pos = parked()
    pos[unit("red", "archer")] = [50, 50]
    pos[unit("blue", "spearman")] = [50, 58]
    ps, hs, _ = play(ref, "A(attack closest any)", "A(stand)", pos)
    drift = np.abs(ps[0] - pos)
    assert (drift > 0).any(1).all() and drift.max() < 0.1  # N(0, 0.02^2) per axis
    spear = hs[:, unit("blue", "spearman")]
    # the reference's cooldown: an archer that attacked waits a whole step: 6 hits of 3
    assert spear.tolist() == [21, 21, 18, 18, 15, 15, 12, 12, 9, 9, 6, 6]
