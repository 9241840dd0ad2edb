"""Robot bodies: a square grid of voxel types, their validity, random sampling and mutation.

A genome is a ``(grid, grid)`` int8 array (5x5 by default), row 0 at the top, column 0 at the
back: the evaluator places Red as it is at the left edge of the arena and Blue mirrored at the
right edge, so every robot's last column faces the centre. Voxel types (the paper's):

=====  ===================================  ==========
type   voxel                                colour
=====  ===================================  ==========
0      empty                                (none)
1      rigid                                black
2      soft                                 grey
3      horizontal actuator, in phase        orange
4      vertical actuator, in phase          royal blue
5      horizontal actuator, anti-phase      gold
6      vertical actuator, anti-phase        sky blue
=====  ===================================  ==========

A body is valid iff it has at least one actuated voxel and all its non-empty voxels are
4-connected. Random bodies follow EvoGym's sampler: each voxel is empty, rigid, soft,
horizontal or vertical with weights 0.6, 0.2, 0.2, 0.2, 0.2, each actuator in or anti-phase
with probability 1/2, and invalid bodies are rejected (about 14 % of 5x5 draws are valid).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from game import SearchSpace, Variation

EMPTY, RIGID, SOFT, H_IN, V_IN, H_ANTI, V_ANTI = range(7)
N_TYPES = 7
ACTUATED = (H_IN, V_IN, H_ANTI, V_ANTI)
HORIZONTAL = (H_IN, H_ANTI)
ANTI_PHASE = (H_ANTI, V_ANTI)
#: EvoGym's sampling weights over empty, rigid, soft, horizontal, vertical
SAMPLE_WEIGHTS = (0.6, 0.2, 0.2, 0.2, 0.2)
#: probability of each type 0..6 in one voxel draw (actuators split in/anti-phase evenly)
TYPE_P = np.array([0.6, 0.2, 0.2, 0.1, 0.1, 0.1, 0.1]) / 1.4
#: probability of each non-empty type 1..6 for a voxel added by a mutation
FILL_P = TYPE_P[1:] / TYPE_P[1:].sum()
MAX_TRIES = 100_000
_NEIGHBOURS = ((1, 0), (-1, 0), (0, 1), (0, -1))


def as_grid(genome: object, grid: int | None = None) -> np.ndarray:
    """``genome`` as a ``(grid, grid)`` int8 array (raises ValueError if it cannot be)."""
    g = np.asarray(genome)
    if g.ndim != 2 or g.shape[0] != g.shape[1] or (grid is not None and g.shape[0] != grid):
        want = f"{grid}x{grid}" if grid else "square"
        raise ValueError(f"expected a {want} grid of voxel types, got shape {g.shape}")
    if not np.issubdtype(g.dtype, np.integer):
        if not np.all(np.equal(np.mod(g, 1), 0)):
            raise ValueError("voxel types must be integers")
    return g.astype(np.int8)


def is_connected(grid: np.ndarray) -> bool:
    """True when the non-empty voxels of ``grid`` are one 4-connected component (and exist)."""
    filled = grid != EMPTY
    cells = np.argwhere(filled)
    if len(cells) == 0:
        return False
    n = grid.shape[0]
    seen = np.zeros_like(filled)
    stack = [tuple(cells[0])]
    seen[stack[0]] = True
    count = 0
    while stack:
        r, c = stack.pop()
        count += 1
        for dr, dc in _NEIGHBOURS:
            rr, cc = r + dr, c + dc
            if 0 <= rr < n and 0 <= cc < n and filled[rr, cc] and not seen[rr, cc]:
                seen[rr, cc] = True
                stack.append((rr, cc))
    return count == len(cells)


def invalid_reason(grid: np.ndarray) -> str | None:
    """None when ``grid`` is a valid body, else why not."""
    if grid.min() < 0 or grid.max() >= N_TYPES:
        return f"voxel types must be in 0..{N_TYPES - 1}"
    if not (grid >= H_IN).any():  # types 3..6 are the actuators
        return "a body needs at least one actuated voxel (types 3-6)"
    if not is_connected(grid):
        return "all non-empty voxels must be 4-connected"
    return None


def sample(rng: np.random.Generator, grid: int = 5) -> np.ndarray:
    """A random valid body: EvoGym-weighted voxel draws, invalid bodies rejected."""
    for _ in range(MAX_TRIES // 16):
        # draws come 16 at a time (one call to the generator); the first valid one is taken,
        # which is the same rejection sampling as one draw at a time
        for g in rng.choice(N_TYPES, size=(16, grid, grid), p=TYPE_P).astype(np.int8):
            if invalid_reason(g) is None:
                return g
    raise RuntimeError(f"no valid body in {MAX_TRIES} draws")  # p < 1e-300 at 5x5


def _addable(grid: np.ndarray) -> np.ndarray:
    """``(k, 2)`` empty cells 4-adjacent to the body, row-major."""
    filled = grid != EMPTY
    near = np.zeros_like(filled)
    near[1:] |= filled[:-1]
    near[:-1] |= filled[1:]
    near[:, 1:] |= filled[:, :-1]
    near[:, :-1] |= filled[:, 1:]
    return np.argwhere(near & ~filled)


def _random_deletable(grid: np.ndarray, rng: np.random.Generator) -> tuple[int, int] | None:
    """A voxel drawn uniformly among those whose removal leaves a valid body, or None.

    The voxels are tried in a random order and the first that can go is taken: that is a
    uniform draw from the deletable ones, usually after one or two connectivity checks.
    """
    cells = np.argwhere(grid != EMPTY)
    for r, c in cells[rng.permutation(len(cells))]:
        trial = grid.copy()
        trial[r, c] = EMPTY
        if invalid_reason(trial) is None:
            return int(r), int(c)
    return None


def mutate_once(grid: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """One mutation, kept valid: add a voxel next to the body, delete one, or change a type.

    The operation is drawn with probability 1/3 each among those that have a legal move
    (changing a type always has one, so a mutation always happens). An added voxel's type is
    drawn like a sampled non-empty voxel; a changed voxel takes a different non-empty type, an
    actuated one if it was the body's only actuator.
    """
    ops = ["add", "delete", "change"]
    while ops:
        op = ops[int(rng.integers(len(ops)))]
        child = grid.copy()
        if op == "add":
            cells = _addable(grid)
            if len(cells):
                r, c = cells[int(rng.integers(len(cells)))]
                child[r, c] = 1 + int(rng.choice(len(FILL_P), p=FILL_P))
                return child
        elif op == "delete":
            cell = _random_deletable(grid, rng)
            if cell is not None:
                child[cell] = EMPTY
                return child
        else:
            cells = np.argwhere(grid != EMPTY)
            r, c = (int(v) for v in cells[int(rng.integers(len(cells)))])
            last_actuator = grid[r, c] in ACTUATED and np.isin(grid, ACTUATED).sum() == 1
            choices = [t for t in (ACTUATED if last_actuator else range(1, N_TYPES))
                       if t != grid[r, c]]
            p = FILL_P[np.array(choices) - 1]
            child[r, c] = int(rng.choice(choices, p=p / p.sum()))
            return child
        ops.remove(op)
    raise AssertionError("unreachable: a type change is always possible")


def mutate(grid: np.ndarray, rng: np.random.Generator, k: int = 3) -> np.ndarray:
    """``k`` successive :func:`mutate_once`; the child is valid whenever ``grid`` is."""
    child = grid
    for _ in range(k):
        child = mutate_once(child, rng)
    return child


def size(grid: np.ndarray) -> int:
    """The number of non-empty voxels."""
    return int(np.count_nonzero(grid))


def grids_json(grid: np.ndarray) -> list[list[int]]:
    """The grid as nested lists of ints."""
    return [[int(v) for v in row] for row in grid]


def mirrored(grid: np.ndarray) -> np.ndarray:
    """The grid flipped left-right (how Blue is placed, facing the centre from the right)."""
    return np.ascontiguousarray(grid[:, ::-1])


def voxel_slots(grid: np.ndarray) -> Sequence[tuple[int, int]]:
    """The non-empty cells in row-major order."""
    return [(int(r), int(c)) for r, c in np.argwhere(grid != EMPTY)]


ENCODING = "wrestling-voxels"


class Bodies(SearchSpace):
    """Genomes: ``(grid, grid)`` int8 voxel-type arrays, valid bodies only (see module)."""

    encoding = ENCODING
    phenotype = ENCODING

    def __init__(self, grid: int = 5):
        if grid < 1:
            raise ValueError("domain.grid must be at least 1")
        self.grid = grid

    def sample(self, rng, side):
        """A random valid body (EvoGym's weights, rejection of invalid bodies)."""
        return sample(rng, self.grid)

    def validate(self, genome, side):
        """None for a valid body of this grid size, else why not."""
        try:
            g = as_grid(genome, self.grid)
        except ValueError as exc:
            return str(exc)
        return invalid_reason(g)

    def to_json(self, genome):
        """Rows of voxel types, top row first."""
        return grids_json(as_grid(genome))

    def from_json(self, data):
        """The int8 grid back."""
        return as_grid(data, self.grid)

    def size(self, genome):
        """The number of non-empty voxels."""
        return float(size(as_grid(genome)))

    def express(self, genome, side):
        """The grid itself (the evaluator mirrors Blue so that it faces the centre)."""
        return as_grid(genome)


class Mutation(Variation):
    """``k`` mutations of one parent: add, delete or retype a voxel (1/3 each), kept valid."""

    encoding = ENCODING
    n_parents = 1

    def __init__(self, mutations: int = 3):
        if mutations < 1:
            raise ValueError("domain.mutations must be at least 1")
        self.k = mutations

    def vary(self, parents, rng, side, space):
        """A valid child of ``parents[0]``."""
        return mutate(as_grid(parents[0]), rng, self.k)
