"""The adapter's duels on hand-checkable games: Connect Four's rules, legal-action masking,
the documented reward-to-fitness mappings, teams, invalid outcomes, one batched network call
per step."""

import numpy as np
import pytest
from game import Matchup
from game.neural import MLP
from game_pettingzoo import Duel, Environment, policies, red_score
from game_pettingzoo.environments import REGISTERED

from .conftest import column_policy, play


@pytest.fixture(scope="module")
def connect_four():
    # greedy: the hand-checked lines below need the best legal logit every move
    return Duel(env="connect-four", sampling="greedy", hidden="8")


def test_column_zero_beats_column_one_on_its_fourth_move(connect_four):
    mlp = connect_four.mlps["red"]
    out = play(connect_four, column_policy(mlp, 0), column_policy(mlp, 1))
    # R c0, B c1, R c0, B c1, R c0, B c1, R c0: four of Red's in column 0 at move 7
    assert out.valid
    # docs: the reward (+1 / -1) times 1 - moves / 84
    assert out.fitness_red == pytest.approx(1 - 7 / 84)
    assert out.fitness_blue == pytest.approx(-(1 - 7 / 84))
    assert out.features["length"][0] == pytest.approx(7 / 42)
    assert list(out.trajectory["actions"]) == [0, 1] * 3 + [0]
    assert red_score(out.fitness_red, out.fitness_blue) == pytest.approx(0.5 + (1 - 7 / 84) / 2)
    # Red played column 0 four times, Blue column 1 three times: each side's shares
    np.testing.assert_allclose(out.features["actions"],
                               [1, 0, 0, 0, 0, 0, 0] + [0, 1, 0, 0, 0, 0, 0])


def test_a_full_column_falls_to_the_lowest_legal_one_on_tied_logits(connect_four):
    mlp = connect_four.mlps["red"]
    both = column_policy(mlp, 3)  # column 3's logit 1, every other 0
    out = play(connect_four, both, both)
    # column 3 fills R B R B R B; then the tied columns go lowest first, 0, 1, 2, each
    # started by Red (moves 7, 13, 19): Red's bottom row 0-1-2-3 at move 19
    assert list(out.trajectory["actions"]) == [3] * 6 + [0] * 6 + [1] * 6 + [2]
    assert out.fitness_red == pytest.approx(1 - 19 / 84) and out.fitness_blue < 0


def test_masking_never_plays_a_full_column(connect_four):
    mlp = connect_four.mlps["red"]
    prefs = np.zeros(mlp.n_params, dtype=np.float32)
    prefs[-7:] = [6, 5, 4, 3, 2, 1, 0]  # both prefer column 0, then 1, then 2 ...
    out = play(connect_four, prefs, prefs)
    # columns fill in turn, each R B R B R B from the bottom (no four: verticals alternate,
    # three columns hold no horizontal or diagonal four); move 19 is Red's bottom of column
    # 3: R R R R along the bottom row
    assert list(out.trajectory["actions"]) == [0] * 6 + [1] * 6 + [2] * 6 + [3]
    assert out.fitness_red == pytest.approx(1 - 19 / 84)
    assert out.fitness_blue == pytest.approx(-(1 - 19 / 84))
    np.testing.assert_allclose(out.features["actions"][:7], np.array([3, 3, 3, 1, 0, 0, 0]) / 10)
    np.testing.assert_allclose(out.features["actions"][7:], np.array([3, 3, 3, 0, 0, 0, 0]) / 9)


def test_the_episode_cap_ends_a_game_as_a_draw():
    duel = Duel(env="connect-four", sampling="greedy", hidden="8", max_steps=6)
    mlp = duel.mlps["red"]
    out = play(duel, column_policy(mlp, 0), column_policy(mlp, 1))  # Red would win at move 7
    assert (out.fitness_red, out.fitness_blue) == (0.0, 0.0)
    assert out.features["length"][0] == 1.0
    assert duel.n_steps == 6
    assert red_score(0.0, 0.0) == 0.5


