"""What every archive shares: the distance definition, the fitness rules, the result types, input
validation and the multi-task elite storage.

Distances (:func:`distances`, the one definition that the archives, the tests, the benchmark and
the analysis use):

- ``"cosine"``: ``1 - cos(a, b)``. Each vector is first scaled to unit length (in float32, see
  :func:`unit_rows`); a zero vector stays zero, so it has cosine 0 with everything, itself
  included: distance 1. Results below :data:`COSINE_ZERO` (2**-18, about 32
  float32 ulps at 1) are set to exactly 0 and negative rounding is clipped away: a behaviour equal
  to a centroid, or a positive multiple of it, is then at distance exactly 0 whichever BLAS kernel
  computed the dot product, so duplicate behaviours tie exactly. Dot products are float32 BLAS.
- ``"euclidean"``: ``sqrt(sum((a - b) ** 2))`` computed from the differences (not the
  ``|a|² + |b|² - 2ab`` expansion, which loses all precision for close points far from the
  origin). It is exactly symmetric and each entry depends only on its two vectors. It costs
  O(n·m·dim) elementwise work. The archives' nearest-centroid search
  (:meth:`RowDistance.nearest`) gets exactly the same answer through BLAS: it ranks the rows by
  the ``|a|² + |b|² - 2ab`` expansion, with a rigorous bound on how far that can be from this
  formula's value, and recomputes with this formula only the rows within the bound of the
  minimum; so the nearest row, its distance and every tie are those of this formula.

Fitness rules (``fitness=``), deciding whether a newcomer replaces a cell's elite:

- ``"so"``: iff its fitness is strictly greater (a tie keeps the incumbent);
- ``"mo"``: lexicographic: greater fitness, or equal fitness and strictly smaller size (equal
  fitness and equal size keeps the incumbent);
- ``"diversity"``: never; only the archive's structure (growth, first comer of a cell) places
  solutions.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import attrs
import numpy as np

REJECTED = 0
"""Status: not stored."""
IMPROVED = 1
"""Status: became the elite of an existing cell."""
NEW_CELL = 2
"""Status: founded a cell, or grew the archive."""
PENDING = 3
"""Status (cvt only): held until the centroids exist."""

METRICS = ("cosine", "euclidean")
FITNESS_RULES = ("so", "mo", "diversity")

COSINE_ZERO = 2.0**-18
"""Cosine distances below this are float32 rounding noise and are reported as exactly 0."""

_F32 = np.float32


def check_choice(what: str, value: object, choices: tuple[str, ...]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"unknown {what} {value!r}; valid choices: {', '.join(choices)}")
    return value


def unit_rows(x: np.ndarray) -> np.ndarray:
    """Rows of ``x`` (n, dim) scaled to unit length, as float32; zero rows stay zero.

    Each output row depends only on its input row (elementwise operations and a pairwise sum
    along the row), not on how many rows are passed, so batch and one-at-a-time inserts agree
    exactly. float32 throughout: ``|u|²`` is within about 2e-7 of 1 even at dim 10^4. A row whose
    squared norm underflows or overflows float32 (entries below ~1e-19 or above ~1e19) counts
    as a zero vector.
    """
    x = np.asarray(x, dtype=_F32)
    with np.errstate(over="ignore", under="ignore"):
        norm = np.sqrt((x * x).sum(axis=1))
    norm[norm == 0] = np.inf  # x / inf == 0: zero (and underflowing) rows are exactly zero
    return x / norm[:, None]


def _cosine_finish(dots: np.ndarray) -> np.ndarray:
    """In place: dot products of unit vectors -> cosine distances (snapped, see COSINE_ZERO)."""
    np.subtract(_F32(1.0), dots, out=dots)
    np.copyto(dots, _F32(0.0), where=dots < COSINE_ZERO)
    return dots


def _as_matrix(name: str, x: object) -> np.ndarray:
    a = np.asarray(x)
    if a.ndim != 2:
        raise ValueError(f"{name} must be a 2-D array (n, dim), got shape {a.shape}")
    if not (np.issubdtype(a.dtype, np.floating) or np.issubdtype(a.dtype, np.integer)):
        raise ValueError(f"{name} must be numeric, got dtype {a.dtype}")
    return a.astype(_F32, copy=False)


def distances(metric: str, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from each row of ``a`` (n, dim) to each row of ``b`` (m, dim): float32 (n, m).

    See the module docstring for the definition of each metric.
    """
    check_choice("metric", metric, METRICS)
    a = _as_matrix("a", a)
    b = _as_matrix("b", b)
    if a.shape[1] != b.shape[1]:
        raise ValueError(f"a and b must have the same dim, got {a.shape[1]} and {b.shape[1]}")
    n, m = a.shape[0], b.shape[0]
    if metric == "cosine":
        if n == 0 or m == 0:
            return np.empty((n, m), dtype=_F32)
        dots = np.ascontiguousarray(unit_rows(a) @ unit_rows(b).T, dtype=_F32)
        return _cosine_finish(dots)
    out = np.empty((n, m), dtype=_F32)
    if n <= m:
        for i in range(n):
            diff = b - a[i]
            np.multiply(diff, diff, out=diff)
            np.sqrt(diff.sum(axis=1), out=out[i])
    else:
        for j in range(m):
            diff = a - b[j]
            np.multiply(diff, diff, out=diff)
            np.sqrt(diff.sum(axis=1), out=out[:, j])
    return out


