"""Hand-checkable duels, masking, Kuhn payoffs, exploitability on known values, one-line
errors and the board frames of the openspiel domain."""

import subprocess
import sys

import numpy as np
import pytest
from game import Matchup
from game.errors import ConfigError

N_C4 = 126 * 7 + 7  # connect four, linear policy: 6 x 7 x 3 observation in, 7 columns out


def linear_c4(bias):
    """A linear connect-four policy that ignores the board: its logits are ``bias``."""
    genome = np.zeros(N_C4, dtype=np.float32)
    genome[-7:] = bias
    return genome


def c4(**options):
    from game_openspiel import Duel

    return Duel("connect_four", hidden="", **options)


def test_column_zero_against_column_one_red_wins_on_its_fourth_move():
    red = linear_c4(np.eye(7)[0])  # always column 0
    blue = linear_c4(np.eye(7)[1])  # always column 1
    (o,) = c4().evaluate([Matchup(red, blue, 0)])
    # R0 B1 R0 B1 R0 B1 R0: four Red discs stacked in column 0 after 7 moves
    assert o.trajectory.tolist() == [0, 1, 0, 1, 0, 1, 0]
    assert (o.fitness_red, o.fitness_blue) == (1.0, -1.0)
    assert o.features["length"][0] == pytest.approx(7 / 42)
    assert o.features["actions"].tolist() == [1, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0]
    from game_openspiel import score

    assert score(o.fitness_red, o.fitness_blue) == 1.0  # a win; a loss 0, a draw 1/2
    (o,) = c4().evaluate([Matchup(blue, red, 0)])  # seats swapped: column 1 is now Red
    assert (o.fitness_red, len(o.trajectory)) == (1.0, 7)


def test_a_full_column_is_masked_and_the_next_preferred_one_played():
    # both prefer the lowest column: each column fills R, B, R, B, R, B from the bottom, so
    # every row has one colour; Red's first disc in column 3 (move 19) completes row 0
    pref = linear_c4(np.arange(7, 0, -1))
    (o,) = c4().evaluate([Matchup(pref, pref, 0)])
    assert o.trajectory.tolist() == [0] * 6 + [1] * 6 + [2] * 6 + [3]
    assert o.fitness_red == 1.0


def test_masking_never_picks_an_illegal_action():
    import pyspiel
    from game_openspiel import Duel, policies

    for game in ("tic_tac_toe", "leduc_poker"):
        space, duel = policies(game), Duel(game, sampling="sample")
        rng = np.random.default_rng(0)
        matchups = [Matchup(space.sample(rng, "red"), space.sample(rng, "blue"), s)
                    for s in range(60)]
        for o in duel.evaluate(matchups):
            state = pyspiel.load_game(game).new_initial_state()
            for action in o.trajectory.tolist():
                legal = ([a for a, _ in state.chance_outcomes()] if state.is_chance_node()
                         else state.legal_actions())
                assert action in legal
                state.apply_action(action)
            assert state.is_terminal()


def kuhn_policy(p_bet):
    """A linear Kuhn poker policy (11 -> 2) that ignores its cards: logits (0, ln odds)."""
    genome = np.zeros(11 * 2 + 2, dtype=np.float32)
    genome[-1] = 30.0 if p_bet == 1 else -30.0 if p_bet == 0 else np.log(p_bet / (1 - p_bet))
    return genome


def kuhn(**options):
    from game_openspiel import Duel

    return Duel("kuhn_poker", hidden="", **options)


def test_kuhn_payoffs_follow_the_deal():
    # Kuhn poker: ante 1 each; bet-call goes to showdown for 2 chips, pass-pass for 1;
    # bet-pass (a fold) wins the ante whatever the cards. Cards: 0 = J < 1 = Q < 2 = K.
    bet, passive = kuhn_policy(1), kuhn_policy(0)
    for red, blue, chips, showdown in ((bet, bet, 2, True), (passive, passive, 1, True),
                                       (bet, passive, 1, False)):
        for o in kuhn().evaluate([Matchup(red, blue, s) for s in range(12)]):
            red_card, blue_card = o.trajectory[:2].tolist()
            won = chips if not showdown or red_card > blue_card else -chips
            assert (o.fitness_red, o.fitness_blue) == (won / 2, -won / 2)  # utility scale 2


def test_kuhn_deals_follow_the_chance_probabilities():
    outcomes = kuhn().evaluate([Matchup(kuhn_policy(0), kuhn_policy(0), s) for s in range(600)])
    deals = [tuple(o.trajectory[:2].tolist()) for o in outcomes]
    counts = {d: deals.count(d) for d in set(deals)}
    assert set(counts) == {(a, b) for a in range(3) for b in range(3) if a != b}
    assert all(60 <= c <= 140 for c in counts.values()), counts  # 100 expected each


# the info-state tensor of Kuhn poker: player (2), card J Q K (3), then pass/bet per round
P0, P1, J, Q, K, R1P, R1B, R2P, R2B = range(9)