def test_connect_four_samples_its_moves_by_default_and_they_stay_legal():
    duel = Duel(env="connect-four", hidden="8")  # domain.sampling = auto: connect-four's
    space = policies(env="connect-four", hidden="8")
    g = space.sample(np.random.default_rng(0), "red")
    outs = duel.evaluate([Matchup(g, g, s) for s in range(12)])
    assert all(o.valid and o.fitness_red + o.fitness_blue == 0 for o in outs)
    assert len({tuple(o.trajectory["actions"]) for o in outs}) > 1  # the draws differ
    greedy = Duel(env="connect-four", hidden="8", sampling="greedy")
    lines = {tuple(o.trajectory["actions"]) for o in
             greedy.evaluate([Matchup(g, g, s) for s in range(4)])}
    assert len(lines) == 1  # one fixed line whatever the seed


def test_one_network_call_per_side_to_move_and_step(monkeypatch, connect_four):
    calls = []
    real = MLP.forward

    def counting(self, flat, obs, xp=np):
        calls.append(flat.shape[0])
        return real(self, flat, obs, xp)

    monkeypatch.setattr(MLP, "forward", counting)
    space = policies(env="connect-four", hidden="8")
    rng = np.random.default_rng(1)
    matchups = [Matchup(space.sample(rng, "red"), space.sample(rng, "blue"), s)
                for s in range(16)]
    outs = connect_four.evaluate(matchups)
    longest = max(len(o.trajectory["actions"]) for o in outs)
    # turns alternate in every game alike: each lockstep step is one side's, one call
    assert len(calls) == longest
    assert calls[0] == 16  # the whole batch in the first call


def _idle(mlp) -> np.ndarray:
    """A linear policy whose action is 0 on every component (tanh(-30) = -1: the low
    bound): no force, the agent stays where the reset put it."""
    g = np.zeros(mlp.n_params, np.float32)
    g[-mlp.layers[-1][1]:] = -30
    return g


def test_simple_push_fitness_is_each_sides_mean_reward_per_cycle():
    steps = 10
    duel = Duel(env="simple-push", max_steps=steps, hidden="")
    env = duel.game.make()
    for seed in range(3):
        out = play(duel, _idle(duel.mlps["red"]), _idle(duel.mlps["blue"]), seed)
        env.reset(seed=seed)
        world = env.unwrapped.world
        adversary, agent = world.agents  # simple_push: adversary_0, agent_0
        goal = agent.goal_a.state.p_pos
        # docs: Blue's reward is minus its distance to the goal, Red's Blue's distance to the
        # goal minus its own; nobody moves, so every cycle's rewards are the reset's
        d_goal = float(np.linalg.norm(agent.state.p_pos - goal))
        d_red = float(np.linalg.norm(adversary.state.p_pos - goal))
        assert out.fitness_blue == pytest.approx(-d_goal, abs=1e-6)
        assert out.fitness_red == pytest.approx(d_goal - d_red, abs=1e-6)
        assert red_score(out.fitness_red, out.fitness_blue) == pytest.approx(
            min(1, max(0, 0.5 + (2 * d_goal - d_red) / 4)), abs=1e-6)
        assert out.features["length"][0] == 1.0


def _bare_returns(env, red_action, blue_action, seed, steps):
    """Summed rewards per agent of the bare parallel loop with constant actions."""
    env.reset(seed=seed)
    total = dict.fromkeys(env.possible_agents, 0.0)
    for _ in range(steps):
        acts = {a: (red_action if a.startswith("adversary") else blue_action)
                for a in env.agents}
        _, rewards, *_ = env.step(acts)
        for a, r in rewards.items():
            total[a] += r
    return total


