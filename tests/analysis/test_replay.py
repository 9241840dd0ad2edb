"""``game replay``: a stored duel re-simulated from the run store alone, written as a video."""

import os
import subprocess
import sys

import imageio.v3 as iio
import numpy as np
import pytest
from click.testing import CliRunner
from game import plugins
from game.analysis.replay import Replayer, ReplayError, render_duel, upscale, write_video
from game.cli import cli
from game.store import RunStore
from game.testing import make_run as run_blotto


def make_run(directory, **overrides):
    return run_blotto(directory, "blotto", **{"n_gen": 2, "budget": 150, "batch_size": 16,
                                             **overrides})


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("GAME_LOAD_PLUGINS", "game-blotto")
        plugins.reset()
        directory = tmp_path_factory.mktemp("replay") / "run"
        make_run(directory).close()
        plugins.reset()
    return directory


@pytest.fixture
def store(run_dir):
    s = RunStore.open(run_dir)
    yield s
    s.close()


def last_duels(store):
    g = store.conn.execute("SELECT MAX(generation) FROM tournament").fetchone()[0]
    return store.duels(g)


def test_replaying_gives_the_stored_fitness_of_every_tournament_duel(store):
    replayer = Replayer.from_store(store)
    for g in (1, 2):
        for d in store.duels(g):
            o = replayer.play(d.red_id, d.blue_id)
            assert (o.fitness_red, o.fitness_blue) == (d.fitness_red, d.fitness_blue)


def test_render_duel_is_deterministic_and_has_one_frame_per_step(store):
    d = last_duels(store)[0]
    frames = render_duel(store, d.red_id, d.blue_id)
    again = render_duel(store, d.red_id, d.blue_id)
    assert frames.shape == (10, 64, 64, 3) and frames.dtype == np.uint8  # blotto: 10 steps
    assert np.array_equal(frames, again)
    assert frames.std() > 0  # not a blank image
    some = render_duel(store, d.red_id, d.blue_id, steps=[1, 5, 10])
    assert np.array_equal(some, frames[[0, 4, 9]])


def test_different_duels_look_different(store):
    duels = last_duels(store)
    a = render_duel(store, duels[0].red_id, duels[0].blue_id)
    pair = next(d for d in duels if d.red_id != duels[0].red_id)
    b = render_duel(store, pair.red_id, pair.blue_id)
    assert not np.array_equal(a, b)


def test_replay_needs_nothing_from_the_run_process(run_dir, store, tmp_path):
    """A fresh interpreter, knowing only the directory, writes the same frames."""
    d = last_duels(store)[-1]
    out = tmp_path / "duel.gif"
    env = {**os.environ, "GAME_LOAD_PLUGINS": "game-blotto"}
    done = subprocess.run(
        [sys.executable, "-m", "game", "replay", str(run_dir), "--red", str(d.red_id),
         "--blue", str(d.blue_id), "--out", str(out)],
        capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    assert f"fitness red {d.fitness_red:.4g}, blue {d.fitness_blue:.4g}" in done.stdout
    here = render_duel(store, d.red_id, d.blue_id)
    assert np.array_equal(iio.imread(out, index=None), _merge_repeats(here))


def _merge_repeats(frames):
    """Frames with identical consecutive ones merged (what a GIF keeps)."""
    keep = [0] + [i for i in range(1, len(frames)) if not np.array_equal(frames[i],
                                                                          frames[i - 1])]
    return frames[keep]


def test_gif_has_one_frame_per_step_its_size_and_its_play_time(tmp_path):
    rng = np.random.default_rng(0)
    frames = np.zeros((12, 30, 40, 3), np.uint8)
    for i in range(12):  # distinct frames of few colours (GIF palettes hold 256)
        frames[i, :, : 3 * (i + 1)] = (200, 30, 30)
        frames[i, rng.integers(0, 30), :] = (30, 30, 200)
    path = write_video(frames, tmp_path / "a.gif", fps=5)
    back = iio.imread(path, index=None)
    assert back.shape == (12, 30, 40, 3)
    assert np.array_equal(back, frames)
    durations = [iio.immeta(path, index=i)["duration"] for i in range(12)]
    assert durations == [200] * 12
    assert iio.immeta(path)["loop"] == 0


def test_a_gif_merges_repeated_frames_without_changing_its_play_time(tmp_path):
    frames = np.zeros((6, 8, 8, 3), np.uint8)
    frames[3:] = 255  # steps 4-6 repeat
    path = write_video(frames, tmp_path / "b.gif", fps=10)
    back = iio.imread(path, index=None)
    assert len(back) == 2
    assert sum(iio.immeta(path, index=i)["duration"] for i in range(2)) == 600


def test_mp4_has_every_frame_and_even_size(tmp_path):
    frames = np.zeros((9, 21, 33, 3), np.uint8)
    for i in range(9):
        frames[i, :, : 3 * (i + 1)] = 255
    path = write_video(frames, tmp_path / "a.mp4", fps=12)
    back = iio.imread(path, index=None, plugin="FFMPEG")
    assert back.shape == (9, 22, 34, 3)  # padded to even sizes for yuv420p
    meta = iio.immeta(path, plugin="FFMPEG")
    assert meta["codec"] == "h264" and meta["fps"] == 12
    # lossy, but each frame is the one it was: the white band grows by 3 pixels a frame
    widths = [(f[10, :, 0] > 127).sum() for f in back]
    assert widths == [3 * (i + 1) for i in range(9)]


def test_upscale_enlarges_by_a_whole_factor():
    frames = np.arange(2 * 3 * 4 * 3, dtype=np.uint8).reshape(2, 3, 4, 3)
    big = upscale(frames, 10)
    assert big.shape == (2, 12, 16, 3)  # factor 4: the smaller side (3) reaches 10
    assert np.array_equal(big[:, ::4, ::4], frames)
    assert upscale(frames, 2) is frames


@pytest.mark.parametrize("name", ["x.avi", "x", "x.png"])
def test_unknown_extension_is_refused(tmp_path, name):
    with pytest.raises(ReplayError, match="unknown video extension"):
        write_video(np.zeros((1, 4, 4, 3), np.uint8), tmp_path / name)


def test_bad_frames_and_fps_are_refused(tmp_path):
    with pytest.raises(ReplayError, match=r"\(T, H, W, 3\) uint8"):
        write_video(np.zeros((2, 4, 4), np.uint8), tmp_path / "x.gif")
    with pytest.raises(ReplayError, match="fps must be positive"):
        write_video(np.zeros((2, 4, 4, 3), np.uint8), tmp_path / "x.gif", fps=0)


def test_out_of_range_steps_are_refused(store):
    d = last_duels(store)[0]
    with pytest.raises(ReplayError, match=r"timestep 11 is out of range; duels have steps 1..10"):
        render_duel(store, d.red_id, d.blue_id, steps=[1, 11])


# -- the command ---------------------------------------------------------------------------


def invoke(*args):
    return CliRunner().invoke(cli, ["replay", *(str(a) for a in args)])


def one_error_line(result, *fragments):
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), result.output
    for fragment in fragments:
        assert fragment in lines[0]
    return lines[0]