def kuhn_nash():
    """A 11-12-2 ReLU policy playing a Nash equilibrium of Kuhn poker (alpha = 0): one hidden
    unit per information set, firing 1 on exactly that set; logits (0, ln odds of betting)."""
    sets = []  # (bits that must be set, probability of bet / call)
    for card, p in ((J, 0), (Q, 0), (K, 0)):
        sets.append(((P0, card), p))  # Player 0's first move: always check
    for card, p in ((J, 0), (Q, 1 / 3), (K, 1)):
        sets.append(((P0, card, R1P, R2B), p))  # check, then facing a bet
    for card, p in ((J, 1 / 3), (Q, 0), (K, 1)):
        sets.append(((P1, card, R1P), p))  # player 1 after a check
    for card, p in ((J, 0), (Q, 1 / 3), (K, 1)):
        sets.append(((P1, card, R1B), p))  # player 1 facing a bet
    w1, b1 = np.full((11, 12), -10.0), np.zeros(12)
    w2, b2 = np.zeros((12, 2)), np.zeros(2)
    for u, (bits, p) in enumerate(sets):
        w1[list(bits), u] = 1.0
        b1[u] = -(len(bits) - 1)
        w2[u, 1] = 40.0 if p == 1 else -40.0 if p == 0 else np.log(p / (1 - p))
    return np.concatenate([w1.ravel(), b1, w2.ravel(), b2]).astype(np.float32)


def test_kuhn_exploitability_on_known_joint_policies():
    from game_openspiel import Duel

    zero = np.zeros(11 * 2 + 2, dtype=np.float32)
    # zero logits, sampled: the uniform random joint policy; NashConv 11/12 (OpenSpiel's
    # documented value for uniform play in Kuhn poker)
    m = kuhn(sampling="sample").measure_pair(zero, zero)
    assert m["nash_conv"] == pytest.approx(11 / 12)
    assert m["exploitability"] == pytest.approx(11 / 24)
    # zero logits, greedy: both always pass (check, fold). Each best response bets always
    # and the other folds: +1 each where the joint policy's pass-pass showdown nets 0
    assert kuhn().measure_pair(zero, zero) == pytest.approx(
        {"nash_conv": 2.0, "exploitability": 1.0})
    # Red (player 0) always bets, Blue always passes (folds): Red wins 1 every hand and
    # cannot do better; Blue's best response calls with K (+2), with Q (J or K opposite: 0
    # on average, better than folding's -1) and folds J (-1): 1/3 on average instead of -1
    assert kuhn().measure_pair(kuhn_policy(1), kuhn_policy(0))["nash_conv"] == pytest.approx(
        4 / 3)
    from game_openspiel.exploit import tabular_policy

    table = tabular_policy(kuhn(), kuhn_policy(1), kuhn_policy(0))  # Red plays player 0
    probs = table.action_probability_array  # rows by information state, (pass, bet)
    assert [probs[table.state_lookup[s]].tolist() for s in ("0", "2pb", "1p", "0b")] == [
        [0, 1], [0, 1], [1, 0], [1, 0]]
    nash = kuhn_nash()
    m = Duel("kuhn_poker", sampling="sample", hidden="12", activation="relu").measure_pair(
        nash, nash)
    assert m["nash_conv"] == pytest.approx(0.0, abs=1e-6)


def test_pair_measures_exist_only_for_small_poker_games():
    from game_openspiel import Duel

    assert Duel("kuhn_poker").pair_measures == ("exploitability", "nash_conv")
    assert Duel("leduc_poker").pair_measures == ("exploitability", "nash_conv")
    assert Duel("connect_four").pair_measures == ()
    assert Duel("connect_four").measure_pair(None, None) == {}


@pytest.mark.parametrize("game, words", [
    ("conect_four", "unknown OpenSpiel game 'conect_four' (did you mean connect_four"),
    ("kuhn_poker(players=3)", "has 3 players"),
    ("goofspiel", "simultaneous-move"),
    ("connect_four(rows=x)", "OpenSpiel cannot load"),
])
def test_a_bad_game_is_one_line(game, words):
    from game.config import build, resolve

    with pytest.raises(ConfigError) as err:
        build(resolve("openspiel", overrides={"domain": {"game": game}}))
    message = str(err.value)
    assert words in message and "\n" not in message


def test_a_bad_game_on_the_command_line_is_one_line_and_writes_nothing(tmp_path):
    out = tmp_path / "run"
    done = subprocess.run(
        [sys.executable, "-m", "game", "run", "--plugin", "openspiel", "--set",
         "domain.game=connect_four(foo=1)", "--out", str(out)],
        capture_output=True, text=True, env={"GAME_LOAD_PLUGINS": "game-openspiel",
                                             "PATH": "/usr/bin:/bin"})
    assert done.returncode != 0
    assert done.stderr.strip().count("\n") == 0, done.stderr
    assert "Unknown parameter 'foo'" in done.stderr
    assert not out.exists()


def test_connect_four_frames_show_the_discs():
    from game_openspiel import Board

    board = Board("connect_four", frame_size=70)  # 7 columns of 10 pixels
    frames = board.render(np.array([0, 1, 0]), [0, 1, 2, 3, 99])
    assert frames.shape == (5, 70, 70, 3) and frames.dtype == np.uint8
    # 6 rows of 10 pixels, centred: the board starts 5 pixels down; row 0 is the bottom row
    centre = lambda frame, row, col: tuple(frame[5 + (5 - row) * 10 + 5, col * 10 + 5])  # noqa: E731
    red, blue, hole = (215, 40, 40), (40, 70, 215), (250, 250, 250)
    assert centre(frames[0], 0, 0) == hole
    assert centre(frames[1], 0, 0) == red and centre(frames[1], 0, 1) == hole
    assert centre(frames[2], 0, 1) == blue
    assert centre(frames[3], 1, 0) == red  # Red's second disc on top of its first
    assert np.array_equal(frames[4], frames[3])  # past the end: the final position
