"""GAME domain: any two-sided PettingZoo game, played by evolved neural policies.

``game run --plugin pettingzoo --set domain.env=connect-four`` coevolves two archives of MLP
policies (:mod:`game.neural`), Red's and Blue's, in a PettingZoo environment (AEC or parallel
API). Each side is one agent or one team of agents sharing one network; discrete actions are
a draw from the softmax over the legal ones (connect-four) or the best legal logit
(``domain.sampling``), continuous
ones the network's output squashed into the action space's bounds. Fitness comes from the
environment's rewards (:class:`Environment`, documented per shipped game in
``docs/domains/pettingzoo.md``); frames come from replaying a duel's moves with
``render(rgb_array)``, so the vision descriptors work.

A plugin adds its own game in a few lines with :func:`register_environment`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from game import Option, hookimpl
from game.neural import NeuralPolicies, policy_options

from .duel import Duel, fitness_of
from .environments import NAMESPACES, REGISTERED, SHIPPED, Environment, Game, resolve
from .render import Replay, resample

__all__ = ["Duel", "Environment", "Game", "NAMESPACES", "Replay", "SHIPPED", "QUICK",
           "fitness_of", "policies", "red_score", "register_environment", "resample",
           "resolve"]

#: the options that say which game is played (search space, evaluator and renderer share them)
GAME_OPTIONS = {
    "env": Option("connect-four", help="a configuration (connect-four, simple-push, or one a "
                                       "plugin registers) or a module path under pettingzoo. "
                                       "or mpe2. exposing env() / parallel_env()"),
    "env_kwargs": Option("", help="JSON object of the environment's keyword arguments, over "
                                  "the configuration's ('' for none)"),
    "red": Option("", help="agent-name prefix of Red's team ('' : the configuration's)"),
    "blue": Option("", help="agent-name prefix of Blue's team ('' : the configuration's)"),
}
MAX_STEPS = Option(0, min=0, max=1_000_000,
                   help="episode cap: moves (AEC) or cycles (parallel); 0: the configuration's")

#: a run in a minute or two on 2 cores; the domain's default settings, also its `quick` preset
QUICK = {"n_gen": 6, "n_task": 8, "n_cell": 5, "budget": 1500, "n_init": 40}
#: the descriptors the domain offers (the first is the default); `--descriptor clip` too
DESCRIPTORS = ("features", "pixels")


def red_score(fitness_red: float, fitness_blue: float) -> float:
    """Red's score in [0, 1]: ``0.5 + (fitness_red - fitness_blue) / 4``, clipped.

    Win / draw / loss (+1 / 0 / -1, zero-sum) scores 1 / 0.5 / 0 (connect-four's,
    discounted by the length: a win 0.75 to 1, a loss 0 to 0.25). simple-push's fitnesses
    are the mean rewards per cycle, Red ``d_goal - d_red`` and Blue ``-d_goal`` (``d_goal``
    Blue's distance to its goal, ``d_red`` Red's): Red scores ``0.5 + (2 d_goal - d_red) /
    4``, more the farther it keeps Blue from the goal and the nearer it stays itself.
    """
    return min(1.0, max(0.0, 0.5 + (fitness_red - fitness_blue) / 4.0))


def policies(env: str = "connect-four", env_kwargs: str = "", red: str = "", blue: str = "",
             hidden: str = "32", activation: str = "tanh", density: float = 1.0
             ) -> NeuralPolicies:
    """The search space: each side's MLP, sized by the game's observation and action spaces
    (one architecture for both sides when they match)."""
    game = resolve(env, env_kwargs, red, blue)
    r, b = game.space["red"], game.space["blue"]
    shape_red, shape_blue = (r.n_in, r.n_out), (b.n_in, b.n_out)
    return NeuralPolicies.build(red=shape_red, blue=None if shape_blue == shape_red
                                else shape_blue, hidden=hidden, activation=activation,
                                density=density)


@hookimpl
def register_search_spaces(register):
    """MLP policies sized by the environment."""
    register("pettingzoo", policies, options={**GAME_OPTIONS, **policy_options()},
             help="MLP weights (game.neural) sized by the PettingZoo game's spaces")


@hookimpl
def register_evaluators(register):
    """PettingZoo duels, a batch in lockstep."""
    neural = policy_options()
    register("pettingzoo", Duel, options={
        **GAME_OPTIONS, "max_steps": MAX_STEPS,
        "sampling": Option("auto", choices=("auto", "greedy", "sample"),
                           help="discrete actions: the best legal logit (greedy), a draw from "
                                "the softmax with the duel's own generator (sample), or the "
                                "configuration's (auto: connect-four samples, others greedy)"),
        "hidden": neural["hidden"], "activation": neural["activation"],
    }, help="a PettingZoo game between two neural policies (AEC or parallel)")


@hookimpl
def register_renderers(register):
    """The environment's own frames, replayed."""
    register("pettingzoo", Replay, options={
        **GAME_OPTIONS, "max_steps": MAX_STEPS,
        "frame_size": Option(224, min=16, max=2048, help="square frame side, pixels")},
        help="replays the moves with render_mode='rgb_array'")


def register_environment(register: Any, name: str, environment: Environment, *,
                         help: str = "", config: Mapping[str, Any] | None = None,
                         presets: Mapping[str, Mapping[str, Any]] | None = None,
                         descriptors: Sequence[str] = DESCRIPTORS,
                         score: Any = None) -> None:
    """Register ``environment`` as configuration ``name`` and a domain ``name`` that plays
    it (from a plugin's ``register_domains(register)`` hook; game-pettingzoo must be loaded).

    The domain uses this plugin's components with ``domain.env = name``; ``score`` (Red's
    score in [0, 1] from the two fitnesses) defaults to :func:`red_score`.
    """
    if name in SHIPPED:
        raise ValueError(f"{name!r} is a shipped configuration of game-pettingzoo")
    REGISTERED[name] = environment
    register(name, search_space="pettingzoo", variation="neural-iso-line-dd",
             evaluator="pettingzoo", renderer="pettingzoo", descriptors=list(descriptors),
             options={"env": name}, config=dict(config or QUICK),
             presets={"quick": dict(QUICK), **(presets or {})},
             help=help or environment.help, score=score or red_score)


@hookimpl
def register_domains(register):
    """The pettingzoo domain (``domain.env`` picks the game)."""
    register(
        "pettingzoo",
        search_space="pettingzoo",
        variation="neural-iso-line-dd",
        evaluator="pettingzoo",
        renderer="pettingzoo",
        descriptors=list(DESCRIPTORS),
        config=QUICK,
        presets={"quick": QUICK},
        help="any two-sided PettingZoo game (domain.env: connect-four, simple-push, or a "
             "pettingzoo./mpe2. module path) between evolved neural policies",
        score=red_score,
    )
