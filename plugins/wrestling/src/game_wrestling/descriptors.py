"""The wrestling domain's own behaviour descriptors: ``positions`` and ``handcrafted``.

``positions`` (Euclidean, 500-D by default): both robots' voxel-centre positions at the
evaluator's ``probes`` timesteps (5, evenly spaced, the last at the end of the duel), in arena
coordinates, flattened. It describes what a video would show (where each robot is and what
shape it has at a few moments) without a vision model. The dimension is fixed: every robot has
``grid * grid`` slots in the row-major order of its own grid; an empty voxel sits at its
robot's centre of mass, so it adds no spread of its own and adding or removing a voxel moves
one slot by at most a few voxels instead of from an arbitrary origin. Euclidean, because the
numbers are positions in one shared frame: the distance between two behaviours is how far the
voxels are from one another (cosine would compare directions from the arena's centre, which
mean nothing here).

``handcrafted`` (Euclidean, 6-D): for Red then Blue, the mean velocity toward the centre, the
mean height of the centre of mass and its standard deviation (bounce), each divided by a fixed
scale (:data:`SCALES`, about the 95th percentile over random duels) so that the three kinds
weigh alike. Velocity is the paper's measure of quality and what its vision embedding's main
axis captured; height is posture (tall or flat bodies, lifted or dragged); bounce separates
hopping and rocking gaits from crawling ones. Time spent ahead is left out: it is the fitness.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from game import Descriptor, FeaturesDescriptor

from .physics import ARENA, ESCAPE, RADIUS, STEPS, TIMESTEP

#: divisors of velocity (voxels/s), height (voxels) and bounce (voxels)
SCALES = {"velocity": 1.0, "height": 2.0, "bounce": 0.2}


class Positions(FeaturesDescriptor):
    """Voxel-centre positions of both robots at the evaluator's probe timesteps.

    The evaluator's ``voxel_positions`` feature as it is (the core's ``features`` descriptor with
    that one name).
    """

    def __init__(self):
        super().__init__(names="voxel_positions")


def handcrafted_bounds(arena: float, steps: int) -> tuple[tuple[float, float], ...]:
    """The (low, high) of each of ``handcrafted``'s 6 numbers, from the arena a valid duel
    stays in (a point mass beyond it is a blow-up, an invalid outcome): every point mass is
    within ``arena / 2 + ESCAPE`` of the centre and above ``-RADIUS - ESCAPE`` at every step,
    so a centre of mass moves at most twice that half-width over the duel, and sits no lower;
    height has no upper bound the duel checks at every step, nor bounce."""
    half = arena / 2 + ESCAPE
    speed = 2 * half / (steps * TIMESTEP) / SCALES["velocity"]
    floor = (-RADIUS - ESCAPE) / SCALES["height"]
    one = ((-speed, speed), (floor, math.inf), (0.0, math.inf))
    return one + one


class Handcrafted(Descriptor):
    """Each robot's velocity toward the centre, mean height and bounce, scaled.

    Bounds from the arena (:func:`handcrafted_bounds`, sized to the evaluator's arena and
    steps in :meth:`bind`); clipped, not invalid, outside them: only the rounding of a centre
    of mass can pass them.
    """

    metric = "euclidean"
    needs = frozenset(SCALES)
    dim = 6
    bounds = handcrafted_bounds(ARENA, STEPS)
    labels = ("velocity (Red)", "height (Red)", "bounce (Red)", "velocity (Blue)",
              "height (Blue)", "bounce (Blue)")
    out_of_bounds = "clip"

    def bind(self, evaluator, renderer) -> None:
        """Size the bounds to the evaluator's arena and number of steps."""
        params = evaluator.params
        self.bounds = handcrafted_bounds(float(params.arena), int(params.steps))

    def describe(self, outcomes: Sequence, frames: np.ndarray | None) -> np.ndarray:
        """``(batch, 6)`` float32: (velocity, height, bounce) of Red, then of Blue."""
        rows = [
            np.concatenate([np.asarray(o.features[k], dtype=np.float64) / s
                            for k, s in SCALES.items()])[[0, 2, 4, 1, 3, 5]]
            for o in outcomes
        ]
        return np.asarray(rows, dtype=np.float32).reshape(len(rows), self.dim)