def row_sq_norms(x: np.ndarray) -> np.ndarray:
    """Squared norms of the rows of ``x`` (n, dim) float32, as float64 (n,): each square is exact
    in float64 and the sum is within ``dim * 2**-53`` relative (what :meth:`RowDistance.nearest`
    expects for its ``y_sq``)."""
    x64 = np.asarray(x, dtype=np.float64)
    return np.einsum("ij,ij->i", x64, x64)


def expansion_bound(dim: int) -> tuple[float, float]:
    """``(rel, abs)`` such that ``|q - D²| <= rel * (|y|² + |v|²) + abs`` for the expansion
    ``q = |y|² + |v|² - 2 fl32(y·v)`` (norms in float64) and the euclidean distance ``D`` that
    :func:`distances` computes from the differences, for any float32 ``y``, ``v`` of length
    ``dim`` with ``|y|² + |v|² < 2**100``.

    Proof, with ``u = 2**-24`` and ``g(k) = k u / (1 - k u)``:

    - the float32 dot product, in any summation order (BLAS blocking, FMA or not), is within
      ``g(dim) Σ|y_i v_i| <= g(dim) |y||v| <= g(dim) (|y|² + |v|²) / 2`` of ``y·v``, so
      ``2 fl32(y·v)`` is within ``g(dim) (|y|² + |v|²)``;
    - today's formula rounds each difference and each square (``(1 + u)²``), sums in any order
      (``g(dim)`` relative, all terms >= 0), rounds the square root (``(1 + u)²`` on ``D²``):
      ``|D² - |y - v|²| <= g(dim + 4) |y - v|² <= g(dim + 4) · 2 (|y|² + |v|²)``;
    - the float64 norms and the float64 combination add ``< 8 dim 2**-53`` relative;
    - underflow (gradual or flushed to zero, in either computation) adds at most
      ``2^-126`` per term and per operand: ``(2 dim + 2) 2**-126`` absolute and ``2**-126``
      relative; ``|y|² + |v|² < 2**100`` keeps every square and product finite.

    Sum: ``(3 dim + 8) u (1 + 1e-3) + 8 dim 2**-53 + 2**-126`` for ``dim < 2**20``; ``rel``
    rounds it up to ``(3 dim + 32) u · 1.1 + 2**-40``, so float64 rounding of the comparisons
    that use the bound is covered as well.
    """
    return (3 * dim + 32) * 2.0**-24 * 1.1 + 2.0**-40, (dim + 1) * 2.0**-122


_EXPANSION_LIMIT = 2.0**100  # |y|² + |v|² beyond this: no bound (products may overflow), exact


