"""The wrestling duel as a GAME evaluator: fitness, per-duel metrics, and the trajectory.

Fitness (zero-sum): at each of the ``steps`` timesteps (1..steps, after each step), the robot
whose centre of mass is horizontally closer to the centre of the arena (x = 0) scores one
point; when both are equally close (within :data:`~game_wrestling.physics.TIE_TOLERANCE`)
each scores half. A robot's fitness is its points divided by ``steps``, a multiple of
``1 / (2 steps)``, and Red + Blue = 1 exactly in floating point (checked for every score up to
500 steps). A robot against an identical robot is a draw (0.5 each) by symmetry.

Features every valid outcome carries (lengths for the default ``grid`` 5, ``probes`` 5):

==================  ======  ==================================================================
feature             length  meaning
==================  ======  ==================================================================
``velocity``        2       Red's and Blue's mean velocity toward the centre over the duel
                            (net horizontal displacement of the centre of mass toward x = 0,
                            divided by the duel's duration), voxels per second. The paper's
                            quality measure is the mean of the two: fitness is relative, a
                            fast robot is good against any opponent.
``speed``           2       Red's and Blue's mean horizontal speed: the mean over timesteps of
                            the absolute change of the centre of mass's x, divided by the
                            timestep, voxels per second (the reference's velocity, "mean of
                            abs(delta COM x)" scaled to its simulator's time; the wrestling
                            study colours its PCA with the mean of the two)
``height``          2       each robot's mean centre-of-mass height, voxels (posture)
``bounce``          2       each robot's standard deviation of centre-of-mass height, voxels
                            (hopping or rocking rather than crawling)
``voxel_positions`` 500     both robots' voxel-centre positions at ``probes`` evenly spaced
                            timesteps, ``(probes, 2 robots, grid*grid voxels, xy)`` flattened,
                            Red first, voxels in row-major order of each robot's own grid;
                            an empty voxel is at its robot's centre of mass (see
                            :mod:`game_wrestling.descriptors`)
==================  ======  ==================================================================

Matchup seeds are not used: the simulation is deterministic, so a duel is the same whatever
its seed, in any process and any batch.
"""

from __future__ import annotations

import time
from collections import OrderedDict
from collections.abc import Sequence

import attrs
import numpy as np
from game import Evaluator, Matchup, Outcome, frame_timesteps

from .morphology import ENCODING, as_grid, invalid_reason
from .physics import (
    AMPLITUDE,
    ARENA,
    ITERATIONS,
    PERIOD,
    RESPONSE,
    STEPS,
    SUBSTEPS,
    TIE_TOLERANCE,
    TIMESTEP,
    BlowUp,
    BodyPlan,
    Params,
    plan_body,
    simulate,
)

TRAJECTORY = "wrestling-points"
_PLAN_CACHE = 1024


@attrs.frozen(eq=False)
class DuelRecord:
    """What the renderer needs to draw a duel, in world coordinates, Red on the left.

    Attributes:
        red: ``(steps + 1, P_red, 2)`` float32, Red's point masses at timesteps 0..steps.
        blue: ``(steps + 1, P_blue, 2)`` float32, Blue's.
        red_voxels: ``(V_red, 4)`` int16, indices into ``red`` of each voxel's corners
            (top-left, top-right, bottom-left, bottom-right in Red's own grid).
        red_types: ``(V_red,)`` int8, each voxel's type.
        blue_voxels: ``(V_blue, 4)`` int16, as ``red_voxels`` (in Blue's own grid, which is
            drawn mirrored).
        blue_types: ``(V_blue,)`` int8.
    """

    red: np.ndarray
    blue: np.ndarray
    red_voxels: np.ndarray
    red_types: np.ndarray
    blue_voxels: np.ndarray
    blue_types: np.ndarray


