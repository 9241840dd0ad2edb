"""Which PettingZoo environment a run plays: shipped configurations, the allow-listed module
paths, and what a probe of the environment tells the components (agents, spaces, sides).

``domain.env`` names either a configuration (:data:`SHIPPED`, or one a plugin added with
:func:`game_pettingzoo.register_environment`) or a module path under an allowed namespace
(:data:`NAMESPACES`) that exposes ``env(**kw)`` and/or ``parallel_env(**kw)``. A run store
holds only that string: resolving it imports a module only inside those namespaces (with
:func:`importlib.import_module`), so opening or resuming a store shared by somebody else never
imports a module of their choosing. A configuration registered by a plugin is code the user
installed; its ``module`` may be anything.
"""

from __future__ import annotations

import functools
import importlib
import json
import re
import warnings
from collections.abc import Callable, Mapping
from typing import Any

import attrs
import numpy as np

#: the namespaces a ``domain.env`` module path may name
NAMESPACES = ("pettingzoo.", "mpe2.")
APIS = ("aec", "parallel")
#: how discrete actions are chosen (``domain.sampling`` also takes ``auto``: the configuration's)
SAMPLING = ("greedy", "sample")
_MODULE_PATH = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)+")


def import_module(name: str) -> Any:
    """``importlib.import_module``, without PettingZoo 1.27's notice that importing an
    environment's module is the "old environment creation API" (it is the documented one)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message="The old environment creation API",
                                category=DeprecationWarning)
        return importlib.import_module(name)


def _frozen_kwargs(value: Mapping[str, Any] | None) -> dict[str, Any]:
    return dict(value or {})


@attrs.frozen
class Environment:
    """A two-sided PettingZoo game: how to make it and how its rewards become fitness.

    Attributes:
        module: import path of a module exposing ``env(**kw)`` / ``parallel_env(**kw)``.
        kwargs: keyword arguments of the constructor (JSON values).
        api: ``"aec"`` (turn-based ``env()``) or ``"parallel"`` (``parallel_env()``).
        red, blue: agent-name prefixes of each side's team ("" : inferred, see
            :func:`teams`).
        max_steps: the default episode cap (``domain.max_steps = 0`` keeps it): policy moves
            for the AEC API, cycles for the parallel API.
        cap_kwarg: a constructor argument that receives the cap (MPE's ``max_cycles``), "" for
            none.
        reward_scale, reward_offset: each side's fitness is ``offset + scale * R`` where ``R``
            is its team's summed episode reward averaged over its agents (divided by the
            steps played first when ``per_step``); Red's then Blue's.
        per_step: divide the summed reward by the number of steps played.
        discount: ``R`` is first multiplied by ``1 - discount * steps / max_steps``: a quick
            win is worth more than a slow one, a slow loss costs less than a quick one
            (0: the rewards as they are).
        sampling: discrete actions under ``domain.sampling = auto`` (the default):
            ``"greedy"`` or ``"sample"``.
        help: one line for ``game plugins`` and the docs.
        make: a module-level callable that makes the environment instead of ``module``
            (for a plugin's own environment class); it receives ``kwargs`` and
            ``render_mode``.
    """

    module: str = ""
    kwargs: Mapping[str, Any] = attrs.field(factory=dict, converter=_frozen_kwargs)
    api: str = "aec"
    red: str = ""
    blue: str = ""
    max_steps: int = 100
    cap_kwarg: str = ""
    reward_scale: tuple[float, float] = (1.0, 1.0)
    reward_offset: tuple[float, float] = (0.0, 0.0)
    per_step: bool = False
    discount: float = 0.0
    sampling: str = "greedy"
    help: str = ""
    make: Callable[..., Any] | None = attrs.field(default=None, eq=False)

    def __attrs_post_init__(self) -> None:
        if self.api not in APIS:
            raise ValueError(f"api must be one of {', '.join(APIS)}, got {self.api!r}")
        if self.sampling not in SAMPLING:
            raise ValueError(f"sampling must be one of {', '.join(SAMPLING)}, got "
                             f"{self.sampling!r}")
        if not self.module and self.make is None:
            raise ValueError("an Environment needs a module path or a make callable")

    def construct(self, kwargs: Mapping[str, Any], render_mode: str | None = None) -> Any:
        """A new environment instance (``render_mode`` only when given)."""
        extra = {"render_mode": render_mode} if render_mode else {}
        if self.make is not None:
            return self.make(**kwargs, **extra)
        module = import_module(self.module)
        name = "parallel_env" if self.api == "parallel" else "env"
        return getattr(module, name)(**kwargs, **extra)


#: the shipped configurations: tested here, documented in docs/domains/pettingzoo.md
SHIPPED: dict[str, Environment] = {
    # sampled moves: a greedy network plays one fixed line against each opponent, and a line
    # that beats one task says nothing about the next (the intergenerational Elo stays flat);
    # a draw from the softmax rewards policies that win from many positions
    "connect-four": Environment(
        module="pettingzoo.classic.connect_four_v3", api="aec", red="player_0",
        blue="player_1", max_steps=42, discount=0.5, sampling="sample",
        help="Connect Four (pettingzoo.classic), sampled moves: Red moves first; fitness = "
             "the reward (+1 win, 0 draw, -1 loss) times 1 - moves / 84 (zero-sum)"),
    "simple-push": Environment(
        module="mpe2.simple_push_v3", api="parallel", red="adversary_", blue="agent_",
        kwargs={"continuous_actions": True}, max_steps=25, cap_kwarg="max_cycles",
        per_step=True,
        # the rewards are dense (distances, every cycle): both sides have a gradient from
        # the first random policies on, unlike simple_tag's contact-only rewards
        help="MPE keep-away, 1 adversary (Red) vs 1 good agent (Blue), continuous actions: "
             "fitness = each side's mean reward per cycle (Blue: minus its distance to "
             "the goal; Red: Blue's distance to the goal minus its own)"),
}

#: configurations added by plugins through register_environment (name -> Environment)
REGISTERED: dict[str, Environment] = {}


def known() -> dict[str, Environment]:
    """Every configuration ``domain.env`` may name: the shipped ones, then the registered."""
    return {**SHIPPED, **REGISTERED}


def _names() -> str:
    return ", ".join(sorted(known()))


def environment_for(name: str) -> Environment:
    """The :class:`Environment` that ``domain.env`` names; ValueError (one line) otherwise."""
    configs = known()
    if name in configs:
        return configs[name]
    if not (_MODULE_PATH.fullmatch(name) and name.startswith(NAMESPACES)):
        raise ValueError(
            f"domain.env {name!r} is neither a configuration ({_names()}) nor a module path "
            f"under {' or '.join(NAMESPACES)} (e.g. pettingzoo.classic.tictactoe_v3)")
    try:
        module = import_module(name)
    except ImportError as exc:
        raise ValueError(f"domain.env {name!r} cannot be imported ({exc}); configurations: "
                         f"{_names()}") from None
    if hasattr(module, "parallel_env"):
        return Environment(module=name, api="parallel")
    if hasattr(module, "env"):
        return Environment(module=name, api="aec")
    raise ValueError(f"domain.env {name!r} has neither env() nor parallel_env(); "
                     f"configurations: {_names()}")


def parse_kwargs(text: str) -> dict[str, Any]:
    """``domain.env_kwargs``: a JSON object of constructor arguments ('' for none)."""
    if not text.strip():
        return {}
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"domain.env_kwargs is not JSON ({exc.msg} at character {exc.pos}): "
                         f"{text!r}") from None
    if not isinstance(data, dict):
        raise ValueError(f"domain.env_kwargs must be a JSON object such as "
                         f"'{{\"num_obstacles\": 0}}', got {text!r}")
    if "render_mode" in data:
        raise ValueError("domain.env_kwargs may not set render_mode (the renderer sets it)")
    return data


@attrs.frozen
class Space:
    """What a side's policy reads and writes, from the PettingZoo spaces of its agents.

    Attributes:
        n_in: the flattened observation's length.
        n_out: the number of discrete actions, or the continuous action's dimension.
        discrete: Discrete actions (``choose``) or a Box (``squash`` into ``low``..``high``).
        masked: the observation is a Dict with an ``action_mask``.
        low, high: the Box's bounds ``(n_out,)`` (None for discrete actions).
    """

    n_in: int
    n_out: int
    discrete: bool
    masked: bool
    low: np.ndarray | None = attrs.field(default=None, eq=False)
    high: np.ndarray | None = attrs.field(default=None, eq=False)


def _space(env: Any, agent: str, where: str) -> Space:
    from gymnasium import spaces  # here: `game plugins` imports this module, not gymnasium

    obs, act = env.observation_space(agent), env.action_space(agent)
    masked = False
    if isinstance(obs, spaces.Dict):
        if "observation" not in obs.spaces:
            raise ValueError(f"{where}: agent {agent!r} observes a Dict without an "
                             "'observation' entry")
        masked = "action_mask" in obs.spaces
        obs = obs.spaces["observation"]
    if not isinstance(obs, spaces.Box):
        raise ValueError(f"{where}: agent {agent!r} observes a {type(obs).__name__}; only Box "
                         "observations (or a Dict with a Box 'observation') are supported")
    n_in = int(np.prod(obs.shape))
    if isinstance(act, spaces.Discrete):
        return Space(n_in, int(act.n), True, masked)
    if isinstance(act, spaces.Box) and len(act.shape) == 1:
        low, high = act.low.astype(np.float64), act.high.astype(np.float64)
        if not (np.isfinite(low).all() and np.isfinite(high).all()):
            raise ValueError(f"{where}: agent {agent!r} acts in an unbounded Box; squashing "
                             "needs finite bounds")
        return Space(n_in, int(act.shape[0]), False, False, low, high)
    raise ValueError(f"{where}: agent {agent!r} acts in a {act}; only Discrete and 1-D Box "
                     "actions are supported")


def _prefix(agent: str) -> str:
    head, sep, _ = agent.rpartition("_")
    return head + sep if sep else agent


def teams(agents: list[str], red: str, blue: str, where: str) -> tuple[tuple[str, ...],
                                                                       tuple[str, ...]]:
    """Red's and Blue's agents among ``agents``, by name prefix.

    With no prefixes given: a two-agent game gives one agent each (in the environment's
    order); otherwise agents are grouped by their name up to the last ``_``
    (``adversary_0`` -> ``adversary_``), and exactly two groups are Red's and Blue's teams.
    """
    if not red and not blue:
        if len(agents) == 2:
            return (agents[0],), (agents[1],)
        groups = list(dict.fromkeys(_prefix(a) for a in agents))
        if len(groups) != 2:
            raise ValueError(f"{where}: cannot tell the two sides among agents {agents}; set "
                             "domain.red and domain.blue to agent-name prefixes")
        red, blue = groups
    if not red or not blue:
        raise ValueError(f"{where}: set both domain.red and domain.blue (agent-name prefixes), "
                         f"agents: {agents}")
    reds = tuple(a for a in agents if a.startswith(red))
    blues = tuple(a for a in agents if a.startswith(blue) and a not in reds)
    if not reds or not blues:
        raise ValueError(f"{where}: prefixes red={red!r} blue={blue!r} leave a side without "
                         f"agents among {agents}")
    rest = [a for a in agents if a not in reds and a not in blues]
    if rest:
        raise ValueError(f"{where}: agents {rest} are on neither side (red={red!r}, "
                         f"blue={blue!r}); every agent must play for Red or Blue")
    return reds, blues


@attrs.frozen
class Game:
    """A resolved ``domain.env``: the environment, its arguments, the sides, their spaces.

    Attributes:
        name: what ``domain.env`` said.
        environment: the configuration.
        kwargs: the constructor's arguments (the configuration's, ``domain.env_kwargs`` over
            them, the cap argument last).
        agents: every agent, in the environment's order.
        team: side -> its agents.
        space: side -> its :class:`Space` (every agent of a team must share it).
        max_steps: the episode cap.
    """

    name: str
    environment: Environment
    kwargs: Mapping[str, Any]
    agents: tuple[str, ...]
    team: Mapping[str, tuple[str, ...]]
    space: Mapping[str, Space]
    max_steps: int

    def make(self, render_mode: str | None = None) -> Any:
        """A new environment instance."""
        return self.environment.construct(self.kwargs, render_mode)


@functools.lru_cache(maxsize=32)
def _probe(name: str, kwargs_json: str, red: str, blue: str, max_steps: int) -> Game:
    environment = environment_for(name)
    kwargs = {**environment.kwargs, **json.loads(kwargs_json)}
    cap = int(max_steps) or int(environment.max_steps)
    if environment.cap_kwarg:
        kwargs[environment.cap_kwarg] = cap
    where = f"domain.env {name!r}"
    try:
        env = environment.construct(kwargs)
    except Exception as exc:  # a bad keyword, a missing extra: one line
        raise ValueError(f"{where} could not be made with {kwargs}: "
                         f"{type(exc).__name__}: {exc}") from None
    try:
        agents = list(env.possible_agents)
        reds, blues = teams(agents, red or environment.red, blue or environment.blue, where)
        space = {}
        for side, team in (("red", reds), ("blue", blues)):
            spaces_ = [_space(env, a, where) for a in team]
            if any(s != spaces_[0] for s in spaces_):
                raise ValueError(f"{where}: {side}'s agents {list(team)} observe or act in "
                                 "different spaces; one policy cannot play them all")
            space[side] = spaces_[0]
    finally:
        try:
            env.close()
        except Exception:  # closing is a courtesy
            pass
    return Game(name, environment, kwargs, tuple(agents), {"red": reds, "blue": blues},
                space, cap)


def resolve(env: str, env_kwargs: str = "", red: str = "", blue: str = "",
            max_steps: int = 0) -> Game:
    """The :class:`Game` of the ``domain.*`` options (one probe of the environment per
    process and distinct options); ValueError with one line for a bad option."""
    kwargs = parse_kwargs(env_kwargs)
    return _probe(env, json.dumps(kwargs, sort_keys=True), red, blue, int(max_steps))
