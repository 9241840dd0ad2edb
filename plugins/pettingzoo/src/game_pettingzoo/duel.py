"""The evaluator: a batch of duels played in lockstep, one network call per side per step.

Each duel has its own environment instance (kept between calls, reset with the duel's seed)
and, when its discrete actions are sampled (``domain.sampling = sample``, or ``auto`` for a
configuration that samples, as connect-four), its own ``numpy.random.default_rng(seed)`` for its
action draws, one uniform per agent move in the order the duel makes them: an outcome depends
only on the two genomes and the seed, never on its batch-mates.

A step of the lockstep loop gathers, for every unfinished duel, the observations of the agents
that act now (AEC: the selected agent; parallel: every live agent), stacks them per side with
the duel's genome of that side, and calls ``MLP.forward`` once per side: policy ``b`` on row
``b``. The environments then step one by one (they are Python objects; that is the cost the
bare PettingZoo loop pays too).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from game import Evaluator, Matchup, Outcome
from game.neural import ENCODING, MLP, choose, squash

from .environments import SAMPLING, Game, resolve

TRAJECTORY = "pettingzoo-actions"
SIDES = ("red", "blue")


def fitness_of(game: Game, returns: np.ndarray, steps: int) -> tuple[float, float]:
    """Red's and Blue's fitness from the agents' summed rewards ``(n_agents,)`` (in
    ``game.agents`` order): each team's mean, discounted by the length, over the steps played
    when ``per_step``, then ``offset + scale * R`` (see
    :class:`~game_pettingzoo.environments.Environment`)."""
    env = game.environment
    out = []
    for k, side in enumerate(SIDES):
        idx = [game.agents.index(a) for a in game.team[side]]
        r = float(np.mean(returns[idx]))
        if env.discount:
            r *= 1.0 - env.discount * steps / game.max_steps
        if env.per_step:
            r /= max(1, steps)
        out.append(float(env.reward_offset[k] + env.reward_scale[k] * r))
    return out[0], out[1]


def _flat(obs: Any) -> np.ndarray:
    if isinstance(obs, dict):
        obs = obs["observation"]
    return np.asarray(obs, dtype=np.float32).ravel()


class Episode:
    """One duel's state while the batch is played."""

    __slots__ = ("index", "env", "rng", "returns", "steps", "actions", "sides", "done", "error",
                 "obs", "seed")

    def __init__(self, index: int, env: Any, seed: int, n_agents: int, sampling: bool):
        self.index, self.env, self.seed = index, env, seed
        self.rng = np.random.default_rng(seed) if sampling else None
        self.returns = np.zeros(n_agents, dtype=np.float64)
        self.steps = 0
        self.actions: list[Any] = []
        self.sides: list[str] = []  # AEC: the side of each move
        self.done = False
        self.error = ""
        self.obs: Any = None


def env_seed(seed: int) -> int:
    """The environment's reset seed: the duel's seed folded into 32 bits (some environments
    seed legacy generators that refuse larger ones)."""
    return int(seed) % (2**32)