class Duel(Evaluator):
    """Plays wrestling duels on pymunk (see :mod:`game_wrestling.physics` for the model).

    Attributes:
        stats: ``{"duels", "build_seconds", "step_seconds", "total_seconds"}`` accumulated by
            this process: time building pymunk spaces, inside pymunk's ``space.step``, and in
            whole simulations (for benchmarks).
        clock: the clock those times are read from (``time.perf_counter``).
    """

    phenotype = ENCODING
    trajectory = TRAJECTORY

    def __init__(self, grid: int = 5, steps: int = STEPS, substeps: int = SUBSTEPS,
                 iterations: int = ITERATIONS, period: int = PERIOD,
                 amplitude: float = AMPLITUDE, arena: float = ARENA, probes: int = 5,
                 response: float = RESPONSE):
        for name, value, least in (("grid", grid, 1), ("steps", steps, 1),
                                   ("substeps", substeps, 1), ("iterations", iterations, 1),
                                   ("period", period, 2), ("probes", probes, 1)):
            if value < least:
                raise ValueError(f"domain.{name} must be at least {least}, got {value}")
        if not 0 <= amplitude < 1:
            raise ValueError(f"domain.amplitude must be in [0, 1), got {amplitude}")
        if not 0 < response <= 1:
            raise ValueError(f"domain.response must be in (0, 1], got {response}")
        if arena < 4 * grid:
            raise ValueError(f"domain.arena must be at least 4 * grid = {4 * grid} voxels")
        self.grid = grid
        self.n_steps = steps
        self.params = Params(steps=steps, substeps=substeps, period=period,
                             amplitude=float(amplitude), arena=float(arena),
                             iterations=iterations, response=float(response))
        self.probe_steps = tuple(frame_timesteps(steps, probes))
        n = grid * grid
        self.features = {"velocity": 2, "speed": 2, "height": 2, "bounce": 2,
                         "voxel_positions": len(self.probe_steps) * 2 * n * 2}
        # the record: both robots' (grid + 1)^2 point masses at every step, float32
        self.outcome_bytes = 2 * (steps + 1) * (grid + 1) ** 2 * 2 * 4
        self.stats = {"duels": 0, "build_seconds": 0.0, "step_seconds": 0.0,
                      "total_seconds": 0.0}
        self.clock = time.perf_counter  # benchmarks set time.thread_time (CPU time)
        self._plans: OrderedDict[bytes, BodyPlan] = OrderedDict()

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_plans"] = OrderedDict()  # a cache: workers build their own
        return state

    def _plan(self, grid: np.ndarray) -> BodyPlan:
        key = grid.tobytes()
        plan = self._plans.get(key)
        if plan is None:
            plan = plan_body(grid, self.params)
            self._plans[key] = plan
            if len(self._plans) > _PLAN_CACHE:
                self._plans.popitem(last=False)
        else:
            self._plans.move_to_end(key)
        return plan

    def evaluate(self, matchups: Sequence[Matchup]) -> list[Outcome]:
        """One outcome per matchup, in order; invalid (never raised) for bad robots or blow-ups."""
        return [self._duel(m) for m in matchups]

    def _duel(self, m: Matchup) -> Outcome:
        try:
            red, blue = as_grid(m.red, self.grid), as_grid(m.blue, self.grid)
        except ValueError as exc:
            return Outcome.invalid(f"bad robot: {exc}")
        for side, g in (("red", red), ("blue", blue)):
            reason = None if g.tobytes() in self._plans else invalid_reason(g)  # cached: valid
            if reason is not None:
                return Outcome.invalid(f"bad {side} robot: {reason}")
        # one canonical order (smaller genome on the left) so that A vs B and B vs A are one
        # simulation and its mirror image
        swap = blue.tobytes() < red.tobytes()
        left, right = (blue, red) if swap else (red, blue)
        plan_l, plan_r = self._plan(left), self._plan(right)
        try:
            sim = simulate(plan_l, plan_r, self.params, self.clock)
        except BlowUp as exc:
            return Outcome.invalid(str(exc))
        except Exception as exc:  # an engine error is one bad duel, not a failed batch
            return Outcome.invalid(f"simulation error: {type(exc).__name__}: {exc}")
        self.stats["duels"] += 1
        self.stats["build_seconds"] += sim.build_seconds
        self.stats["step_seconds"] += sim.step_seconds
        self.stats["total_seconds"] += sim.total_seconds
        pts_l, pts_r = sim.points[:, :sim.n_left], sim.points[:, sim.n_left:]
        if swap:  # mirror the world: Red becomes the left robot again
            red_pts, blue_pts = _mirror(pts_r), _mirror(pts_l)
            plan_red, plan_blue = plan_r, plan_l
        else:
            red_pts, blue_pts = pts_l, pts_r
            plan_red, plan_blue = plan_l, plan_r
        return self._outcome(red_pts, blue_pts, plan_red, plan_blue,
                             identical=red.tobytes() == blue.tobytes())

    def _outcome(self, red_pts: np.ndarray, blue_pts: np.ndarray, plan_red: BodyPlan,
                 plan_blue: BodyPlan, identical: bool) -> Outcome:
        steps = self.n_steps
        com_red = centre_of_mass(red_pts, plan_red.mass)  # (steps + 1, 2)
        com_blue = centre_of_mass(blue_pts, plan_blue.mass)
        if identical:
            f_red = f_blue = 0.5
        else:
            f_red, f_blue = closer_fractions(np.abs(com_red[1:, 0]), np.abs(com_blue[1:, 0]))
        duration = steps * TIMESTEP
        velocity = np.array([(com_red[-1, 0] - com_red[0, 0]) / duration,
                             -(com_blue[-1, 0] - com_blue[0, 0]) / duration])
        speed = np.array([np.abs(np.diff(com_red[:, 0])).mean() / TIMESTEP,
                          np.abs(np.diff(com_blue[:, 0])).mean() / TIMESTEP])
        height = np.array([com_red[1:, 1].mean(), com_blue[1:, 1].mean()])
        bounce = np.array([com_red[1:, 1].std(), com_blue[1:, 1].std()])
        probes = np.array(self.probe_steps)
        positions = np.stack([
            voxel_centres(red_pts[probes], plan_red, com_red[probes], self.grid),
            voxel_centres(blue_pts[probes], plan_blue, com_blue[probes], self.grid),
        ], axis=1)  # (probes, 2, grid*grid, 2)
        record = DuelRecord(
            red=red_pts.astype(np.float32), blue=blue_pts.astype(np.float32),
            red_voxels=plan_red.voxels.astype(np.int16), red_types=plan_red.voxel_types,
            blue_voxels=plan_blue.voxels.astype(np.int16), blue_types=plan_blue.voxel_types,
        )
        return Outcome(
            f_red, f_blue,
            features={"velocity": velocity, "speed": speed, "height": height, "bounce": bounce,
                      "voxel_positions": positions.astype(np.float32).ravel()},
            trajectory=record,
        )


