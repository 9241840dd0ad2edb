"""The Parabellum domain's own behaviour descriptors: ``positions`` and ``handcrafted``.

``positions`` (Euclidean, 2560-D by default; the paper's "GAME-SO (Positions)"): every unit's
position at steps 25, 50, 75 and 100, ``4 x 320 x 2``, from the evaluator's ``unit_positions``
feature. Coordinates are divided by the map size, so each is in [0, 1] and the distance
between two behaviours is how far (in map widths) the units are from one another. A dead
unit keeps the position where it fell: its slot then moves no more, which is what a video of
the battle would show up to its disappearance, and keeps the dimension fixed. Units keep
their order (Red's first, by type), so slot ``k`` is the same unit in every duel.

``handcrafted`` (Euclidean, 2-D; the paper's "GAME-SO (Handcrafted)"): the average remaining
health of both sides at the end (as a fraction of the start, in [0, 1]) and the time until one
side is wiped out, or the end of the battle, divided by the number of steps (in (0, 1]).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from game.components import Descriptor
from game.descriptors import FeaturesDescriptor


class Positions(FeaturesDescriptor):
    """All units' positions at the evaluator's probe steps, in map widths.

    The evaluator's ``unit_positions`` feature as it is (the core's ``features`` descriptor with
    that one name).
    """

    def __init__(self):
        super().__init__(names="unit_positions")


class Handcrafted(Descriptor):
    """Average remaining health and time until a side is wiped out, both in [0, 1]."""

    metric = "euclidean"
    needs = frozenset({"remaining_health", "end_step"})
    dim = 2

    def __init__(self):
        self.n_steps = 100

    def bind(self, evaluator, renderer) -> None:
        """The time is divided by the evaluator's number of steps."""
        self.n_steps = int(evaluator.n_steps)

    def describe(self, outcomes: Sequence, frames: np.ndarray | None) -> np.ndarray:
        """``(batch, 2)`` float32: (mean remaining health, end step / steps)."""
        rows = [(float(np.mean(o.features["remaining_health"])),
                 float(np.asarray(o.features["end_step"]).ravel()[0]) / self.n_steps)
                for o in outcomes]
        return np.asarray(rows, dtype=np.float32).reshape(len(rows), 2)
