"""Frames of a duel: voxels as filled quads from the point masses, a pure numpy rasteriser.

The camera sees the whole arena (its 30 voxels plus a margin, about 7 px per voxel at 224 px),
so where the robots are is visible, not only their shapes. Each voxel is the quad of its four
point masses, split into two triangles and filled in the paper's material colour; the ground
is a brown band whose top is the height at which point masses rest, the walls are grey bars.
Red is always the robot on the left. No anti-aliasing; about 0.3 ms per 224x224 frame.

:func:`write_video` writes a whole duel as a GIF or MP4 (the ``video`` extra: imageio, Pillow
and, for MP4, imageio-ffmpeg).
"""

from __future__ import annotations

import numpy as np
from game import Renderer

from .duel import TRAJECTORY, DuelRecord
from .physics import ARENA

#: RGB colours of voxel types 0..6 (0, empty, is never drawn): the paper's materials
COLOURS = np.array([
    (255, 255, 255),  # empty
    (0, 0, 0),  # rigid: black
    (128, 128, 128),  # soft: grey
    (255, 165, 0),  # horizontal in phase: orange
    (65, 105, 225),  # vertical in phase: royal blue
    (255, 215, 0),  # horizontal anti-phase: gold
    (135, 206, 235),  # vertical anti-phase: sky blue
], dtype=np.uint8)
SKY = (255, 255, 255)
GROUND = (140, 100, 60)
WALL = (170, 170, 170)
MARGIN = 0.5  # voxels of view beyond each wall
GROUND_DEPTH = 1.5  # voxels of ground shown below the resting height


class ArenaRenderer(Renderer):
    """RGB frames of a duel at any timesteps (1-based; 0 is the start).

    Attributes:
        trajectory: the trajectory kind it reads ("wrestling-points").
        frame_shape: ``(frame_size, frame_size, 3)``.
    """

    trajectory = TRAJECTORY

    def __init__(self, frame_size: int = 224, arena: float = ARENA):
        if frame_size < 16:
            raise ValueError("domain.frame_size must be at least 16")
        self.frame_shape = (frame_size, frame_size, 3)
        self.arena = float(arena)
        half = self.arena / 2 + MARGIN
        self.scale = frame_size / (2 * half)  # pixels per voxel
        self.x0 = -half
        self.y_top = 2 * half - GROUND_DEPTH  # world y at the top row
        self._background = self._draw_background()

    def _to_pixels(self, xy: np.ndarray) -> np.ndarray:
        """World ``(..., 2)`` -> pixel ``(..., 2)`` as (column, row), floats."""
        px = (xy[..., 0] - self.x0) * self.scale
        py = (self.y_top - xy[..., 1]) * self.scale
        return np.stack([px, py], axis=-1)

    def _draw_background(self) -> np.ndarray:
        size = self.frame_shape[0]
        img = np.empty(self.frame_shape, dtype=np.uint8)
        img[:] = SKY
        ground_row = int(round(self.y_top * self.scale))
        img[ground_row:] = GROUND
        for sign in (-1, 1):
            x = self._to_pixels(np.array([sign * (self.arena / 2 + 0.3), 0.0]))[0]
            c0 = int(np.clip(round(x - self.scale * 0.3), 0, size))
            c1 = int(np.clip(round(x + self.scale * 0.3), 0, size))
            img[:ground_row, min(c0, c1):max(c0, c1) + 1] = WALL
        return img

    def frame(self, record: DuelRecord, t: int) -> np.ndarray:
        """One ``(H, W, 3)`` uint8 frame at timestep ``t`` (clipped to the duel)."""
        t = int(np.clip(t, 0, len(record.red) - 1))
        img = self._background.copy()
        tris, colours = [], []
        for points, voxels, types in ((record.red[t], record.red_voxels, record.red_types),
                                      (record.blue[t], record.blue_voxels, record.blue_types)):
            quads = self._to_pixels(points[voxels].astype(np.float64))  # (V, 4, 2) TL TR BL BR
            tris.append(quads[:, [0, 1, 3]])
            tris.append(quads[:, [0, 3, 2]])
            colours += [COLOURS[types], COLOURS[types]]
        fill_triangles(img, np.concatenate(tris), np.concatenate(colours))
        return img


def fill_triangles(img: np.ndarray, tris: np.ndarray, colours: np.ndarray) -> None:
    """Fill triangles ``(T, 3, 2)`` (pixel column, row) with ``colours`` ``(T, 3)``, in order.

    Pixel centres inside a triangle (or on its edge) take its colour; later triangles paint
    over earlier ones. All triangles are tested on one window the size of the largest one, so
    the work is a few vectorised operations whatever the number of triangles.
    """
    if len(tris) == 0:
        return
    h, w = img.shape[:2]
    lo = np.floor(tris.min(axis=1)).astype(np.int64)  # (T, 2)
    hi = np.ceil(tris.max(axis=1)).astype(np.int64)
    span = int(min(max((hi - lo).max(), 1), max(h, w)))
    offs = np.arange(span + 1)
    cols = lo[:, 0, None, None] + offs[None, None, :]  # (T, 1, S)
    rows = lo[:, 1, None, None] + offs[None, :, None]  # (T, S, 1)
    px, py = cols + 0.5, rows + 0.5
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]

    def edge(p, q):
        return ((q[:, 0] - p[:, 0])[:, None, None] * (py - p[:, 1, None, None])
                - (q[:, 1] - p[:, 1])[:, None, None] * (px - p[:, 0, None, None]))

    e0, e1, e2 = edge(a, b), edge(b, c), edge(c, a)
    inside = ((e0 >= 0) & (e1 >= 0) & (e2 >= 0)) | ((e0 <= 0) & (e1 <= 0) & (e2 <= 0))
    inside &= (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
    t_idx, r_idx, c_idx = np.nonzero(inside)
    img[rows[t_idx, r_idx, 0], cols[t_idx, 0, c_idx]] = colours[t_idx]


def write_video(outcome, path: str, fps: int = 30, frame_size: int = 224,
                every: int = 1) -> str:
    """Write the whole duel (timesteps 0..n, every ``every``-th) as a GIF or MP4 at ``path``.

    Needs the ``video`` extra (``pip install 'game-wrestling[video]'``): imageio and Pillow
    for GIF, imageio-ffmpeg for MP4. Returns ``path``.
    """
    try:
        import imageio.v3 as iio
    except ImportError:  # pragma: no cover - depends on the extra
        raise RuntimeError(
            "writing a video needs imageio: pip install 'game-wrestling[video]'"
        ) from None
    record = outcome.trajectory if not isinstance(outcome, DuelRecord) else outcome
    renderer = ArenaRenderer(frame_size)
    steps = list(range(0, len(record.red), max(1, every)))
    frames = renderer.render(record, steps)
    if str(path).lower().endswith(".gif"):
        iio.imwrite(path, frames, duration=1000 / fps * max(1, every), loop=0)
    else:
        iio.imwrite(path, frames, fps=fps / max(1, every))
    return str(path)
