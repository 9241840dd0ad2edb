"""Frames of an OpenSpiel duel, replayed from its history.

Timestep ``t`` is the position after the players' first ``t`` moves (chance outcomes that
come before the next move are applied too, so a poker frame shows the dealt cards); a
timestep past the game's end shows the final position. Connect four and tic-tac-toe are
drawn as boards (Red's discs / marks red, Blue's blue, on a grid); every other game as the
planes of its observation tensor, one small grid of cells per plane (white 0, black 1, shades
between; negative values red), player 0's view on top and, for imperfect-information games,
player 1's below it.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from game import Renderer

from . import games
from .duel import TRAJECTORY

RED = np.array([215, 40, 40], dtype=np.uint8)
BLUE = np.array([40, 70, 215], dtype=np.uint8)
BOARD = np.array([235, 200, 60], dtype=np.uint8)
HOLE = np.array([250, 250, 250], dtype=np.uint8)
GRID = np.array([90, 90, 90], dtype=np.uint8)


class Board(Renderer):
    """Draws the position at each asked timestep as a ``frame_size`` square RGB image."""

    trajectory: ClassVar[str] = TRAJECTORY

    def __init__(self, game: str = "connect_four", frame_size: int = 224):
        self.game_text = game
        self.game = games.load(game)
        self.frame_shape = (frame_size, frame_size, 3)
        self.kind = games.short_name(game)
        self._draw = {"connect_four": self._connect_four,
                      "tic_tac_toe": self._tic_tac_toe}.get(self.kind, self._planes)

    def __getstate__(self) -> dict[str, Any]:
        return {"game": self.game_text, "frame_size": self.frame_shape[0]}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__init__(**state)

    def render(self, outcome, timesteps):
        """``(len(timesteps), H, W, 3)`` uint8 frames, replaying the history once."""
        history = [int(a) for a in np.asarray(getattr(outcome, "trajectory", outcome))]
        positions = self.positions(history)
        frames = np.empty((len(timesteps), *self.frame_shape), dtype=np.uint8)
        for k, t in enumerate(timesteps):
            frames[k] = self._draw(positions[min(max(int(t), 0), len(positions) - 1)])
        return frames

    def frame(self, trajectory, t):
        """One frame of the history ``trajectory`` at timestep ``t``."""
        return self.render(trajectory, [t])[0]

    def positions(self, history: list[int]) -> list[Any]:
        """The states after 0, 1, 2 ... player moves (chance outcomes applied eagerly)."""
        state = self.game.new_initial_state()
        out = []
        for action in history:
            if not state.is_chance_node():
                out.append(state.clone())
            state.apply_action(action)
        out.append(state)
        return out

    # -- drawings ------------------------------------------------------------------------

    def _canvas(self) -> np.ndarray:
        return np.full(self.frame_shape, 255, dtype=np.uint8)

    def _cells(self, rows: int, cols: int) -> tuple[int, int, int]:
        """Cell side and the top-left corner of a centred ``rows x cols`` grid."""
        size = self.frame_shape[0]
        cell = max(1, size // max(rows, cols))
        return cell, (size - rows * cell) // 2, (size - cols * cell) // 2

    def _connect_four(self, state: Any) -> np.ndarray:
        rows, cols = self.game.observation_tensor_shape()[1:]
        planes = np.asarray(state.observation_tensor(0)).reshape(3, rows, cols)
        img = self._canvas()
        cell, top, left = self._cells(rows, cols)
        img[top:top + rows * cell, left:left + cols * cell] = BOARD
        yy, xx = np.mgrid[0:cell, 0:cell]
        disc = (yy - (cell - 1) / 2) ** 2 + (xx - (cell - 1) / 2) ** 2 <= (0.4 * cell) ** 2
        for r in range(rows):
            y = top + (rows - 1 - r) * cell  # row 0 of the tensor is the bottom row
            for c in range(cols):
                colour = RED if planes[0, r, c] else BLUE if planes[1, r, c] else HOLE
                img[y:y + cell, left + c * cell:left + (c + 1) * cell][disc] = colour
        return img

    def _tic_tac_toe(self, state: Any) -> np.ndarray:
        planes = np.asarray(state.observation_tensor(0)).reshape(3, 3, 3)
        img = self._canvas()
        cell, top, left = self._cells(3, 3)
        line = max(1, cell // 24)
        for k in range(4):
            y, x = max(0, top + k * cell - line), max(0, left + k * cell - line)
            img[y:top + k * cell + line, left:left + 3 * cell] = GRID
            img[top:top + 3 * cell, x:left + k * cell + line] = GRID
        yy, xx = np.mgrid[0:cell, 0:cell] - (cell - 1) / 2
        width = max(1.0, cell / 14)
        cross = ((np.abs(yy - xx) <= width) | (np.abs(yy + xx) <= width)) & (
            np.maximum(np.abs(yy), np.abs(xx)) <= 0.35 * cell)
        radius = np.hypot(yy, xx)
        ring = np.abs(radius - 0.3 * cell) <= width
        for r in range(3):
            for c in range(3):
                y, x = top + r * cell, left + c * cell
                tile = img[y:y + cell, x:x + cell]
                if planes[2, r, c]:  # x: player 0, Red
                    tile[cross[:tile.shape[0], :tile.shape[1]]] = RED
                elif planes[1, r, c]:  # o: player 1, Blue
                    tile[ring[:tile.shape[0], :tile.shape[1]]] = BLUE
        return img

    def _planes(self, state: Any) -> np.ndarray:
        import pyspiel

        gtype = self.game.get_type()
        perfect = gtype.information == pyspiel.GameType.Information.PERFECT_INFORMATION
        kind = "observation" if gtype.provides_observation_tensor else "information_state"
        shape = (self.game.observation_tensor_shape() if kind == "observation"
                 else self.game.information_state_tensor_shape())
        views = []
        for player in (0,) if perfect else (0, 1):
            tensor = np.asarray(state.observation_tensor(player) if kind == "observation"
                                else state.information_state_tensor(player), dtype=np.float64)
            views.append(_as_planes(tensor, shape))
        n_planes, h, w = views[0].shape
        per_row = int(np.ceil(np.sqrt(n_planes)))
        grid_rows = int(np.ceil(n_planes / per_row))
        # every plane a block of h x w cells with a one-cell gap; the views stacked
        rows_cells = len(views) * (grid_rows * (h + 1)) + (len(views) - 1)
        cols_cells = per_row * (w + 1)
        cell, top, left = self._cells(rows_cells, cols_cells)
        img = self._canvas()
        for v, planes in enumerate(views):
            base = v * (grid_rows * (h + 1) + 1)
            for p in range(n_planes):
                pr, pc = divmod(p, per_row)
                block = _colour(planes[p])  # (h, w, 3)
                block = np.repeat(np.repeat(block, cell, axis=0), cell, axis=1)
                y = top + (base + pr * (h + 1)) * cell
                x = left + pc * (w + 1) * cell
                img[y:y + h * cell, x:x + w * cell] = block
        return img


def _as_planes(tensor: np.ndarray, shape: Any) -> np.ndarray:
    """``(planes, h, w)``: a 3-D tensor as it is, a 2-D one as one plane, a 1-D one as one
    row (wrapped into rows of 16 cells when longer)."""
    shape = list(shape)
    if len(shape) == 3:
        return tensor.reshape(shape)
    if len(shape) == 2:
        return tensor.reshape(1, *shape)
    n = tensor.size
    w = min(n, 16)
    h = int(np.ceil(n / w))
    padded = np.zeros(h * w)
    padded[:n] = tensor
    return padded.reshape(1, h, w)


def _colour(plane: np.ndarray) -> np.ndarray:
    """White (0) to black (1 and above); negative values shade to red."""
    v = np.clip(plane, -1.0, 1.0)
    out = np.empty((*plane.shape, 3), dtype=np.float64)
    pos = np.clip(v, 0, 1)
    neg = np.clip(-v, 0, 1)
    grey = 255 * (1 - pos)
    out[..., 0] = grey
    out[..., 1] = grey * (1 - neg)
    out[..., 2] = grey * (1 - neg)
    return out.astype(np.uint8)