class Duel(Evaluator):
    """Duels of two neural policies in a PettingZoo environment (AEC or parallel).

    Args:
        env, env_kwargs, red, blue, max_steps: the game (:func:`resolve`).
        sampling: "greedy" (argmax over the legal actions), "sample" (a draw from the
            softmax with the duel's own generator), or "auto" (the configuration's
            :attr:`~game_pettingzoo.environments.Environment.sampling`); discrete actions
            only.
        hidden, activation: the networks (as the search space's).
    """

    phenotype = ENCODING
    trajectory = TRAJECTORY
    raises_invalid = True

    def __init__(self, env: str = "connect-four", env_kwargs: str = "", red: str = "",
                 blue: str = "", max_steps: int = 0, sampling: str = "auto",
                 hidden: str = "32", activation: str = "tanh"):
        if sampling not in ("auto", *SAMPLING):
            raise ValueError(f"domain.sampling must be auto, greedy or sample, got "
                             f"{sampling!r}")
        self.game = resolve(env, env_kwargs, red, blue, max_steps)
        if sampling == "auto":
            sampling = self.game.environment.sampling
        self.sampling = sampling == "sample"
        self.mlps = {s: MLP(self.game.space[s].n_in, self.game.space[s].n_out, hidden,
                            activation) for s in SIDES}
        self.n_steps = self.game.max_steps
        n_actions = sum(self.game.space[s].n_out for s in SIDES)
        self.features = {"length": 1, "fitness": 2, "actions": n_actions}
        per_step = sum(self.game.space[s].n_out * len(self.game.team[s]) for s in SIDES)
        self.outcome_bytes = 8 * self.n_steps * per_step + 256
        self._side_of = {a: s for s in SIDES for a in self.game.team[s]}
        self._envs: list[Any] = []

    # the environments are this process's: never pickled to a worker
    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["_envs"] = []
        return state

    def _pool(self, n: int) -> list[Any]:
        while len(self._envs) < n:
            self._envs.append(self.game.make())
        return self._envs[:n]

    def evaluate(self, matchups: Sequence[Matchup]) -> list[Outcome]:
        """One outcome per matchup, the batch played in lockstep."""
        if not matchups:
            return []
        genomes = {s: np.stack([np.asarray(getattr(m, s), dtype=np.float32) for m in matchups])
                   for s in SIDES}
        n_agents = len(self.game.agents)
        episodes = [Episode(i, env, m.seed, n_agents, self.sampling)
                    for i, (m, env) in enumerate(zip(matchups, self._pool(len(matchups)),
                                                     strict=True))]
        for ep in episodes:
            self._guard(ep, self._reset, ep)
        play = self._play_parallel if self.game.environment.api == "parallel" else self._play_aec
        play(episodes, genomes)
        return [self._outcome(ep) for ep in episodes]

    # -- the loops --------------------------------------------------------------------------

    @staticmethod
    def _guard(ep: Episode, fn: Any, *args: Any) -> Any:
        try:
            return fn(*args)
        except Exception as exc:  # the environment raised: this duel is invalid
            ep.error = f"environment raised {type(exc).__name__}: {exc}"
            ep.done = True
            return None

    def _reset(self, ep: Episode) -> None:
        out = ep.env.reset(seed=env_seed(ep.seed))
        if self.game.environment.api == "parallel":
            ep.obs = out[0] if isinstance(out, tuple) else out

    def _settle_aec(self, ep: Episode) -> str | None:
        """Step the finished agents out (``step(None)``); the agent to move, or None when
        the episode is over."""
        env = ep.env
        agents = self.game.agents
        while env.agents:
            agent = env.agent_selection
            if not (env.terminations[agent] or env.truncations[agent]):
                return agent
            env.step(None)
            self._add_rewards(ep, env.rewards, agents)
        return None

    @staticmethod
    def _add_rewards(ep: Episode, rewards: dict[str, float], agents: tuple[str, ...]) -> None:
        for a, r in rewards.items():
            if r:
                ep.returns[agents.index(a)] += float(r)

    def _play_aec(self, episodes: list[Episode], genomes: dict[str, np.ndarray]) -> None:
        agents = self.game.agents
        while True:
            moving: dict[str, list[tuple[Episode, str, Any]]] = {"red": [], "blue": []}
            for ep in episodes:
                if ep.done:
                    continue
                agent = self._guard(ep, self._settle_aec, ep)
                if agent is None:
                    ep.done = True
                    continue
                obs = self._guard(ep, ep.env.observe, agent)
                if not ep.done:
                    moving[self._side_of[agent]].append((ep, agent, obs))
            if not moving["red"] and not moving["blue"]:
                return
            for side, rows in moving.items():
                if not rows:
                    continue
                acts = self._act(side, [ep for ep, _, _ in rows], [[o] for _, _, o in rows],
                                 genomes[side])
                for (ep, _, _), a in zip(rows, acts, strict=True):
                    action = a[0]
                    self._guard(ep, ep.env.step, action)
                    if ep.error:
                        continue
                    self._add_rewards(ep, ep.env.rewards, agents)
                    ep.actions.append(action)
                    ep.sides.append(side)
                    ep.steps += 1
                    if ep.steps >= self.n_steps:
                        ep.done = True

    def _play_parallel(self, episodes: list[Episode], genomes: dict[str, np.ndarray]) -> None:
        agents = self.game.agents
        while True:
            live = [ep for ep in episodes if not ep.done and ep.env.agents]
            for ep in episodes:
                if not ep.done and not ep.env.agents:
                    ep.done = True
            if not live:
                return
            chosen: dict[int, dict[str, Any]] = {ep.index: {} for ep in live}
            for side in SIDES:
                team = self.game.team[side]
                obs = [[ep.obs.get(a) for a in team] for ep in live]
                acts = self._act(side, live, obs, genomes[side])
                for ep, row in zip(live, acts, strict=True):
                    for a, act in zip(team, row, strict=True):
                        if a in ep.env.agents:
                            chosen[ep.index][a] = act
            for ep in live:
                actions = chosen[ep.index]
                out = self._guard(ep, ep.env.step, actions)
                if ep.error:
                    continue
                ep.obs, rewards = out[0], out[1]
                self._add_rewards(ep, rewards, agents)
                ep.actions.append([actions.get(a) for a in self._acting_agents()])
                ep.steps += 1
                if ep.steps >= self.n_steps:
                    ep.done = True

    def _acting_agents(self) -> tuple[str, ...]:
        return self.game.team["red"] + self.game.team["blue"]

    def _act(self, side: str, eps: list[Episode], obs: list[list[Any]],
             genomes: np.ndarray) -> list[list[Any]]:
        """Actions of ``side``'s agents: ``obs[r][k]`` is row ``r``'s agent ``k``'s
        observation (None for an agent gone); one forward call for all rows."""
        space, mlp = self.game.space[side], self.mlps[side]
        n, k = len(eps), len(obs[0])
        x = np.zeros((n, k, space.n_in), dtype=np.float32)
        mask = np.ones((n, k, space.n_out), dtype=bool) if space.masked else None
        for r, row in enumerate(obs):
            for j, o in enumerate(row):
                if o is None:
                    continue
                x[r, j] = _flat(o)
                if mask is not None:
                    mask[r, j] = np.asarray(o["action_mask"], dtype=bool)
        index = np.fromiter((ep.index for ep in eps), dtype=np.int64, count=n)
        g = genomes if n == genomes.shape[0] and (index == np.arange(n)).all() else genomes[index]
        out = mlp.forward(g, x)  # (n, k, n_out): policy r on row r
        if not space.discrete:
            acts = squash(out, space.low, space.high).astype(np.float32)
            return [list(acts[r]) for r in range(n)]
        if mask is not None:
            # a finished agent's row may have no legal entry: any legal one, it is not played
            mask[~mask.any(axis=-1)] = True
        u = None
        if self.sampling:
            u = np.stack([ep.rng.random(k) for ep in eps])
        picks = choose(out, mask, u)
        return [[int(a) for a in picks[r]] for r in range(n)]

    # -- the outcome ------------------------------------------------------------------------

    def _outcome(self, ep: Episode) -> Outcome:
        if ep.error:
            return Outcome.invalid(ep.error)
        f_red, f_blue = fitness_of(self.game, ep.returns, ep.steps)
        if not (np.isfinite(f_red) and np.isfinite(f_blue)):
            return Outcome.invalid(f"the environment's rewards gave fitness {f_red}, {f_blue}")
        return Outcome(f_red, f_blue, features={
            "length": np.array([ep.steps / self.n_steps], dtype=np.float32),
            "fitness": np.array([f_red, f_blue], dtype=np.float32),
            "actions": self._action_summary(ep),
        }, trajectory={"seed": int(ep.seed), "actions": self._record(ep)})

    def _record(self, ep: Episode) -> np.ndarray:
        """The moves as an array: AEC ``(T,)`` int or ``(T, d)`` float; parallel
        ``(T, n_acting)`` int or ``(T, n_acting, d)`` float, a gone agent's move -1 / NaN."""
        if self.game.environment.api == "aec":
            if not ep.actions:
                return np.zeros((0,), dtype=np.int64)
            if isinstance(ep.actions[0], int | np.integer):
                return np.asarray(ep.actions, dtype=np.int64)
            return np.asarray(ep.actions, dtype=np.float32)
        team = self._acting_agents()
        kinds = [self.game.space[self._side_of[a]] for a in team]
        if all(s.discrete for s in kinds):
            return np.array([[-1 if a is None else a for a in step] for step in ep.actions],
                            dtype=np.int64).reshape(len(ep.actions), len(team))
        d = max(s.n_out for s in kinds)
        out = np.full((len(ep.actions), len(team), d), np.nan, dtype=np.float32)
        for t, step in enumerate(ep.actions):
            for j, a in enumerate(step):
                if a is not None:
                    v = np.atleast_1d(np.asarray(a, dtype=np.float32))
                    out[t, j, : v.size] = v
        return out

    def _action_summary(self, ep: Episode) -> np.ndarray:
        """Per side: the share of its moves on each discrete action, or its mean continuous
        action scaled into [0, 1] by the bounds; Red's then Blue's."""
        parts = []
        moves = {s: [] for s in SIDES}
        if self.game.environment.api == "aec":
            for side, a in zip(ep.sides, ep.actions, strict=True):
                moves[side].append(a)
        else:
            team = self._acting_agents()
            for step in ep.actions:
                for agent, a in zip(team, step, strict=True):
                    if a is not None:
                        moves[self._side_of[agent]].append(a)
        for side in SIDES:
            space = self.game.space[side]
            if space.discrete:
                counts = np.bincount(np.asarray(moves[side], dtype=np.int64),
                                     minlength=space.n_out).astype(np.float32)
                parts.append(counts / max(1, len(moves[side])))
            elif moves[side]:
                a = np.asarray(moves[side], dtype=np.float64).reshape(-1, space.n_out)
                span = np.where(space.high > space.low, space.high - space.low, 1.0)
                parts.append(((a.mean(axis=0) - space.low) / span).astype(np.float32))
            else:
                parts.append(np.zeros(space.n_out, dtype=np.float32))
        return np.concatenate(parts)
