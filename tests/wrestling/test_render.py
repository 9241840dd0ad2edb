"""Frames and videos of a duel: shape, the paper's colours, ground, who is where."""

import numpy as np
import pytest
from game.model import Matchup
from game_wrestling import ArenaRenderer, Duel, write_video
from game_wrestling.render import COLOURS, GROUND, WALL

#: a body with every material: rigid, soft and the four actuators
ALL_TYPES = np.array([[0, 0, 0, 0, 0],
                      [0, 0, 0, 0, 0],
                      [0, 0, 0, 0, 0],
                      [1, 2, 3, 4, 0],
                      [0, 5, 6, 0, 0]], dtype=np.int8)


@pytest.fixture
def outcome(twitcher):
    (o,) = Duel().evaluate([Matchup(ALL_TYPES, twitcher, 0)])
    return o


def count(frame, colour):
    return int(np.all(frame == np.asarray(colour, np.uint8), axis=-1).sum())


def test_frames_at_any_timesteps_have_the_declared_shape(outcome):
    renderer = ArenaRenderer()
    frames = renderer.render(outcome, [0, 1, 57, 57, 200])
    assert frames.shape == (5, 224, 224, 3) and frames.dtype == np.uint8
    assert (frames[2] == frames[3]).all()
    assert not (frames[0] == frames[4]).all()  # the robots moved
    assert ArenaRenderer(frame_size=64).render(outcome, [10]).shape == (1, 64, 64, 3)


def test_voxels_have_the_paper_colours_and_the_ground_is_visible(outcome):
    frame = ArenaRenderer().render(outcome, [0])[0]
    for kind in range(1, 7):  # black, grey, orange, royal blue, gold, sky blue
        assert count(frame, COLOURS[kind]) >= 10, kind
    assert tuple(COLOURS[3]) == (255, 165, 0) and tuple(COLOURS[4]) == (65, 105, 225)
    assert (frame[-3:] == GROUND).all()  # the ground band across the bottom
    assert count(frame[:, :5], WALL) > 100 and count(frame[:, -5:], WALL) > 100


def test_red_is_drawn_on_the_left_and_blue_on_the_right(walker, twitcher):
    duel, renderer = Duel(steps=10), ArenaRenderer()
    gold = COLOURS[5]  # the walker has gold voxels, the twitcher none
    for red, blue, side in ((walker, twitcher, "left"), (twitcher, walker, "right")):
        (o,) = duel.evaluate([Matchup(red, blue, 0)])
        frame = renderer.render(o, [0])[0]
        left, right = count(frame[:, :112], gold), count(frame[:, 112:], gold)
        assert (left > 0 and right == 0) if side == "left" else (right > 0 and left == 0)


def test_a_duel_is_written_as_a_gif(outcome, tmp_path):
    iio = pytest.importorskip("imageio.v3")  # the video extra; CI installs it
    path = write_video(outcome, str(tmp_path / "duel.gif"), every=10, frame_size=96)
    frames = iio.imread(path, index=None)
    assert frames.shape[0] == 21  # timesteps 0, 10, ..., 200
    assert frames.shape[1:3] == (96, 96)
