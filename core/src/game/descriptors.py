"""Generic descriptors: an evaluator's features, or downsampled frames from its renderer.

Domain-specific descriptors live in the domain plugins; vision embedding models in game-clip.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .components import Descriptor, Evaluator, Renderer
from .model import Outcome

METRICS = ("cosine", "euclidean")


def _check_metric(metric: str) -> str:
    if metric not in METRICS:
        raise ValueError(f"unknown metric {metric!r}; choose from: {', '.join(METRICS)}")
    return metric


class FeaturesDescriptor(Descriptor):
    """The concatenation of named evaluator features (all declared ones when ``names`` is '').

    With ``per_side``, every named feature is Red's half then Blue's half (e.g. both
    allocations); the behaviour is then all Red halves, then all Blue halves, and each side's
    archives hold its own (see :attr:`Descriptor.per_side`).

    Unbounded: the evaluator contract declares features' lengths, not their ranges, so
    ``bounds`` is None unless given (``bounds``: one ``(low, high)`` per dimension of the
    behaviour, as :attr:`Descriptor.bounds`; a subclass that knows its features' ranges gives
    them). Labels are the features' names (``mana[2]`` for the third number of ``mana``, a
    feature of length 1 by its name alone), in the behaviour's order.
    """

    def __init__(self, names: str = "", metric: str = "euclidean", per_side: bool = False,
                 bounds: Sequence[tuple[float, float]] | None = None):
        self.metric = _check_metric(metric)
        self._names = [n.strip() for n in names.split(",") if n.strip()]
        self.needs = frozenset(self._names)
        self.per_side = per_side
        self.bounds = None if bounds is None else tuple((lo, hi) for lo, hi in bounds)

    def bind(self, evaluator: Evaluator, renderer: Renderer | None) -> None:
        """Take all declared features when none were named, and size ``dim``."""
        if not self._names:
            self._names = sorted(evaluator.features)
            self.needs = frozenset(self._names)
        if self.per_side:
            odd = [n for n in self._names if int(evaluator.features.get(n, 0)) % 2]
            if odd:
                raise ValueError(f"descriptor.per_side splits every feature into Red's and "
                                 f"Blue's halves, but {', '.join(odd)} has an odd length")
        self.dim = sum(int(evaluator.features.get(n, 0)) for n in self._names)
        parts = [[n if int(evaluator.features.get(n, 0)) == 1 else f"{n}[{i}]"
                  for i in range(int(evaluator.features.get(n, 0)))] for n in self._names]
        if self.per_side:  # all Red halves, then all Blue halves, as describe orders them
            parts = [p[: len(p) // 2] for p in parts] + [p[len(p) // 2:] for p in parts]
        self.labels = tuple(label for part in parts for label in part)

    def describe(self, outcomes: Sequence[Outcome], frames: np.ndarray | None) -> np.ndarray:
        """``(batch, dim)`` float32: the features of each outcome, concatenated."""
        rows = []
        for o in outcomes:
            parts = [np.ravel(np.asarray(o.features[n], dtype=np.float32)) for n in self._names]
            if self.per_side:
                parts = ([p[: len(p) // 2] for p in parts] + [p[len(p) // 2:] for p in parts])
            rows.append(np.concatenate(parts))
        return np.stack(rows).astype(np.float32) if rows else np.zeros((0, self.dim), np.float32)


class PixelsDescriptor(Descriptor):
    """Frames average-pooled to ``resolution``², scaled to [0, 1], flattened, concatenated.

    A cheap, domain-agnostic stand-in for a vision embedding model: it needs no weights, so it
    works everywhere, but it compares pixels, not what they depict. Bounds [0, 1] in every
    dimension (means of uint8 values over 255).
    """

    def __init__(self, frames: int = 5, resolution: int = 16, grayscale: bool = False,
                 metric: str = "cosine"):
        if frames < 1 or resolution < 1:
            raise ValueError("descriptor.frames and descriptor.resolution must be >= 1")
        self.metric = _check_metric(metric)
        self.n_frames = frames
        self.resolution = resolution
        self.grayscale = grayscale
        self.dim = frames * resolution * resolution * (1 if grayscale else 3)
        self.bounds = ((0.0, 1.0),) * self.dim

    def bind(self, evaluator: Evaluator, renderer: Renderer | None) -> None:
        """Check the renderer's frames can be pooled to the resolution."""
        if renderer is not None:
            h, w = renderer.frame_shape[:2]
            if h < self.resolution or w < self.resolution:
                raise ValueError(
                    f"descriptor.resolution {self.resolution} exceeds the frame size {h}x{w}"
                )

    def describe(self, outcomes: Sequence[Outcome], frames: np.ndarray | None) -> np.ndarray:
        """``(batch, dim)`` float32 from ``frames`` ``(batch, n_frames, H, W, 3)`` uint8."""
        if frames is None:
            raise ValueError("the pixels descriptor needs frames")
        b, f, h, w, c = frames.shape
        r = self.resolution
        # crop to a multiple of r, then average r x r blocks
        hh, ww = (h // r) * r, (w // r) * r
        x = frames[:, :, :hh, :ww].astype(np.float32)
        x = x.reshape(b, f, r, hh // r, r, ww // r, c).mean(axis=(3, 5)) / 255.0
        if self.grayscale:
            x = x.mean(axis=-1)
        return x.reshape(b, -1).astype(np.float32)
