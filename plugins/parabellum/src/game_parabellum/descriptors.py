"""The Parabellum domain's own behaviour descriptors: ``positions`` and ``handcrafted``.

``positions`` (Euclidean, 2560-D by default; the paper's "GAME-SO (Positions)"): every unit's
position at steps 25, 50, 75 and 100, ``4 x 320 x 2``, from the evaluator's ``unit_positions``
feature. Coordinates are divided by the map size, so each is in [0, 1] and the distance
between two behaviours is how far (in map widths) the units are from one another. A dead
unit keeps the position where it fell: its slot then moves no more, which is what a video of
the battle would show up to its disappearance, and keeps the dimension fixed. Units keep
their order (Red's first, by type), so slot ``k`` is the same unit in every duel.

``positions`` has no reference code (the authors' repository does not hold it), so it is ours
as defined above.

``handcrafted`` (the paper's "GAME-SO (Handcrafted)": "the average remaining health and the
time before completion (i.e., one side wins or 100 steps timeout)"), ``descriptor.variant``:

- ``reference`` (the default): as the reference code defines it, each side's own pair
  [mean over the side's units of health / maximum health when the battle is decided,
  end step / steps] with the cosine distance. It describes one side, so it is ``per_side``
  (:attr:`game.components.Descriptor.per_side`): the duel's behaviour is Red's pair then
  Blue's, ``[red health, time, blue health, time]``, and each side's archives hold only its
  own pair. It reads the evaluator's ``mean_health`` (taken at ``end_step``, where the
  reference takes it) and ``end_step``. The time is the number of steps played (the step at
  which a side's last unit fell, or ``steps``); the reference divides the 0-based index of
  that step, one less, so a decided battle's time here is 1/100 above the reference's (both
  are 1 for a battle that runs to the end).
- ``ours`` (before the reference was read): one pair for the duel, [the mean of Red's and
  Blue's remaining health as fractions of their total starting health at the end, end step /
  steps], Euclidean, shared by both sides. Kept for its distance: the cosine distance between
  two non-negative pairs sees only their angle, so under it the reference's 2-D descriptor is
  in effect 1-D (the ratio of health to time: an untouched side at the time limit, (1, 1), is
  the same behaviour as a half-dead side that won at step 50, (0.5, 0.5)), where Euclidean
  keeps both numbers.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from game import Descriptor, FeaturesDescriptor


class Positions(FeaturesDescriptor):
    """All units' positions at the evaluator's probe steps, in map widths.

    The evaluator's ``unit_positions`` feature as it is (the core's ``features`` descriptor with
    that one name). Bounds [0, 1]: the battle keeps every unit on the map.
    """

    def __init__(self):
        super().__init__(names="unit_positions")

    def bind(self, evaluator, renderer) -> None:
        """Size ``dim`` to the evaluator's units and probes; bounds [0, 1] in each."""
        super().bind(evaluator, renderer)
        self.bounds = ((0.0, 1.0),) * self.dim


#: ``descriptor.variant`` of ``handcrafted``: the reference's (default), or ours before it
VARIANTS = ("reference", "ours")


class Handcrafted(Descriptor):
    """Remaining health and time until a side is wiped out (see the module docstring).

    ``variant="reference"``: ``[red mean health, time, blue mean health, time]``, cosine,
    ``per_side``. ``variant="ours"``: ``[mean remaining health of both sides, time]``,
    Euclidean, shared by both sides.

    Bounds [0, 1] in every dimension: health is kept within [0, its maximum] by the battle,
    and the end step is 1 to the number of steps.
    """

    metric = "cosine"
    needs = frozenset({"mean_health", "end_step"})
    dim = 4
    per_side = True
    bounds = ((0.0, 1.0),) * 4
    labels = ("mean health (Red)", "time to decision", "mean health (Blue)",
              "time to decision")

    def __init__(self, variant: str = "reference"):
        if variant not in VARIANTS:
            raise ValueError(f"descriptor.variant must be one of {', '.join(VARIANTS)}, "
                             f"got {variant!r}")
        self.variant = variant
        if variant == "ours":
            self.metric, self.dim, self.per_side = "euclidean", 2, False
            self.needs = frozenset({"remaining_health", "end_step"})
            self.bounds = ((0.0, 1.0),) * 2
            self.labels = ("remaining health", "time to decision")
        self.n_steps = 100

    def bind(self, evaluator, renderer) -> None:
        """The time is divided by the evaluator's number of steps."""
        self.n_steps = int(evaluator.n_steps)

    def describe(self, outcomes: Sequence, frames: np.ndarray | None) -> np.ndarray:
        """``(batch, dim)`` float32: each side's (mean health, end step / steps) for the
        reference variant, (mean remaining health of both, end step / steps) for ours."""
        rows = []
        for o in outcomes:
            time = float(np.asarray(o.features["end_step"]).ravel()[0]) / self.n_steps
            if self.variant == "ours":
                rows.append((float(np.mean(o.features["remaining_health"])), time))
            else:
                red, blue = (float(h) for h in np.asarray(o.features["mean_health"]).ravel())
                rows.append((red, time, blue, time))
        return np.asarray(rows, dtype=np.float32).reshape(len(rows), self.dim)