@pytest.mark.parametrize("adversaries", [1, 2])
def test_a_team_of_adversaries_shares_one_network_and_its_mean_reward(adversaries):
    from mpe2 import simple_tag_v3

    steps = 15
    kwargs = (f'{{"num_good": 1, "num_adversaries": {adversaries}, "num_obstacles": 2, '
              '"continuous_actions": true}')
    duel = Duel(env="mpe2.simple_tag_v3", env_kwargs=kwargs, max_steps=steps, hidden="")
    red_mlp, blue_mlp = duel.mlps["red"], duel.mlps["blue"]
    # linear policies with constant outputs: biases only. Red pushes right (+x) at full
    # strength, Blue does nothing (tanh(-30) = -1: the low bound 0 on every component)
    red = np.zeros(red_mlp.n_params, np.float32)
    red[-5:] = [-30, -30, 30, -30, -30]
    blue = _idle(blue_mlp)
    bare = simple_tag_v3.parallel_env(num_good=1, num_adversaries=adversaries,
                                      num_obstacles=2, continuous_actions=True)
    red_act = np.array([0, 0, 1, 0, 0], np.float32)
    blue_act = np.zeros(5, np.float32)
    for seed in range(4):
        out = play(duel, red, blue, seed)
        total = _bare_returns(bare, red_act, blue_act, seed, steps)
        # docs: a module path's fitness is its team's summed reward, averaged over the team
        adv = np.mean([total[a] for a in total if a.startswith("adversary")])
        assert out.fitness_red == pytest.approx(adv, abs=1e-9)
        assert out.fitness_blue == pytest.approx(total["agent_0"], abs=1e-9)
    assert duel.game.team["red"] == tuple(f"adversary_{i}" for i in range(adversaries))
    assert duel.game.team["blue"] == ("agent_0",)


def test_a_module_path_under_pettingzoo_plays_with_inferred_sides():
    duel = Duel(env="pettingzoo.classic.tictactoe_v3", hidden="")
    assert duel.game.team == {"red": ("player_1",), "blue": ("player_2",)}
    mlp = duel.mlps["red"]
    first = np.zeros(mlp.n_params, np.float32)
    first[-9:] = -np.arange(9)  # always the lowest free square
    out = play(duel, first, first)
    # squares 0..8 column-major: Red takes 0, 2, 4, 6; Blue 1, 3, 5: Red's 2-4-6 diagonal
    assert list(out.trajectory["actions"]) == [0, 1, 2, 3, 4, 5, 6]
    assert (out.fitness_red, out.fitness_blue) == (1.0, -1.0)


class _Breaks:
    """Connect Four whose step raises in the duel of seed 13, at its third move."""

    def __init__(self, env):
        self._env, self._moves, self._seed = env, 0, None

    def reset(self, seed=None, options=None):
        self._moves, self._seed = 0, seed
        return self._env.reset(seed=seed, options=options)

    def step(self, action):
        self._moves += 1
        if self._seed == 13 and self._moves == 3:
            raise RuntimeError("the engine fell over")
        return self._env.step(action)

    def __getattr__(self, name):
        return getattr(self._env, name)


def make_breaking(**kwargs):
    from pettingzoo.classic import connect_four_v3

    return _Breaks(connect_four_v3.env(**kwargs))


def test_an_environment_that_raises_gives_an_invalid_outcome_for_that_duel_only():
    REGISTERED["breaks"] = Environment(make=make_breaking, api="aec", max_steps=42)
    try:
        duel = Duel(env="breaks", hidden="8")
        assert duel.raises_invalid
        mlp = duel.mlps["red"]
        red, blue = column_policy(mlp, 0), column_policy(mlp, 1)
        outs = duel.evaluate([Matchup(red, blue, s) for s in (12, 13, 14)])
    finally:
        del REGISTERED["breaks"]
    assert [o.valid for o in outs] == [True, False, True]
    assert outs[1].reason == "environment raised RuntimeError: the engine fell over"
    assert outs[0].fitness_red == outs[2].fitness_red == 1.0  # no discount: the bare reward