class RowDistance:
    """Distance from one vector to the rows of a matrix, into preallocated buffers (hot path).

    For cosine, ``Y`` holds unit rows and ``v`` is the unit vector; for euclidean both are raw.
    Bit for bit the same as :func:`distances` for euclidean; for cosine the same up to BLAS
    kernel rounding (matrix-vector here, matrix-matrix there). :meth:`nearest` gives the argmin
    and the minimum of that result without computing every euclidean entry from differences.
    """

    def __init__(self, metric: str, n: int, dim: int):
        self.cosine = metric == "cosine"
        self.out = np.empty(max(n, 1), dtype=_F32)
        self.scratch: np.ndarray = (np.empty((0, dim), dtype=_F32) if self.cosine  # unused
                                    else np.empty((max(n, 1), dim), dtype=_F32))
        self.rel, self.abs = expansion_bound(dim)
        self.q = np.empty(max(n, 1), dtype=np.float64)
        self.candidates = 0  # rows recomputed exactly by the last nearest() (for tests, benchmark)

    def nearest(self, Y: np.ndarray, v: np.ndarray, y_sq: np.ndarray) -> tuple[int, float]:
        """``(c, d)``: ``c = int(r.argmin())`` (lowest index on ties) and ``d = r[c]`` (float32)
        for ``r = self(Y, v)``, exactly, with ``y_sq`` the :func:`row_sq_norms` of ``Y``.

        Euclidean: one float32 matrix-vector product ranks the rows by the expansion
        ``q = |y|² + |v|² - 2 y·v``; with ``E`` the :func:`expansion_bound` of each row, only rows
        with ``q - E <= min(q + E)`` can hold the minimum of ``r`` (a row at the minimum has
        ``q - E <= D² <= D_j² <= q_j + E_j`` for every j), and only those are computed from the
        differences.
        """
        k = Y.shape[0]
        if self.cosine or k == 0:
            r = self(Y, v)
            c = int(r.argmin()) if k else 0
            self.candidates = k
            return c, r[c]
        v64 = v.astype(np.float64)
        s = float(v64 @ v64)
        q = self.q[:k]
        g = self.out[:k]
        np.dot(Y, v, out=g)  # float32 BLAS: the only O(k·dim) work
        np.add(y_sq, s, out=q)  # |y|² + |v|², then E, then q ± E
        if not q.max() + 0.0 < _EXPANSION_LIMIT:
            r = self(Y, v)
            c = int(r.argmin())
            self.candidates = k
            return c, r[c]
        err = q * self.rel
        err += self.abs
        q -= 2.0 * g
        ceiling = (q + err).min()
        q -= err
        idx = np.flatnonzero(q <= ceiling)
        self.candidates = int(idx.size)
        diff = Y[idx]
        np.subtract(diff, v, out=diff)  # today's formula, row by row: bit for bit __call__
        np.multiply(diff, diff, out=diff)
        exact = np.sqrt(diff.sum(axis=1))
        a = int(exact.argmin())  # idx ascending: the lowest index among equal minima
        return int(idx[a]), exact[a]

    def __call__(self, Y: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Distances from ``v`` to the ``len(Y)`` rows of ``Y``; a view of the internal buffer."""
        k = Y.shape[0]
        out = self.out[:k]
        if self.cosine:
            np.dot(Y, v, out=out)
            np.subtract(_F32(1.0), out, out=out)
            # snapping pass only when needed: argmin is cheap, the mask is not
            if k and out[out.argmin()] < COSINE_ZERO:
                np.copyto(out, _F32(0.0), where=out < COSINE_ZERO)
        else:
            s = self.scratch[:k]
            np.subtract(Y, v, out=s)
            np.multiply(s, s, out=s)
            np.sum(s, axis=1, out=out)
            np.sqrt(out, out=out)
        return out


@attrs.frozen(eq=False)
class Elites:
    """The occupied cells of a multi-task archive, ordered by task then cell (structure of arrays).

    ``behaviour`` is the behaviour as it was given to ``add`` (not unit-normalised).
    """

    task: np.ndarray  # (N,) int64
    cell: np.ndarray  # (N,) int64
    solution_id: np.ndarray  # (N,) int64
    fitness: np.ndarray  # (N,) float64
    size: np.ndarray  # (N,) float64
    behaviour: np.ndarray  # (N, dim) float32

    def __len__(self) -> int:
        return int(self.task.shape[0])


@attrs.frozen
class ArchiveStats:
    """Summary statistics, in pyribs' vocabulary."""

    num_elites: int
    coverage: float  # num_elites / (n_task * n_cell)
    obj_max: float  # nan when empty
    obj_mean: float  # nan when empty


def is_better(rule: str, f: float, s: float, ef: float, es: float) -> bool:
    """Whether a newcomer (fitness f, size s) replaces an elite (ef, es) under ``rule``."""
    if rule == "so":
        return f > ef
    if rule == "mo":
        return f > ef or (f == ef and s < es)
    return False


class Archive:
    """Base of the multi-task archives: validation, elite storage, results, checkpoints.

    Subclasses implement ``_add_rows`` and list their extra state arrays in ``_state_arrays``.
    Elite storage is structure of arrays over (task, cell): ``_occupied`` bool, ``_esid`` int64,
    ``_efit`` float64, ``_esize`` float64 and ``_eraw`` float32 (the raw behaviour).
    """

    kind: ClassVar[str] = "base"
    _OPTIONS: ClassVar[tuple[str, ...]] = ()

    def __init__(
        self,
        *,
        n_task: int,
        n_cell: int,
        dim: int,
        metric: str,
        fitness: str,
        seed: int = 0,
        **options: Any,
    ):
        for name, value, low in (("n_task", n_task, 1), ("n_cell", n_cell, 1), ("dim", dim, 1)):
            if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        unknown = sorted(set(options) - set(self._OPTIONS))
        if unknown:
            valid = ", ".join(self._OPTIONS) or "none"
            raise ValueError(
                f"unknown option(s) {', '.join(unknown)} for {self.kind}; valid: {valid}"
            )
        self.n_task = int(n_task)
        self.n_cell = int(n_cell)
        self.dim = int(dim)
        self.metric = check_choice("metric", metric, METRICS)
        self.fitness = check_choice("fitness", fitness, FITNESS_RULES)
        self.seed = int(seed)
        self._cosine = self.metric == "cosine"
        self._alloc_elites(self.n_cell)
        self._setup(**options)

    def _setup(self, **options: Any) -> None:
        """Subclasses allocate their own arrays here, from their validated ``options``."""

    def _alloc_elites(self, n_cell: int) -> None:
        shape = (self.n_task, n_cell)
        self._occupied = np.zeros(shape, dtype=bool)
        self._esid = np.full(shape, -1, dtype=np.int64)
        self._efit = np.full(shape, np.nan, dtype=np.float64)
        self._esize = np.full(shape, np.nan, dtype=np.float64)
        self._eraw = np.zeros((*shape, self.dim), dtype=_F32)

    # ----------------------------------------------------------------------------------- input
    def _validate(
        self, task: object, solution_id: object, fitness: object, size: object, behaviour: object
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        # dtype.kind checks rather than np.issubdtype: this runs on every add call
        t = np.asarray(task)
        if t.ndim != 1:
            raise ValueError(f"task must be a 1-D array (B,), got shape {t.shape}")
        B = t.shape[0]
        if B and t.dtype.kind not in "iu":
            raise ValueError(f"task must be integers, got dtype {t.dtype}")
        t = t.astype(np.int64, copy=False)
        if B:
            lo, hi = int(t[t.argmin()]), int(t[t.argmax()])
            if lo < 0 or hi >= self.n_task:
                raise ValueError(f"task must be in [0, {self.n_task}), got values in [{lo}, {hi}]")
        sid = np.asarray(solution_id)
        if sid.shape != (B,):
            raise ValueError(f"solution_id must have shape ({B},) like task, got {sid.shape}")
        if B and sid.dtype.kind not in "iu":
            raise ValueError(f"solution_id must be integers, got dtype {sid.dtype}")
        sid = sid.astype(np.int64, copy=False)
        out = []
        for name, x in (("fitness", fitness), ("size", size)):
            a = np.asarray(x)
            if a.shape != (B,):
                raise ValueError(f"{name} must have shape ({B},) like task, got {a.shape}")
            if B and a.dtype.kind not in "fiu":
                raise ValueError(f"{name} must be numeric, got dtype {a.dtype}")
            a = a.astype(np.float64, copy=False)
            # a sum is finite iff every term is, unless it overflows: then check term by term
            if not np.isfinite(a.sum()) and not np.isfinite(a).all():
                row = int(np.flatnonzero(~np.isfinite(a))[0])
                raise ValueError(f"{name} must be finite, row {row} is not")
            out.append(a)
        b = np.asarray(behaviour)
        if b.shape != (B, self.dim):
            raise ValueError(f"behaviour must have shape ({B}, {self.dim}), got {b.shape}")
        if b.dtype != _F32:
            if B and b.dtype.kind not in "fiu":
                raise ValueError(f"behaviour must be numeric, got dtype {b.dtype}")
            with np.errstate(over="ignore"):
                b = b.astype(_F32)
        b = np.ascontiguousarray(b)
        if not np.isfinite(b.sum()) and not np.isfinite(b).all():
            row = int(np.flatnonzero(~np.isfinite(b).all(axis=1))[0])
            raise ValueError(f"behaviour must be finite as float32, row {row} is not")
        return t, sid, out[0], out[1], b

    def add(
        self,
        task: np.ndarray,
        solution_id: np.ndarray,
        fitness: np.ndarray,
        size: np.ndarray,
        behaviour: np.ndarray,
    ) -> np.ndarray:
        """Insert a batch in order; returns the status of each row, int8 (B,).

        The result is identical to inserting the rows one at a time.
        """
        t, sid, fit, size_, beh = self._validate(task, solution_id, fitness, size, behaviour)
        status = np.empty(t.shape[0], dtype=np.int8)
        if t.shape[0]:
            self._add_rows(t, sid, fit, size_, beh, status)
        return status

    def _add_rows(self, t, sid, fit, size, beh, status) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def flush(self) -> np.ndarray:
        """Insert the rows the archive holds back, if any; their statuses, int8 (P,).

        The core calls it at the end of each generation's search, before reading the elites.
        Only an archive that reports ``PENDING`` (``cvt-data``) holds rows back; for the others
        it is a no-op that returns an empty array.
        """
        return np.empty(0, dtype=np.int8)

    # --------------------------------------------------------------------------------- results
    @property
    def num_elites(self) -> int:
        """Number of occupied cells over all tasks."""
        return int(np.count_nonzero(self._occupied))

    def elites(self) -> Elites:
        """The elites, ordered by task then cell."""
        task, cell = np.nonzero(self._occupied)
        return Elites(
            task=task.astype(np.int64),
            cell=cell.astype(np.int64),
            solution_id=self._esid[task, cell],
            fitness=self._efit[task, cell],
            size=self._esize[task, cell],
            behaviour=self._eraw[task, cell],
        )

    def elite_ids(self) -> np.ndarray:
        """Solution ids of the elites (N,) int64, in the order of :meth:`elites`, without
        copying behaviours (the search draws parents from it every batch)."""
        return self._esid[self._occupied]

    def stats(self) -> ArchiveStats:
        fit = self._efit[self._occupied]
        n = int(fit.shape[0])
        return ArchiveStats(
            num_elites=n,
            coverage=n / (self.n_task * self.n_cell),
            obj_max=float(fit.max()) if n else math.nan,
            obj_mean=float(fit.mean()) if n else math.nan,
        )

    # ------------------------------------------------------------------------------ checkpoint
    def _state_arrays(self) -> dict[str, np.ndarray]:
        """The live arrays that make up the state (subclasses extend); updated in place on load."""
        return {
            "occupied": self._occupied,
            "elite_solution_id": self._esid,
            "elite_fitness": self._efit,
            "elite_size": self._esize,
            "elite_behaviour": self._eraw,
        }

    def _config(self) -> dict[str, np.ndarray]:
        return {
            "config.kind": np.array(self.kind),
            "config.n_task": np.array(self.n_task, dtype=np.int64),
            "config.n_cell": np.array(self.n_cell, dtype=np.int64),
            "config.dim": np.array(self.dim, dtype=np.int64),
            "config.metric": np.array(self.metric),
            "config.fitness": np.array(self.fitness),
            "config.seed": np.array(self.seed, dtype=np.int64),
        }

    def state(self) -> dict[str, np.ndarray]:
        """Everything needed to resume exactly: a dict of copies of arrays (config included)."""
        out = self._config()
        out.update({k: v.copy() for k, v in self._state_arrays().items()})
        return out

    def load_state(self, state: dict[str, np.ndarray]) -> None:
        """Restore ``state()`` output into this archive (made with the same constructor args)."""
        live = self._state_arrays()
        config = self._config()
        expected = set(live) | set(config)
        missing = sorted(expected - set(state))
        extra = sorted(set(state) - expected)
        if missing or extra:
            raise ValueError(
                f"state does not match a {self.kind} archive: missing {missing}, unexpected {extra}"
            )
        for k, v in config.items():
            if not np.array_equal(np.asarray(state[k]), v):
                raise ValueError(
                    f"state was saved with {k.split('.', 1)[1]}={np.asarray(state[k])!s}, "
                    f"this archive has {v!s}"
                )
        arrays = {}
        for k, dst in live.items():
            src = np.asarray(state[k])
            if src.shape != dst.shape or not np.can_cast(src.dtype, dst.dtype, casting="same_kind"):
                raise ValueError(
                    f"state[{k!r}] has shape {src.shape} dtype {src.dtype}, "
                    f"expected {dst.shape} {dst.dtype}"
                )
            arrays[k] = src
        for k, dst in live.items():
            np.copyto(dst, arrays[k], casting="same_kind")
        self._after_load()

    def _after_load(self) -> None:
        """Hook for subclasses to refresh Python-side caches after ``load_state``."""

    def __repr__(self) -> str:
        return (
            f"{type(self).__name__}(n_task={self.n_task}, n_cell={self.n_cell}, dim={self.dim}, "
            f"metric={self.metric!r}, fitness={self.fitness!r}, num_elites={self.num_elites})"
        )