def _mirror(points: np.ndarray) -> np.ndarray:
    out = points.copy()
    out[..., 0] = -out[..., 0]  # negation is exact: the mirror image loses nothing
    return out


def centre_of_mass(points: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """``(T, 2)`` mass-weighted centres of ``points`` ``(T, P, 2)`` with ``mass`` ``(P,)``."""
    return np.matmul(mass / mass.sum(), points)  # (P,) @ (T, P, 2) -> (T, 2)


def closer_fractions(d_red: np.ndarray, d_blue: np.ndarray) -> tuple[float, float]:
    """Each side's share of the timesteps it is closer to the centre (ties: half each).

    ``d_red``, ``d_blue`` are ``(T,)`` distances; the two shares sum to 1 exactly.
    """
    red_closer = int(np.count_nonzero(d_red < d_blue - TIE_TOLERANCE))
    blue_closer = int(np.count_nonzero(d_blue < d_red - TIE_TOLERANCE))
    ties = len(d_red) - red_closer - blue_closer
    # half-points are integers: (2 r + t) / (2 T) is exact, and the two add up to 1
    total = 2 * len(d_red)
    return (2 * red_closer + ties) / total, (2 * blue_closer + ties) / total


def voxel_centres(points: np.ndarray, plan: BodyPlan, com: np.ndarray, grid: int) -> np.ndarray:
    """``(T, grid*grid, 2)`` voxel centres in the robot's grid slots, empty slots at ``com``.

    Args:
        points: ``(T, P, 2)`` the robot's point masses.
        plan: the robot's body plan (its voxels' corners and grid cells).
        com: ``(T, 2)`` the robot's centre of mass at the same timesteps.
    """
    out = np.repeat(com[:, None, :], grid * grid, axis=1)
    cells = np.flatnonzero(plan.grid.ravel())
    out[:, cells] = points[:, plan.voxels].mean(axis=2)
    return out