def test_command_writes_the_video(run_dir, store, tmp_path):
    d = last_duels(store)[0]
    out = tmp_path / "duel.mp4"
    result = invoke(run_dir, "--red", d.red_id, "--blue", d.blue_id, "--out", out,
                    "--fps", 5, "--scale", 3)
    assert result.exit_code == 0, result.output
    assert "10 frames of 192x192 at 5 fps" in result.output
    assert iio.imread(out, index=None, plugin="FFMPEG").shape == (10, 192, 192, 3)


def test_errors_are_one_line(run_dir, store, tmp_path):
    d = last_duels(store)[0]
    red, blue = d.red_id, d.blue_id
    gif = tmp_path / "x.gif"
    one_error_line(invoke(tmp_path / "nothing", "--red", red, "--blue", blue, "--out", gif),
                   "no run found")
    one_error_line(invoke(run_dir, "--red", 10**6, "--blue", blue, "--out", gif),
                   "no solution 1000000")
    one_error_line(invoke(run_dir, "--red", blue, "--blue", blue, "--out", gif),
                   f"solution {blue} is a blue solution", "--blue")
    one_error_line(invoke(run_dir, "--red", red, "--blue", red, "--out", gif),
                   f"solution {red} is a red solution", "--red")
    one_error_line(invoke(run_dir, "--red", red, "--blue", blue, "--out", tmp_path / "x.avi"),
                   "unknown video extension '.avi'", ".gif or .mp4")
    one_error_line(invoke(run_dir, "--red", red, "--blue", blue, "--out",
                          tmp_path / "missing" / "x.gif"), "does not exist")
    assert not gif.exists()


def test_a_domain_without_renderer_says_so(tmp_path):
    directory = tmp_path / "norender"
    s = make_run(directory, n_gen=1, components={"renderer": None})
    d = s.duels(1)[0]
    s.close()
    line = one_error_line(invoke(directory, "--red", d.red_id, "--blue", d.blue_id,
                                 "--out", tmp_path / "x.gif"))
    assert line == ("Error: domain 'blotto' has no renderer, so its duels cannot be replayed "
                    "as video")


def test_a_run_whose_plugin_is_not_installed_says_so(run_dir, store, tmp_path, monkeypatch):
    d = last_duels(store)[0]
    monkeypatch.setenv("GAME_LOAD_PLUGINS", "")
    plugins.reset()
    one_error_line(invoke(run_dir, "--red", d.red_id, "--blue", d.blue_id, "--out",
                          tmp_path / "x.gif"), "blotto")
