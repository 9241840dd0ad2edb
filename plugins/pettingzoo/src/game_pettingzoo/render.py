"""The renderer: replays a duel's recorded moves with ``render_mode="rgb_array"``.

A trajectory is compact (the duel's seed and its moves, :meth:`Duel._record`); the renderer
makes its own environment, resets it with the same seed, plays the moves again and keeps the
environment's own frames at the asked timesteps (the frame after move ``t``; the last frame
for a timestep past the episode's end), resampled to ``frame_size`` square pixels (nearest
neighbour: cheap, and the VEMs resize again anyway).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from game import Outcome, Renderer

from .duel import TRAJECTORY, env_seed
from .environments import Game, resolve


def resample(frame: np.ndarray, size: int) -> np.ndarray:
    """``(H, W, 3)`` uint8 resampled to ``(size, size, 3)`` (nearest neighbour, pixel
    centres)."""
    frame = np.asarray(frame)
    if frame.ndim == 2:
        frame = np.repeat(frame[:, :, None], 3, axis=2)
    frame = frame[:, :, :3]
    h, w = frame.shape[:2]
    rows = np.minimum(((np.arange(size) + 0.5) * h / size).astype(np.int64), h - 1)
    cols = np.minimum(((np.arange(size) + 0.5) * w / size).astype(np.int64), w - 1)
    return np.ascontiguousarray(frame[rows][:, cols]).astype(np.uint8)


class Replay(Renderer):
    """Frames of a duel from its seed and moves (the environment's ``render()``)."""

    trajectory = TRAJECTORY

    def __init__(self, env: str = "connect-four", env_kwargs: str = "", red: str = "",
                 blue: str = "", max_steps: int = 0, frame_size: int = 224):
        self.game: Game = resolve(env, env_kwargs, red, blue, max_steps)
        self.frame_shape = (frame_size, frame_size, 3)
        self._env: Any = None

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state["_env"] = None
        return state

    def render(self, outcome: Outcome | Any, timesteps: Sequence[int]) -> np.ndarray:
        """``(len(timesteps), S, S, 3)`` uint8 frames after the moves ``timesteps``."""
        trajectory = outcome.trajectory if isinstance(outcome, Outcome) else outcome
        wanted = sorted({max(0, int(t)) for t in timesteps})
        frames = self._replay(int(trajectory["seed"]), np.asarray(trajectory["actions"]),
                              wanted)
        return np.stack([frames[min(max(0, int(t)), max(frames))] for t in timesteps]
                        ) if len(timesteps) else np.zeros((0, *self.frame_shape), np.uint8)

    def _environment(self) -> Any:
        if self._env is None:
            self._env = self.game.make(render_mode="rgb_array")
        return self._env

    def _replay(self, seed: int, moves: np.ndarray, wanted: list[int]) -> dict[int, np.ndarray]:
        env = self._environment()
        size = self.frame_shape[0]
        env.reset(seed=env_seed(seed))
        frames: dict[int, np.ndarray] = {}
        # play up to the last timestep asked for (or the episode's end: its final frame)
        n = min(max(wanted, default=0), len(moves))

        def keep(t: int) -> None:
            if t in wanted or t == n:
                frames[t] = resample(env.render(), size)

        keep(0)
        parallel = self.game.environment.api == "parallel"
        acting = self.game.team["red"] + self.game.team["blue"]
        for t, move in enumerate(moves[:n], start=1):
            if parallel:
                actions = {}
                for agent, a in zip(acting, move, strict=True):
                    gone = (a < 0) if np.ndim(a) == 0 else bool(np.isnan(a).all())
                    if agent in env.agents and not gone:
                        actions[agent] = int(a) if np.ndim(a) == 0 else a[~np.isnan(a)]
                env.step(actions)
            else:
                while env.agents and (env.terminations[env.agent_selection]
                                      or env.truncations[env.agent_selection]):
                    env.step(None)
                env.step(int(move) if np.ndim(move) == 0 else move)
            keep(t)
        return frames
