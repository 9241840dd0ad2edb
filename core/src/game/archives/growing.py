"""The growing unstructured archive (paper Algorithm 3, a Cluster-Elites variant), multi-task.

Each task owns up to ``n_cell`` cells; a cell has a centroid ``C``, an elite ``E`` and a backup
``B`` (the solution that founded the cell; its behaviour *is* the centroid, so backups keep no
behaviour of their own). Inserting solution ``s`` with fitness ``f``, size and behaviour ``b``
into task ``t``:

1. fewer than ``n_cell`` cells: ``b`` founds a new cell (centroid = ``b``, elite = backup = ``s``),
   even if it duplicates an existing centroid (as in the paper) -> ``NEW_CELL``;
2. else, with ``d`` the distance from ``b`` to its nearest centroid and ``dmin`` the smallest
   centroid-centroid distance: if ``d > dmin`` the archive grows -> ``NEW_CELL``: of the closest
   centroid pair ``(j, k)``, the one closer to the rest is dropped, i.e. the one whose nearest
   centroid *other than its partner* is nearer (the pseudocode read literally compares
   ``dist(j, k)`` with itself and always ties); ``b`` takes its slot (centroid, elite and backup =
   ``s``; the dropped cell's elite and backup are discarded); then holes are repaired: every other
   cell whose elite is now strictly nearer the new centroid than its own centroid falls back to
   its backup;
3. else ``s`` replaces the elite of the nearest cell if the fitness rule says so -> ``IMPROVED``,
   otherwise ``REJECTED``.

Removing one member of the closest pair and adding a centroid farther than ``dmin`` from all
others means that, once a task is full, ``dmin`` never decreases.

Tie rules:

- nearest centroid (for ``d``, the cell to improve, and an elite's own cell): lowest index;
- growth needs ``d > dmin`` strictly: a behaviour equal to an existing centroid (``d == 0``) never
  grows a full archive; it competes on fitness for the lowest-index cell with that centroid;
- closest pair: the lexicographically smallest ``(j, k)``, ``j < k``, among those at ``dmin``;
- which member to drop: the one with the smaller nearest-other-than-partner distance; on a tie the
  higher index ``k``, as the paper's pseudocode reads (``k <- j if d_j < d_k else k``). With
  ``n_cell == 2`` there is no other centroid, both values are ``inf``, so cell 1 is always the
  one replaced;
- hole repair is strict: an elite exactly as near the new centroid as its own centroid stays;
- fitness ties keep the incumbent (see :mod:`game.archives.base`);
- ``n_cell == 1``: there is no pair (``dmin = inf``), the archive never grows, only fitness.

Incremental bookkeeping, so that an insert costs O(n_cell * dim) instead of the O(n_cell²) (times
dim) of recomputing all pairs: per task we keep the pairwise centroid distances (``inf`` on the
diagonal and for empty cells), each row's minimum and (lowest-index) argmin, the closest pair and
``dmin``, and each elite's distance to its own centroid. An insert into a full task computes the
distances from ``b`` to all centroids once (one matrix-vector product; it is also the new row of
the pair matrix if ``b`` becomes a centroid; under euclidean, :meth:`RowDistance.nearest` finds the
nearest centroid and its distance first, exactly, and the whole row is computed from the
differences only when ``b`` grows the archive). Growth adds the distances from ``b`` to the elites
that are not their cell's backup (a backup sits on its centroid and can never be stolen; the
others are kept packed in a per-task pool, so this is one matrix-vector product over contiguous
rows, no gather), and a rescan of the rows whose argmin was the replaced centroid (O(n_cell)
each). All per-task data are
slices of ``(n_task, n_cell, ...)`` arrays.

Stored behaviours: :meth:`elites` returns the behaviour as given to ``add``; under cosine the
archive also keeps unit-normalised copies of the centroids and of the pooled elites for the
distance products. Those copies are caches: :meth:`state` leaves them out (halving a checkpoint
at dim 2560) and :meth:`load_state` rebuilds them bit for bit from the raw behaviours.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .base import IMPROVED, NEW_CELL, REJECTED, Archive, RowDistance, row_sq_norms, unit_rows

_F32 = np.float32
_INF = np.float32(np.inf)


class GrowingArchive(Archive):
    """Multi-task growing archive (Cluster-Elites variant); see the module docstring."""

    kind = "growing"

    def _setup(self, **options: Any) -> None:
        """Allocate this archive's own arrays (called by ``Archive.__init__``)."""
        T, N, D = self.n_task, self.n_cell, self.dim
        self._craw = np.zeros((T, N, D), dtype=_F32)  # centroid as given (= backup behaviour)
        self._cu = np.zeros((T, N, D), dtype=_F32) if self._cosine else self._craw
        # elites that are not their cell's backup, packed at the front of a per-task pool (unit
        # vectors under cosine): hole repair is one matrix-vector product over pool[t, :n_pool]
        self._pool = np.zeros((T, N, D), dtype=_F32)
        self._pool_cell = np.full((T, N), -1, dtype=np.int64)  # cell of each pool row
        self._cell_pool = np.full((T, N), -1, dtype=np.int64)  # pool row of a cell; -1: backup
        self._npool = np.zeros(T, dtype=np.int64)
        self._pair = np.full((T, N, N), np.inf, dtype=_F32)  # centroid-centroid distances
        self._rmin = np.full((T, N), np.inf, dtype=_F32)  # row minimum of _pair
        self._rarg = np.full((T, N), -1, dtype=np.int64)  # its lowest-index argmin
        self._ed = np.zeros((T, N), dtype=_F32)  # elite's distance to its own centroid
        self._cself = np.zeros((T, N), dtype=_F32)  # centroid's distance to itself (0, or 1)
        self._bsid = np.full((T, N), -1, dtype=np.int64)
        self._bfit = np.full((T, N), np.nan, dtype=np.float64)
        self._bsize = np.full((T, N), np.nan, dtype=np.float64)
        self._count = np.zeros(T, dtype=np.int64)  # number of cells
        self._dmin = np.full(T, np.inf, dtype=_F32)
        self._pj = np.full(T, -1, dtype=np.int64)  # closest pair (pj < pk)
        self._pk = np.full(T, -1, dtype=np.int64)
        self._dist = RowDistance(self.metric, N, D)  # b to centroids
        # squared norms of the centroids (euclidean nearest-centroid search; a cache, not state)
        self._csq = np.zeros((T, N), dtype=np.float64)
        self._dist_pool = RowDistance(self.metric, N, D)  # b to pooled elites

    # --------------------------------------------------------------------------------- insert
    def _add_rows(self, t, sid, fit, size, beh, status) -> None:
        if self._cosine:
            unit = unit_rows(beh)
            selfd = np.where(unit.any(axis=1), 0.0, 1.0).tolist()  # zero vector: distance 1
        else:
            unit = beh
            selfd = [0.0] * t.shape[0]
        insert = self._insert
        for i, (ti, si, fi, zi, di) in enumerate(
            zip(t.tolist(), sid.tolist(), fit.tolist(), size.tolist(), selfd, strict=True)
        ):
            status[i] = insert(ti, si, fi, zi, beh[i], unit[i], di)

    def _insert(self, t: int, sid: int, f: float, sz: float, x, u, sd: float) -> int:
        m = int(self._count[t])
        if m < self.n_cell:
            self._found(t, m, sid, f, sz, x, u, sd)
            return NEW_CELL
        if self._cosine:
            r = self._dist(self._cu[t], u)
            c = int(r.argmin())
            d = r[c]
        else:  # the nearest centroid only; all of b's distances only if it grows the archive
            r = None
            c, d = self._dist.nearest(self._cu[t], u, self._csq[t])
        if d > self._dmin[t]:
            self._grow(t, self._dist(self._cu[t], u) if r is None else r, sid, f, sz, x, u, sd)
            return NEW_CELL
        rule = self.fitness
        if rule == "diversity":
            return REJECTED
        ef = self._efit[t, c]
        if f > ef or (rule == "mo" and f == ef and sz < self._esize[t, c]):
            self._esid[t, c] = sid
            self._efit[t, c] = f
            self._esize[t, c] = sz
            self._eraw[t, c] = x
            self._ed[t, c] = d
            p = int(self._cell_pool[t, c])
            if p < 0:
                p = int(self._npool[t])
                self._npool[t] = p + 1
                self._cell_pool[t, c] = p
                self._pool_cell[t, p] = c
            self._pool[t, p] = u
            return IMPROVED
        return REJECTED

    def _unpool(self, t: int, c: int) -> None:
        """Cell c's elite is (again) its backup: take it out of the pool (swap with the last)."""
        p = int(self._cell_pool[t, c])
        if p < 0:
            return
        last = int(self._npool[t]) - 1
        if p != last:
            moved = int(self._pool_cell[t, last])
            self._pool[t, p] = self._pool[t, last]
            self._pool_cell[t, p] = moved
            self._cell_pool[t, moved] = p
        self._pool_cell[t, last] = -1
        self._cell_pool[t, c] = -1
        self._npool[t] = last

    def _set_cell(self, t: int, i: int, sid: int, f: float, sz: float, x, u, sd: float) -> None:
        """Centroid, elite and backup of cell i := the new solution."""
        self._craw[t, i] = x
        self._eraw[t, i] = x
        if self._cosine:
            self._cu[t, i] = u
        else:
            self._csq[t, i] = row_sq_norms(x[None])[0]
        self._esid[t, i] = self._bsid[t, i] = sid
        self._efit[t, i] = self._bfit[t, i] = f
        self._esize[t, i] = self._bsize[t, i] = sz
        self._ed[t, i] = self._cself[t, i] = sd
        self._occupied[t, i] = True

    def _found(self, t: int, m: int, sid: int, f: float, sz: float, x, u, sd: float) -> None:
        if m:
            r = self._dist(self._cu[t, :m], u)
            P = self._pair[t]
            P[m, :m] = r
            P[:m, m] = r
            rmin = self._rmin[t, :m]
            rarg = self._rarg[t, :m]
            closer = r < rmin  # an equal value keeps the existing, lower, argmin
            rmin[closer] = r[closer]
            rarg[closer] = m
            a = int(r.argmin())
            self._rmin[t, m] = r[a]
            self._rarg[t, m] = a
        self._set_cell(t, m, sid, f, sz, x, u, sd)
        self._count[t] = m + 1
        if m + 1 == self.n_cell and m:
            self._update_pair(t)

    def _update_pair(self, t: int) -> None:
        rmin = self._rmin[t]
        j = int(rmin.argmin())  # the smallest index in any closest pair is always its first
        self._dmin[t] = rmin[j]
        self._pj[t] = j
        self._pk[t] = self._rarg[t, j]

    def _grow(self, t: int, r, sid: int, f: float, sz: float, x, u, sd: float) -> None:
        P = self._pair[t]
        j = int(self._pj[t])
        k = int(self._pk[t])
        # each member's nearest centroid other than its partner
        djk = P[j, k]
        P[j, k] = P[k, j] = _INF
        row_j, row_k = P[j], P[k]
        dj = row_j[row_j.argmin()]  # argmin + index: cheaper than .min() on small rows
        dk = row_k[row_k.argmin()]
        P[j, k] = P[k, j] = djk
        s = j if dj < dk else k  # drop the one closer to the rest; tie: k, as in the paper
        v = r  # b's distances to the centroids: the new row of the pair matrix
        v[s] = _INF

        # hole repair: elites that are not their backup, and strictly nearer b than their centroid
        self._unpool(t, s)
        n_pool = int(self._npool[t])
        if n_pool:
            e = self._dist_pool(self._pool[t, :n_pool], u)
            cells = self._pool_cell[t, :n_pool]
            stolen = cells[e < self._ed[t, cells]]
            for c in stolen.tolist():
                self._unpool(t, c)
            if stolen.size:
                self._esid[t, stolen] = self._bsid[t, stolen]
                self._efit[t, stolen] = self._bfit[t, stolen]
                self._esize[t, stolen] = self._bsize[t, stolen]
                self._eraw[t, stolen] = self._craw[t, stolen]
                self._ed[t, stolen] = self._cself[t, stolen]
        self._set_cell(t, s, sid, f, sz, x, u, sd)

        # the pair matrix: new row/column s, then row minima
        P[s, :] = v
        P[:, s] = v
        rmin = self._rmin[t]
        rarg = self._rarg[t]
        # a row takes s as its argmin if v is smaller, or equal with s the lower index; a row
        # whose argmin was s and got larger is rescanned
        lt = v < rmin
        le = v <= rmin
        upd = lt | (le & (rarg >= s))
        rescan = ((rarg == s) & ~le).nonzero()[0]
        rmin[upd] = v[upd]
        rarg[upd] = s
        if rescan.size:
            sub = P[rescan]
            a = sub.argmin(axis=1)
            rarg[rescan] = a
            rmin[rescan] = sub[np.arange(rescan.size), a]
        a = int(v.argmin())
        rarg[s] = a
        rmin[s] = v[a]
        self._update_pair(t)

    # ----------------------------------------------------------------------------- inspection
    def centroids(self, task: int) -> np.ndarray:
        """The centroids of one task's cells, as given (cell order), float32 (n_cells, dim)."""
        return self._craw[task, : int(self._count[task])].copy()

    def min_centroid_distance(self, task: int) -> float:
        """``dmin`` of one task (inf with fewer than two cells)."""
        m = int(self._count[task])
        return float(self._rmin[task, :m].min()) if m > 1 else float("inf")

    # ----------------------------------------------------------------------------- checkpoint
    def _state_arrays(self) -> dict[str, np.ndarray]:
        out = super()._state_arrays()
        out.update(
            {
                "centroid": self._craw,
                "pair_distance": self._pair,
                "row_min": self._rmin,
                "row_argmin": self._rarg,
                "elite_centroid_distance": self._ed,
                "centroid_self_distance": self._cself,
                "pool_cell": self._pool_cell,
                "cell_pool": self._cell_pool,
                "n_pool": self._npool,
                "backup_solution_id": self._bsid,
                "backup_fitness": self._bfit,
                "backup_size": self._bsize,
                "n_cells": self._count,
                "dmin": self._dmin,
                "pair_j": self._pj,
                "pair_k": self._pk,
            }
        )
        return out

    def _after_load(self) -> None:
        # the unit centroids and the pool are caches of the raw behaviours: rebuilt, not stored
        # (unit_rows is row-wise deterministic, so they are bit for bit what the adds wrote)
        T, N, D = self.n_task, self.n_cell, self.dim
        if self._cosine:
            self._cu[:] = unit_rows(self._craw.reshape(T * N, D)).reshape(T, N, D)
        else:
            self._csq[:] = row_sq_norms(self._craw.reshape(T * N, D)).reshape(T, N)
        for t in range(T):
            k = int(self._npool[t])
            rows = self._eraw[t, self._pool_cell[t, :k]]
            self._pool[t, :k] = unit_rows(rows) if self._cosine else rows
