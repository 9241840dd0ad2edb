"""What a user of the domain meets: one-line errors for a bad game, the allow-list of module
paths, the renderer's frames, a plugin's own game through register_environment."""

import sys

import numpy as np
import pytest
from game import ConfigError
from game.config import build, resolve

from .conftest import column_policy, play


def _build(**domain):
    return build(resolve("pettingzoo", overrides={"domain": domain}))


@pytest.mark.parametrize("env, words", [
    ("chess", "neither a configuration (connect-four, simple-push) nor a module path"),
    ("pettingzoo.classic.no_such_game_v0", "cannot be imported"),
])
def test_a_bad_game_is_one_line_naming_the_configurations(env, words):
    with pytest.raises(ConfigError) as err:
        _build(env=env)
    text = str(err.value)
    assert "\n" not in text and words in text and "connect-four" in text


def test_a_module_path_outside_the_allow_list_is_never_imported(tmp_path, monkeypatch):
    (tmp_path / "planted").mkdir()
    (tmp_path / "planted" / "__init__.py").write_text("")
    (tmp_path / "planted" / "game_v1.py").write_text(
        "import pathlib; pathlib.Path(__file__).with_name('ran').write_text('1')\n"
        "def env(**kw): raise SystemExit\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(ConfigError, match="nor a module path under pettingzoo. or mpe2."):
        _build(env="planted.game_v1")
    assert "planted.game_v1" not in sys.modules
    assert not (tmp_path / "planted" / "ran").exists()


@pytest.mark.parametrize("kwargs, words", [
    ("{not json", "domain.env_kwargs is not JSON"),
    ("[1, 2]", "must be a JSON object"),
    ('{"render_mode": "human"}', "may not set render_mode"),
    ('{"num_adversaries": 2}', "could not be made"),  # simple_push has no such argument
])
def test_bad_environment_arguments_are_one_line(kwargs, words):
    with pytest.raises(ConfigError) as err:
        _build(env="simple-push", env_kwargs=kwargs)
    assert "\n" not in str(err.value) and words in str(err.value)


def test_prefixes_that_leave_an_agent_out_are_refused():
    with pytest.raises(ConfigError, match=r"agents \['adversary_1'\] are on neither side"):
        _build(env="mpe2.simple_tag_v3", env_kwargs='{"num_adversaries": 2}',
               red="adversary_0", blue="agent_")
    with pytest.raises(ConfigError, match="leave a side without agents"):
        _build(env="simple-push", red="adversary_", blue="nobody")


def test_frames_replay_the_moves_and_stop_at_the_end():
    comps = _build(env="connect-four", sampling="greedy", hidden="8", frame_size=32)
    duel, renderer = comps.evaluator, comps.renderer
    mlp = duel.mlps["red"]
    out = play(duel, column_policy(mlp, 0), column_policy(mlp, 1))  # 7 moves
    frames = renderer.render(out, [1, 2, 7, 20, 42])
    assert frames.shape == (5, 32, 32, 3) and frames.dtype == np.uint8
    assert not np.array_equal(frames[0], frames[1])  # Blue's piece appeared
    # past the end of the game: its final frame
    assert np.array_equal(frames[2], frames[3]) and np.array_equal(frames[3], frames[4])
    # the board's pieces: Red's (reddish) grew from 1 to 4 between moves 1 and 7
    def red_pixels(f):
        return int(((f[..., 0] > 150) & (f[..., 1] < 100) & (f[..., 2] < 100)).sum())
    assert red_pixels(frames[2]) > 3 * red_pixels(frames[0]) > 0


def test_the_default_descriptor_is_the_cheap_features_and_pixels_work_too():
    comps = _build(env="simple-push", max_steps=10, hidden="8")
    assert comps.descriptor.dim == 1 + 2 + 5 + 5  # length, both fitnesses, mean actions
    pixels = build(resolve("pettingzoo", overrides={
        "domain": {"env": "simple-push", "max_steps": 10, "frame_size": 32},
        "components": {"descriptor": "pixels"}}))
    assert pixels.descriptor.n_frames == 5 and pixels.renderer.frame_shape == (32, 32, 3)


def test_a_plugin_adds_its_own_game_in_a_few_lines(game_plugins):
    from game import hookimpl
    from game.plugins import register_plugin
    from game_pettingzoo import Environment, register_environment
    from game_pettingzoo.environments import REGISTERED

    class TicTacToe:
        @hookimpl
        def register_domains(self, register):
            register_environment(register, "tictactoe", Environment(
                module="pettingzoo.classic.tictactoe_v3", max_steps=9))

    game_plugins("game-pettingzoo")
    try:
        register_plugin(TicTacToe(), "tictactoe")
        comps = build(resolve("tictactoe"))
        assert comps.evaluator.game.team == {"red": ("player_1",), "blue": ("player_2",)}
        assert comps.evaluator.n_steps == 9
        space = comps.search_space
        rng = np.random.default_rng(0)
        g = [space.sample(rng, s) for s in ("red", "blue")]
        out = play(comps.evaluator, *g)
        assert out.valid and out.fitness_red + out.fitness_blue == 0
    finally:
        REGISTERED.pop("tictactoe", None)
