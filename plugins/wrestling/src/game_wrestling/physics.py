"""The wrestling simulation: two mass-spring soft robots in a walled arena, on pymunk.

Model
-----
Each robot is a grid of unit voxels (length unit: one voxel edge). A point mass sits at every
voxel corner, shared between neighbouring voxels; every voxel has six damped springs: four
edges and two diagonals. Springs in parallel (the edge two neighbours share) are merged into
one with the summed stiffness and the stiffness-weighted rest length, the same force for
fewer constraints. Point masses are pymunk circles (infinite moment: they slide, never roll)
that collide with the ground, the walls and the other robot, never with their own robot (one
collision group per robot). Actuated voxels change the rest length of their horizontal
(types 3, 5) or vertical (4, 6) edges to ``1 + g a sin(2 pi t / period)`` (``1 - ...`` for
the anti-phase types 5 and 6) at every timestep, and their diagonals to ``sqrt(edge^2 + 1)``
so that an actuator changes its surface without fighting its own diagonals. ``a`` is the
paper's target amplitude (0.4) and ``g`` (:func:`response_gain`) the share of it an EvoGym
actuator reaches: EvoGym moves an actuated edge only part of the way to its target at each
physics update (see ``RESPONSE`` below), which at a period of 12 steps gives 0.33 of the
target's swing. Without it (``domain.response=1``, this plugin's first behaviour) the
stiff springs follow the full swing, three times EvoGym's stroke and stroke rate, and a
column of four vertical actuators hopped 17 voxels high on average.

Physical constants (voxel = 1 length unit, time in seconds)
-----------------------------------------------------------
=====================  ==========  ===========================================================
constant               value       why
=====================  ==========  ===========================================================
``TIMESTEP``           1/30 s      one duel step: the period of 12 steps is 0.4 s (2.5 Hz) and
                                   a duel 6.7 s; with the full swing (``RESPONSE`` 1) a good
                                   walker crossed the 12 voxels to the centre in about 100
                                   steps, with EvoGym's response it covers about 7 in 200
``SUBSTEPS``           4           pymunk steps per timestep (h = 1/120 s). The stiffest mode
                                   of a rigid body (omega_max ~ 195 rad/s, from the linearised
                                   stiffness matrix) needs omega h < 2 to be integrated, which
                                   4 is the fewest to give (1.6). 2 and 3 run without
                                   blow-ups, but only because the exactly integrated spring
                                   damping absorbs the unresolved modes; 1 blows up.
``ITERATIONS``         10          solver iterations per pymunk step (pymunk's default):
                                   contact penetration is alike at 4, 6, 10 and 20, and 6
                                   would save only ~4 % of a duel's time
``VOXEL_MASS``         1.0         per voxel, split equally over its 4 corners, so a corner
                                   shared by more voxels carries more springs and more mass
``K_RIGID``            3000        rigid (type 1): 7.5x soft; twice this still runs the stress
                                   set of extreme bodies without a blow-up
``K_SOFT``             400         soft (type 2): visibly compliant, yet a 5-voxel column
                                   holds its own weight (a few % sag)
``K_ACTUATED``         1000        actuated voxels (3-6): a 40 % stroke pushes with ~400 units
                                   of force, far above a voxel's weight (9.81), while contact
                                   can still squeeze them
``DAMPING_RATIO``      0.3         each spring's damping, as a fraction of the critical
                                   damping of its two point masses (pymunk integrates the
                                   damping exactly over a step)
``AIR_DAMPING``        0.9         pymunk ``space.damping``, the velocity kept after 1 s: light
                                   drag that stops resonant pumping from running away
``GRAVITY``            9.81        voxel/s^2 (a voxel is 1 m)
``FRICTION``           1.0         point masses; pymunk multiplies the two shapes' values, so
                                   robots grip each other with 1.0 ...
``GROUND_FRICTION``    0.5         ... and the ground (and walls) with 0.5: at 1.0 only about
                                   half the random robots move more than a voxel
``AMPLITUDE``          0.4         the target swing, 0.6-1.4 of rest length (the paper's
                                   ``1 + 0.4 sin``)
``RESPONSE``           0.165       the share of the way to its target an actuated edge moves
                                   per timestep, EvoGym's: each of its 30 physics updates per
                                   step sets the rest length to the current length plus 0.006
                                   of the gap to the target, 1 - 0.994^30 = 0.165 per step.
                                   The edge follows a first-order lag: at period 12 it reaches
                                   ``g`` = 0.33 of the target swing (0.87-1.13 of rest), 1.9
                                   steps late; the lag, common to all actuators, is dropped
                                   (the swing starts at phase 0, as before). 1 = no lag
``PERIOD``             12          timesteps per actuation cycle (the paper's choice)
``RADIUS``             0.3         collision radius of a point mass; > 1/4, so an opponent's
                                   corner cannot slip between the two corners of an edge
``ARENA``              30          arena width in voxels: point masses live in [-15, 15]
``WALL_GAP``           0.5         start distance from the wall: a point mass touching wall and
                                   ground at once makes pymunk's result depend on the order of
                                   its two contacts, which broke the mirror symmetry
=====================  ==========  ===========================================================

The benchmark (``benchmarks/wrestling.py``) measures how many random robots move and how fast
duels run, ``benchmarks/wrestling_heights.py`` how high robots go; the plugin's README quotes
the figures.

Time scale against EvoGym (its source: 30 RK4 updates of 1e-4 s a step, gravity 110 with
cells of 0.1, so 1100 voxels/s^2): a step is 3 ms there and 1/30 s here, but what sets a
hop is gravity against the actuation period, ``g T^2``: 1100 x 0.036^2 = 1.43 voxels there,
9.81 x 0.4^2 = 1.57 here, alike. The difference was the stroke: EvoGym's actuators lag their
target (``RESPONSE``) and reach a third of it, ours reached all of it. Energy: a passive robot
dropped onto the ground never gains mechanical energy (kinetic with the time-centred
velocity, + gravitational + spring; ``tests/wrestling/test_physics.py``): the integrator is
not where hops come from.

Symmetry
--------
The arena is symmetric about x = 0 and built from mirrored halves (the ground is two segments
starting at x = 0), the right robot is the left robot's construction with x negated, and both
robots start clear of the walls: two robots that are mirror images of each other stay exactly
mirror images until they touch (bit for bit; checked in the tests). On top of that,
:class:`~game_wrestling.duel.Duel` always plays a pair in one canonical order and mirrors the
result, so A vs B and B vs A are the same simulation and their fitnesses mirror exactly.

Blow-ups: a non-finite position, a point mass outside the arena (more than ``ESCAPE`` beyond a
wall or below the ground, or over the walls), or a spring stretched past ``MAX_STRETCH`` times
(or squeezed below ``MIN_STRETCH`` times) its rest length makes the duel invalid, with the
reason; :func:`simulate` raises :class:`BlowUp` and the evaluator turns it into an invalid
outcome.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence

import attrs
import numpy as np
import pymunk

try:  # bulk reads of body positions (pymunk >= 6.6); fall back to one read per body
    from pymunk import batch as _batch
except ImportError:  # pragma: no cover - depends on the installed pymunk
    _batch = None

from .morphology import ACTUATED, ANTI_PHASE, EMPTY, HORIZONTAL

TIMESTEP = 1.0 / 30.0
SUBSTEPS = 4
ITERATIONS = 10
VOXEL_MASS = 1.0
K_RIGID = 3000.0
K_SOFT = 400.0
K_ACTUATED = 1000.0
DAMPING_RATIO = 0.3
AIR_DAMPING = 0.9
GRAVITY = 9.81
FRICTION = 1.0  # point masses (robot-robot contacts: 1.0 x 1.0)
GROUND_FRICTION = 0.5  # the ground and walls (robot-ground contacts: 1.0 x 0.5)
AMPLITUDE = 0.4
RESPONSE = 1.0 - (1.0 - 0.006) ** 30  # EvoGym: 30 updates a step, 0.006 of the gap each
PERIOD = 12
RADIUS = 0.3
ARENA = 30.0
STEPS = 200  # timesteps per duel (the paper's)
MAX_STRETCH = 3.0  # a spring longer than this times its rest length is a blow-up
MIN_STRETCH = 0.05  # ... and one shorter than this (a voxel crushed flat)
ESCAPE = 1.0  # how far beyond a wall (voxels) a point mass may be before the duel is invalid
WALL_HEIGHT = 40.0  # voxels; a point mass above the walls is a blow-up
NAN_EVERY = 4  # timesteps between checks for NaN (the trajectory is checked in full at the end)
WALL_GAP = 0.5  # voxels between a wall and its robot at the start: no contact to begin with
TIE_TOLERANCE = 1e-9  # voxels: distances to the centre closer than this are a tie

#: the corners of voxel (r, c), as offsets (dr, dc): top-left, top-right, bottom-left,
#: bottom-right (row 0 is the top of the grid)
_CORNERS = ((0, 0), (0, 1), (1, 0), (1, 1))
#: per voxel type 0..6: is it actuated, anti-phase, horizontal
_IS_ACTUATED = np.isin(np.arange(7), ACTUATED)
_IS_ANTI = np.isin(np.arange(7), ANTI_PHASE)
_IS_HORIZONTAL = np.isin(np.arange(7), HORIZONTAL)

try:  # set rest lengths through the C function, skipping pymunk's Python property (3x faster)
    from pymunk._chipmunk_cffi import lib as _lib

    _set_rest_length = _lib.cpDampedSpringSetRestLength
except (ImportError, AttributeError):  # pragma: no cover - depends on the installed pymunk
    _lib = None
    _set_rest_length = None


class BlowUp(Exception):
    """The simulation left its physical range; the message is the outcome's reason.

    The reason names what went wrong, not when, so that ``game show`` can count alike
    blow-ups together; ``timestep`` says when.
    """

    def __init__(self, reason: str, timestep: int):
        super().__init__(reason)
        self.timestep = timestep


@attrs.frozen
class Params:
    """The tunable constants of a duel (the others are module constants, see above)."""

    steps: int = STEPS
    substeps: int = SUBSTEPS
    period: int = PERIOD
    amplitude: float = AMPLITUDE
    arena: float = ARENA
    iterations: int = ITERATIONS
    response: float = RESPONSE


def response_gain(response: float, period: int) -> float:
    """The share of a sine target's swing that an edge following it with ``response`` reaches.

    The edge moves ``response`` of the way to its target each timestep, ``e[t + 1] = e[t] +
    r (target[t] - e[t])``: a first-order low-pass filter whose steady-state gain at the
    actuation frequency ``w = 2 pi / period`` is ``|r / (1 - (1 - r) exp(-i w))|`` (1 when
    ``r = 1``; 0.33 for EvoGym's 0.165 at period 12).
    """
    w = 2.0 * math.pi / period
    return abs(response / (1.0 - (1.0 - response) * complex(math.cos(w), -math.sin(w))))


@attrs.frozen(eq=False)
class BodyPlan:
    """The point masses and springs of one robot, placed at the left wall.

    Springs in parallel (the edge two neighbouring voxels share) are merged into one spring
    with the summed stiffness and the stiffness-weighted mean rest length, which is the same
    force on the two point masses for fewer constraints.

    Attributes:
        grid: ``(n, n)`` int8, the body as simulated.
        corners: ``(P, 2)`` int, the (row, col) grid corner of each point mass.
        start: ``(P, 2)`` float, each point mass's start position (left wall, on the ground).
        mass: ``(P,)`` float, each point mass's mass.
        voxels: ``(V, 4)`` int, point-mass indices of each non-empty voxel's corners (TL, TR,
            BL, BR), voxels in row-major order.
        voxel_types: ``(V,)`` int8, the type of each voxel.
        springs: ``(S, 2)`` int, point-mass indices of each spring's ends.
        rest: ``(S,)`` float, each spring's rest length when no voxel is actuated.
        stiffness: ``(S,)`` float, each spring's stiffness.
        damping: ``(S,)`` float, each spring's damping (``DAMPING_RATIO`` of critical for its
            two point masses).
        actuated: ``(A,)`` int, indices of the springs whose rest length changes.
        rest_table: ``(period, A)`` float, those springs' rest lengths at each phase.
    """

    grid: np.ndarray
    corners: np.ndarray
    start: np.ndarray
    mass: np.ndarray
    voxels: np.ndarray
    voxel_types: np.ndarray
    springs: np.ndarray
    rest: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    actuated: np.ndarray
    rest_table: np.ndarray


#: each voxel's six springs as pairs of its corner slots (TL, TR, BL, BR): the horizontal
#: edges, the vertical edges, the diagonals
_PAIRS = np.array([(0, 1), (2, 3), (0, 2), (1, 3), (0, 3), (1, 2)])


def plan_body(grid: np.ndarray, params: Params = Params()) -> BodyPlan:
    """Point masses and springs of ``grid`` placed at the left wall, resting on the ground.

    The robot's leftmost corner is :data:`WALL_GAP` from the left wall (``x = -arena / 2``)
    and its lowest corner at ``y = 0`` (the point masses' centres; the ground's surface is
    :data:`RADIUS` below). An actuated edge's rest length at phase ``t`` is
    ``1 + g a sin(2 pi t / period)`` (``1 - ...`` for anti-phase voxels, ``g`` the
    :func:`response_gain`), its voxel's diagonals ``sqrt(edge^2 + 1)``.
    """
    grid = np.asarray(grid, dtype=np.int8)
    n = grid.shape[0] + 1
    cells = np.argwhere(grid != EMPTY)  # (V, 2), row-major
    types = grid[cells[:, 0], cells[:, 1]]
    corner_rc = cells[:, None, :] + np.array(_CORNERS)[None]  # (V, 4, 2)
    keys, voxels = np.unique(corner_rc[..., 0] * n + corner_rc[..., 1], return_inverse=True)
    voxels = voxels.reshape(-1, 4)
    corners = np.stack([keys // n, keys % n], axis=1)
    bottom, left = corners[:, 0].max(), corners[:, 1].min()
    start = np.stack([corners[:, 1] - left - params.arena / 2 + WALL_GAP,
                      bottom - corners[:, 0]], axis=1).astype(np.float64)
    mass = np.bincount(voxels.ravel(), minlength=len(keys)) * (VOXEL_MASS / 4)
    # rest length of each voxel's six springs at each phase: (V, 6, period)
    phase = np.sin(2 * np.pi * np.arange(params.period) / params.period)
    sign = np.where(_IS_ANTI[types], -1.0, 1.0)
    swing = params.amplitude * response_gain(params.response, params.period)
    edge = 1.0 + sign[:, None] * swing * phase[None]  # actuated edge (V, period)
    actuated = _IS_ACTUATED[types]
    horizontal = _IS_HORIZONTAL[types]
    rest = np.empty((len(cells), 6, params.period))
    rest[:, :4] = 1.0
    rest[:, 4:] = math.sqrt(2.0)
    along_h = actuated & horizontal
    along_v = actuated & ~horizontal
    rest[along_h, 0:2] = edge[along_h, None]
    rest[along_v, 2:4] = edge[along_v, None]
    rest[actuated, 4:] = np.sqrt(edge[actuated, None] ** 2 + 1.0)
    # merge springs in parallel: summed stiffness, stiffness-weighted rest length
    ends = np.sort(voxels[:, _PAIRS], axis=2)  # (V, 6, 2)
    pair_keys, which = np.unique((ends[..., 0] * len(keys) + ends[..., 1]).ravel(),
                                 return_inverse=True)
    type_stiffness = np.array([0.0, K_RIGID, K_SOFT] + [K_ACTUATED] * 4)  # types 0..6
    k_voxel = np.repeat(type_stiffness[types], 6)
    stiffness = np.bincount(which, weights=k_voxel, minlength=len(pair_keys))
    weighted = np.zeros((len(pair_keys), params.period))
    np.add.at(weighted, which, k_voxel[:, None] * rest.reshape(-1, params.period))
    table = (weighted / stiffness[:, None]).T  # (period, S)
    springs = np.stack([pair_keys // len(keys), pair_keys % len(keys)], axis=1)
    base = np.linalg.norm(start[springs[:, 0]] - start[springs[:, 1]], axis=1)
    moving = np.flatnonzero(np.abs(table - base).max(axis=0) > 1e-12)
    m_a, m_b = mass[springs[:, 0]], mass[springs[:, 1]]
    damping = DAMPING_RATIO * 2.0 * np.sqrt(stiffness * m_a * m_b / (m_a + m_b))
    return BodyPlan(
        grid=grid, corners=corners, start=start, mass=mass,
        voxels=voxels.astype(np.int64), voxel_types=types.astype(np.int8),
        springs=springs, rest=base, stiffness=stiffness, damping=damping, actuated=moving,
        rest_table=np.ascontiguousarray(table[:, moving]),
    )


@attrs.frozen
class Simulation:
    """What one duel produced, Left/Right being the canonical order it was simulated in.

    Attributes:
        points: ``(steps + 1, P_left + P_right, 2)`` float64, every point mass's position at
            timesteps 0..steps (the left robot's first).
        n_left: the left robot's number of point masses.
        build_seconds: time spent building the space (bodies, shapes, springs).
        step_seconds: time spent inside ``space.step``.
        total_seconds: time of the whole simulation (building the space included).
    """

    points: np.ndarray
    n_left: int
    build_seconds: float
    step_seconds: float
    total_seconds: float


def _add_robot(space: pymunk.Space, plan: BodyPlan, sign: float, group: int,
               bodies: list[pymunk.Body]) -> list[pymunk.DampedSpring]:
    """Add one robot (``sign`` -1 mirrors it to the right side); returns its springs."""
    base = len(bodies)
    flt = pymunk.ShapeFilter(group=group)
    inf = float("inf")
    new = []
    for (x, y), m in zip(plan.start.tolist(), plan.mass.tolist(), strict=True):
        body = pymunk.Body(m, inf)
        body.position = (sign * x, y)
        shape = pymunk.Circle(body, RADIUS)
        shape.friction = FRICTION
        shape.filter = flt
        new += (body, shape)
        bodies.append(body)
    springs = [
        pymunk.DampedSpring(bodies[base + a], bodies[base + b], (0, 0), (0, 0), rest, k, c)
        for (a, b), rest, k, c in zip(plan.springs.tolist(), plan.rest.tolist(),
                                      plan.stiffness.tolist(), plan.damping.tolist(),
                                      strict=True)
    ]
    space.add(*new, *springs)
    return springs


def _arena(space: pymunk.Space, arena: float) -> None:
    half = arena / 2
    static = space.static_body
    ground_y = -RADIUS
    wall_x = half + RADIUS
    far = wall_x + 2 * ESCAPE
    # mirrored halves, both starting at x = 0, so contacts on either side compute alike
    segments = [
        ((0.0, ground_y), (-far, ground_y)), ((0.0, ground_y), (far, ground_y)),
        ((-wall_x, ground_y), (-wall_x, WALL_HEIGHT)), ((wall_x, ground_y), (wall_x, WALL_HEIGHT)),
    ]
    for a, b in segments:
        seg = pymunk.Segment(static, a, b, 0.0)
        seg.friction = GROUND_FRICTION
        space.add(seg)


def simulate(left: BodyPlan, right: BodyPlan, params: Params,
             clock: Callable[[], float] = time.perf_counter) -> Simulation:
    """Play ``left`` (at the left wall) against ``right`` (mirrored, at the right wall).

    Per timestep, the Python work is: set the actuated springs' rest lengths (precomputed per
    phase, only the springs that change), step pymunk ``substeps`` times, read all positions
    in one bulk call, and check them for NaN every ``NAN_EVERY`` timesteps; the arena bounds
    and spring stretch are checked on the whole trajectory at the end, vectorised.

    ``clock`` times the whole simulation and the calls to ``space.step`` (benchmarks pass
    ``time.thread_time`` to count CPU time only).

    Raises:
        BlowUp: when the simulation leaves its physical range (the message says how).
    """
    t0 = clock()
    space = pymunk.Space()
    space.gravity = (0.0, -GRAVITY)
    space.damping = AIR_DAMPING
    space.iterations = params.iterations
    space.collision_slop = 0.01
    _arena(space, params.arena)
    bodies: list[pymunk.Body] = []
    springs = _add_robot(space, left, 1.0, 1, bodies)
    springs_r = _add_robot(space, right, -1.0, 2, bodies)
    # the actuated springs of both robots and their rest lengths per phase
    act = [springs[i] for i in left.actuated] + [springs_r[i] for i in right.actuated]
    table = np.concatenate([left.rest_table, right.rest_table], axis=1).tolist()
    if _set_rest_length is not None:
        handles = [s._constraint for s in act]
        setter = _set_rest_length
    else:  # pragma: no cover - old pymunk only
        handles = act
        setter = _set_rest_length_property
    points = np.empty((params.steps + 1, len(bodies), 2))
    read = _position_reader(space, bodies)
    read(points[0])
    built = clock() - t0
    h = TIMESTEP / params.substeps
    step = space.step
    substeps = range(params.substeps)
    period = params.period
    in_step = 0.0
    for t in range(1, params.steps + 1):
        any(map(setter, handles, table[(t - 1) % period]))  # one C call per actuated spring
        s0 = clock()
        for _ in substeps:
            step(h)
        in_step += clock() - s0
        read(points[t])
        if not t % NAN_EVERY and not points[t - NAN_EVERY + 1:t + 1].max() <= WALL_HEIGHT:
            # NaN, or a body flung over the walls: stop now rather than simulate garbage
            raise BlowUp(_escape_reason(points[t - NAN_EVERY + 1:t + 1]), t)
    _check_trajectory(points, left, right, params.arena / 2 + ESCAPE)
    return Simulation(points, len(left.start), built, in_step, clock() - t0)


def _set_rest_length_property(spring: pymunk.DampedSpring, value: float) -> None:
    spring.rest_length = value


def _position_reader(space: pymunk.Space, bodies: Sequence[pymunk.Body]):
    """A function ``read(out)`` writing the ``(N, 2)`` positions of ``bodies`` into ``out``.

    One bulk call through ``pymunk.batch`` (with its iterator called directly, skipping the
    wrapper's per-call allocation, when this pymunk has it); one read per body otherwise.
    """
    if _batch is None:  # pragma: no cover - old pymunk only
        def read_each(out: np.ndarray) -> None:
            out[:] = [tuple(b.position) for b in bodies]

        return read_each
    buf = _batch.Buffer()
    fields = _batch.BodyFields.BODY_ID | _batch.BodyFields.POSITION
    _batch.get_space_bodies(space, fields, buf)
    ids = np.frombuffer(buf.int_buf(), dtype=np.uintp)
    order = {int(i): k for k, i in enumerate(ids)}
    perm = np.array([order[b.id] for b in bodies], dtype=np.int64)
    count = len(ids)
    identity = count == len(bodies) and bool((perm == np.arange(count)).all())
    position = _batch.BodyFields.POSITION
    buf.clear()
    _batch.get_space_bodies(space, position, buf)
    direct = _direct_reader(space, buf, position, count)

    def read(out: np.ndarray) -> None:
        if direct is not None:
            arr = direct()
        else:
            buf.clear()
            _batch.get_space_bodies(space, position, buf)
            arr = np.frombuffer(buf.float_buf(), dtype=np.float64).reshape(count, 2)
        out[:] = arr if identity else arr[perm]

    return read


def _direct_reader(space: pymunk.Space, buf, position, count: int):
    """``pymunk.batch.get_space_bodies`` without its per-call wrapper (2 us less per read).

    Uses pymunk internals (pinned below 8); ``None`` when they are not as expected.
    """
    try:
        ffi, lib = _batch.ffi, _batch.lib
        data = ffi.new("pmBatchedData *")
        data.fields = position.value
        data.floatArray = buf._float_arr
        data.intArray = buf._int_arr
        iterator = ffi.addressof(lib, "pmSpaceBodyGetIteratorFuncBatched")
        each, handle, floats = lib.cpSpaceEachBody, space._space, buf._float_arr
        floats.num = 0
        each(handle, iterator, data)
        if floats.num != 2 * count:
            return None
        view = np.frombuffer(ffi.buffer(floats.arr, 8 * 2 * count), dtype=np.float64)
        view = view.reshape(count, 2)
    except Exception:  # any mismatch with the internals: use the public call instead
        return None

    def read() -> np.ndarray:
        floats.num = 0  # the array keeps its storage: later reads land in the same buffer
        each(handle, iterator, data)
        return view

    return read


def _escape_reason(block: np.ndarray) -> str:
    if not np.isfinite(block).all():
        return "simulation blew up: a position became non-finite"
    return "simulation blew up: a point mass flew over the walls"


def _check_trajectory(points: np.ndarray, left: BodyPlan, right: BodyPlan, bound: float) -> None:
    """Raise :class:`BlowUp` at the first timestep a point mass left the arena (beyond a wall
    or under the ground) or a spring went past its stretch bounds."""
    x, y = points[..., 0], points[..., 1]
    nan = ~np.isfinite(points).all(axis=(1, 2))
    out = nan | (np.abs(x) > bound).any(axis=1) | (y < -RADIUS - ESCAPE).any(axis=1)
    offset = len(left.start)
    ends = np.concatenate([left.springs, right.springs + offset])
    rest2 = np.concatenate([left.rest, right.rest]) ** 2
    d = np.take(points, ends[:, 0], axis=1) - np.take(points, ends[:, 1], axis=1)  # (T, S, 2)
    ratio2 = (d[..., 0] ** 2 + d[..., 1] ** 2) / rest2  # squared stretch: no square roots
    stretched = (ratio2 > MAX_STRETCH**2).any(axis=1)
    squeezed = (ratio2 < MIN_STRETCH**2).any(axis=1)
    bad = out | stretched | squeezed
    if bad.any():
        t = int(np.argmax(bad))
        how = ("a position became non-finite" if nan[t] else
               "a point mass left the arena" if out[t] else
               "a spring stretched past its bound" if stretched[t] else
               "a spring squeezed past its bound")
        raise BlowUp(f"simulation blew up: {how}", t)
