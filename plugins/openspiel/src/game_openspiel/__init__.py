"""GAME domain: any two-player, turn-based OpenSpiel game, played by evolved neural policies.

``game run --plugin openspiel`` coevolves connect-four players; ``--set
domain.game=kuhn_poker`` (or ``tic_tac_toe``, ``leduc_poker``, ``connect_four(rows=5)``, any
game string OpenSpiel parses) another game. Red is player 0, Blue player 1. A genome is the
flat weight vector of an MLP (:class:`game.neural.NeuralPolicies`) from the seat's
observation tensor (information-state tensor for imperfect-information games) to one logit
per distinct action; illegal actions are masked. Fitness is the seat's return over the
game's largest absolute utility; the Elo score is ``(1 + fitness_red) / 2`` for zero-sum
games (win 1, draw 1/2, loss 0 in board games; linear in chips in poker).

Modules: :mod:`.games` (loading and checking a game), :mod:`.duel` (the batched evaluator),
:mod:`.render` (boards for the VEM), :mod:`.exploit` (OpenSpiel's exploitability of a
Red x Blue joint policy, for ``game analyze`` on small poker games).
"""

from __future__ import annotations

from game import Option, hookimpl
from game.neural import NeuralPolicies, policy_options

from . import games
from .duel import Duel
from .render import Board

__all__ = ["Duel", "Board", "policies", "score", "QUICK"]

GAME_OPTION = Option("connect_four", help="OpenSpiel game string, e.g. connect_four, "
                     "kuhn_poker, tic_tac_toe(...); parameters in OpenSpiel's syntax")
INPUT_OPTION = Option("auto", choices=games.INPUTS,
                      help="tensor the policies read: auto is the information state for "
                           "imperfect-information games, else the observation")
SAMPLING_OPTION = Option("greedy", choices=("greedy", "sample"),
                         help="greedy: best legal action; sample: draw from the softmax "
                              "(mixed policies, e.g. poker)")


def policies(game: str = "connect_four", input: str = "auto", hidden: str = "32",
             activation: str = "tanh", density: float = 1.0) -> NeuralPolicies:
    """The search space: one MLP architecture, the same for both seats."""
    loaded = games.load(game)
    kind = games.input_kind(loaded, input)
    sizes = (games.input_size(loaded, kind), int(loaded.num_distinct_actions()))
    return NeuralPolicies.build(red=sizes, hidden=hidden, activation=activation,
                                density=density)


def score(fitness_red: float, fitness_blue: float) -> float:
    """Red's Elo score in [0, 1]: ``(1 + (fitness_red - fitness_blue) / 2) / 2``, i.e.
    ``(1 + fitness_red) / 2`` in zero-sum games (fitness lies in [-1, 1])."""
    return min(1.0, max(0.0, (1.0 + (fitness_red - fitness_blue) / 2.0) / 2.0))


@hookimpl
def register_search_spaces(register):
    """MLP policies over the game's tensor and actions."""
    register("openspiel", policies,
             options={**policy_options(), "game": GAME_OPTION, "input": INPUT_OPTION},
             help="MLP weights: seat tensor in, one logit per distinct action out")


@hookimpl
def register_evaluators(register):
    """The batched OpenSpiel duel."""
    shared = policy_options()
    register("openspiel", Duel, options={
        "game": GAME_OPTION, "input": INPUT_OPTION, "sampling": SAMPLING_OPTION,
        "hidden": shared["hidden"], "activation": shared["activation"],
        "rounds": Option(1, min=1, max=100_000,
                         help="games per duel, fitness their mean (poker: many hands)")},
        help="two MLP policies play an OpenSpiel game (Red player 0, Blue player 1)")


@hookimpl
def register_renderers(register):
    """Boards (connect four, tic-tac-toe) or the observation planes (other games)."""
    register("openspiel", Board, options={
        "game": GAME_OPTION,
        "frame_size": Option(224, min=16, max=2048, help="frame side in pixels")})


#: about a minute on 2 cores for connect four; also the domain's default config
QUICK = {"n_gen": 8, "n_task": 8, "n_cell": 5, "budget": 2000, "n_init": 40}


@hookimpl
def register_domains(register):
    """The openspiel domain."""
    register(
        "openspiel",
        search_space="openspiel",
        variation="neural-iso-line-dd",
        evaluator="openspiel",
        renderer="openspiel",
        descriptors=["features", "pixels"],
        config=QUICK,
        presets={"quick": QUICK},
        help="two-player OpenSpiel games (connect_four, kuhn_poker, ...) with MLP policies",
        score=score,
    )
