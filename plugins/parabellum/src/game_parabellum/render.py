"""Top-down frames of a battle: each living unit a dot coloured by side and type (numpy).

The camera sees the whole 100 x 100 m map (2.24 px per metre at 224 px), Red's start area at
the top, Blue's at the bottom. A unit is a filled disc of radius ``dot`` pixels (default 2,
21 pixels) in its side's shade of its type (:data:`COLOURS`); the dead are not drawn. Units
are drawn in order, Blue over Red where they overlap. About 0.3 ms per 224 x 224 frame.
"""

from __future__ import annotations

import numpy as np
from game import Renderer

from .battle import MAP
from .evaluator import TRAJECTORY, BattleRecord

#: RGB per side (Red, Blue) and type (spearman, archer, cavalry, healer, grenadier)
COLOURS = np.array([
    [(150, 0, 0), (255, 80, 60), (200, 0, 120), (255, 170, 170), (120, 60, 0)],
    [(0, 30, 150), (60, 140, 255), (0, 150, 160), (170, 200, 255), (70, 0, 150)],
], dtype=np.uint8)
GROUND = (238, 232, 214)


class MapRenderer(Renderer):
    """RGB frames of a battle at any steps (1-based; 0 is the start)."""

    trajectory = TRAJECTORY

    def __init__(self, frame_size: int = 224, dot: int = 2):
        if frame_size < 16:
            raise ValueError(f"domain.frame_size must be at least 16, got {frame_size}")
        if dot < 0:
            raise ValueError(f"domain.dot must not be negative, got {dot}")
        self.frame_shape = (frame_size, frame_size, 3)
        self.scale = frame_size / MAP
        r = np.arange(-dot, dot + 1)
        dy, dx = np.meshgrid(r, r, indexing="ij")
        keep = dx * dx + dy * dy <= dot * dot + dot  # a round disc, not a square
        self._offsets = np.stack([dy[keep], dx[keep]], axis=1)  # (P, 2) rows, cols

    def frame(self, record: BattleRecord, t: int) -> np.ndarray:
        """One ``(H, W, 3)`` uint8 frame at step ``t`` (clipped to the battle)."""
        t = int(np.clip(t, 0, len(record.positions) - 1))
        size = self.frame_shape[0]
        img = np.empty(self.frame_shape, dtype=np.uint8)
        img[:] = GROUND
        alive = record.health[t] > 0
        xy = record.positions[t][alive].astype(np.float32)
        colours = COLOURS[record.sides[alive], record.types[alive]]
        col = np.clip((xy[:, 0] * self.scale).astype(np.int32), 0, size - 1)
        row = np.clip(((MAP - xy[:, 1]) * self.scale).astype(np.int32), 0, size - 1)
        rows = row[:, None] + self._offsets[None, :, 0]
        cols = col[:, None] + self._offsets[None, :, 1]
        inside = (rows >= 0) & (rows < size) & (cols >= 0) & (cols < size)
        unit = np.broadcast_to(np.arange(len(xy))[:, None], rows.shape)
        img[rows[inside], cols[inside]] = colours[unit[inside]]
        return img
