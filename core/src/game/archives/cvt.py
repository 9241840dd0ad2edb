"""CVT archive: fixed cells, shared by all tasks.

Two ways to place the cells (option ``centroids``):

``"uniform"`` (the default; archive ``cvt``, the paper's GAME-CVT as the reference builds it):
the centroids are made when the archive is made, by scikit-learn ``KMeans(n_clusters=n_cell,
n_init=n_init, random_state=seed)`` over ``10 * n_cell`` points drawn uniformly from the
descriptor's space, [0, 1)^dim (``np.random.default_rng(seed).random``, float32), then
unit-normalised under cosine. They depend only on ``(seed, n_cell, dim, metric, n_init)``, never
on the behaviours inserted; the core passes every generation's archive the run's archive seed
(``game.search``), so all tasks and all generations of a run share one set of cells (the
reference caches them on disk for the same effect). Nothing is ever pending.

``"data"`` (ours; archive ``cvt-data``): the cells are fitted on the behaviours a generation
produces first, so each generation (the core makes a new archive each) has its own cells:

- the first ``fit_size`` rows added (option ``fit_size``, default ``max(10 * n_cell, 100)``, must be
  ``>= n_cell``) are held in a buffer and reported ``PENDING``;
- when the buffer holds ``fit_size`` rows, the centroids are fitted with scikit-learn
  ``KMeans(n_clusters=min(n_cell, number of distinct behaviours), n_init=n_init,
  random_state=seed)`` (option ``n_init``, default 1) over the buffered behaviours, unit-normalised
  first under cosine (the centroids are then unit-normalised too, so "nearest" is by cosine
  distance); capping ``n_clusters`` at the number of distinct behaviours avoids duplicate
  centroids (and scikit-learn's warning) when few behaviours are distinct;
- the held rows are then inserted in their original order (their final statuses are not
  reported; ``add`` already returned ``PENDING`` for them), and every later row goes straight in;
- :meth:`flush` fits on whatever is buffered if fewer than ``fit_size`` rows arrived (same
  ``n_clusters`` rule) and inserts the held rows, returning their statuses; the core calls it at the
  end of a generation, before reading the elites. It is a no-op once fitted or with an empty buffer.

Insertion: the cell is the nearest centroid (ties: lowest index); an empty cell takes the row
(``NEW_CELL``); an occupied one is replaced on the fitness rule (``IMPROVED``), so under
``"diversity"`` the first comer keeps its cell. ``num_elites``, :meth:`elites` and :meth:`stats`
count only inserted rows, never pending ones. :meth:`state` includes the buffer, the fitted flag
and the centroids, so a resumed archive fits (or has fitted) exactly the same cells.
"""

from __future__ import annotations

import functools
import warnings
from typing import Any

import numpy as np

from .base import (
    IMPROVED,
    NEW_CELL,
    PENDING,
    REJECTED,
    Archive,
    RowDistance,
    is_better,
    row_sq_norms,
    unit_rows,
)

_F32 = np.float32


class CVTArchive(Archive):
    """Multi-task archive on fixed K-means (CVT) cells; see the module docstring."""

    kind = "cvt"
    _OPTIONS = ("centroids", "fit_size", "n_init")
    _CENTROIDS = "uniform"

    def _setup(self, **options: Any) -> None:
        """Allocate this archive's own arrays (called by ``Archive.__init__``)."""
        mode = options.get("centroids", self._CENTROIDS)
        if mode not in ("uniform", "data"):
            raise ValueError(f"centroids must be 'uniform' or 'data', got {mode!r}")
        self.centroid_mode = mode
        if mode == "uniform" and "fit_size" in options:
            raise ValueError("fit_size is an option of centroids='data' only")
        fit_size = options.get("fit_size", max(10 * self.n_cell, 100) if mode == "data" else 0)
        if isinstance(fit_size, bool) or not isinstance(fit_size, int | np.integer):
            raise ValueError(
                f"fit_size must be an integer >= n_cell ({self.n_cell}), got {fit_size!r}"
            )
        if mode == "data" and fit_size < self.n_cell:
            raise ValueError(f"fit_size must be >= n_cell ({self.n_cell}), got {fit_size}")
        n_init = options.get("n_init", 1)
        if isinstance(n_init, bool) or not isinstance(n_init, int | np.integer) or n_init < 1:
            raise ValueError(f"n_init must be an integer >= 1, got {n_init!r}")
        self.fit_size = int(fit_size)
        self.n_init = int(n_init)
        F, N, D = self.fit_size, self.n_cell, self.dim
        self._cent = np.zeros((N, D), dtype=_F32)  # unit-normalised under cosine
        self._n_cent = np.zeros((), dtype=np.int64)
        self._fitted = np.zeros((), dtype=bool)
        self._btask = np.zeros(F, dtype=np.int64)
        self._bsid = np.zeros(F, dtype=np.int64)
        self._bfit = np.zeros(F, dtype=np.float64)
        self._bsize = np.zeros(F, dtype=np.float64)
        self._bbeh = np.zeros((F, D), dtype=_F32)
        self._bcount = np.zeros((), dtype=np.int64)
        self._dist = RowDistance(self.metric, N, D)
        self._csq = np.zeros(N, dtype=np.float64)  # squared norms of the centroids (a cache)
        if mode == "uniform":
            self._cent[:] = uniform_centroids(self.seed, N, D, self._cosine, self.n_init)
            self._n_cent[()] = N
            self._fitted[()] = True
            self._after_load()

    @property
    def fitted(self) -> bool:
        return bool(self._fitted)

    @property
    def num_pending(self) -> int:
        """Rows held in the buffer, waiting for the centroids."""
        return 0 if self._fitted else int(self._bcount)

    def centroids(self) -> np.ndarray:
        """The fitted centroids (unit-normalised under cosine), float32 (n_centroids, dim)."""
        return self._cent[: int(self._n_cent)].copy()

    # --------------------------------------------------------------------------------- insert
    def _add_rows(self, t, sid, fit, size, beh, status) -> None:
        unit = unit_rows(beh) if self._cosine else beh
        for i, (ti, si, fi, zi) in enumerate(
            zip(t.tolist(), sid.tolist(), fit.tolist(), size.tolist(), strict=True)
        ):
            if self._fitted:
                status[i] = self._insert(ti, si, fi, zi, beh[i], unit[i])
                continue
            b = int(self._bcount)
            self._btask[b] = ti
            self._bsid[b] = si
            self._bfit[b] = fi
            self._bsize[b] = zi
            self._bbeh[b] = beh[i]
            self._bcount[()] = b + 1
            status[i] = PENDING
            if b + 1 == self.fit_size:
                self._fit_and_insert()

    def flush(self) -> np.ndarray:
        """Fit on the buffered rows now (if not fitted yet) and insert them; their statuses."""
        if self._fitted or int(self._bcount) == 0:
            return np.empty(0, dtype=np.int8)
        return self._fit_and_insert()

    def _fit_and_insert(self) -> np.ndarray:
        from sklearn.cluster import KMeans  # heavy: imported on first use
        from sklearn.exceptions import ConvergenceWarning

        n = int(self._bcount)
        beh = self._bbeh[:n]
        data = unit_rows(beh) if self._cosine else beh
        k = min(self.n_cell, int(np.unique(data, axis=0).shape[0]))
        km = KMeans(n_clusters=k, n_init=self.n_init, random_state=self.seed)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            km.fit(data)
        cent = np.asarray(km.cluster_centers_, dtype=_F32)
        if self._cosine:
            cent = unit_rows(cent)
        self._cent[:k] = cent
        self._n_cent[()] = k
        self._fitted[()] = True
        self._after_load()
        status = np.empty(n, dtype=np.int8)
        for i in range(n):
            status[i] = self._insert(
                int(self._btask[i]), int(self._bsid[i]), float(self._bfit[i]),
                float(self._bsize[i]), beh[i], data[i],
            )
        return status

    def _insert(self, t: int, sid: int, f: float, sz: float, x, u) -> int:
        k = int(self._n_cent)
        c = self._dist.nearest(self._cent[:k], u, self._csq[:k])[0]  # = argmin of all distances
        if self._occupied[t, c]:
            if not is_better(self.fitness, f, sz, self._efit[t, c], self._esize[t, c]):
                return REJECTED
            result = IMPROVED
        else:
            self._occupied[t, c] = True
            result = NEW_CELL
        self._esid[t, c] = sid
        self._efit[t, c] = f
        self._esize[t, c] = sz
        self._eraw[t, c] = x
        return result

    # ----------------------------------------------------------------------------- checkpoint
    def _config(self) -> dict[str, np.ndarray]:
        out = super()._config()
        out["config.centroids"] = np.array(self.centroid_mode)
        out["config.fit_size"] = np.array(self.fit_size, dtype=np.int64)
        out["config.n_init"] = np.array(self.n_init, dtype=np.int64)
        return out

    def _state_arrays(self) -> dict[str, np.ndarray]:
        out = super()._state_arrays()
        out.update(
            {
                "centroid": self._cent,
                "n_centroids": self._n_cent,
                "fitted": self._fitted,
                "buffer_task": self._btask,
                "buffer_solution_id": self._bsid,
                "buffer_fitness": self._bfit,
                "buffer_size": self._bsize,
                "buffer_behaviour": self._bbeh,
                "buffer_count": self._bcount,
            }
        )
        return out


    def _after_load(self) -> None:
        # the centroids' squared norms (euclidean nearest-centroid search) are a cache
        if not self._cosine:
            self._csq[:] = row_sq_norms(self._cent)


class DataCVTArchive(CVTArchive):
    """The CVT archive with ``centroids="data"`` (ours): cells fitted on each generation's first
    behaviours; see the module docstring."""

    kind = "cvt-data"
    _CENTROIDS = "data"


@functools.lru_cache(maxsize=4)
def _uniform_centroids(seed: int, n_cell: int, dim: int, cosine: bool, n_init: int) -> np.ndarray:
    from sklearn.cluster import KMeans  # heavy: imported on first use
    from sklearn.exceptions import ConvergenceWarning

    points = np.random.default_rng(seed).random((10 * n_cell, dim), dtype=_F32)
    km = KMeans(n_clusters=n_cell, n_init=n_init, random_state=seed)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        km.fit(points)
    cent = np.asarray(km.cluster_centers_, dtype=_F32)
    cent = unit_rows(cent) if cosine else cent
    cent.setflags(write=False)
    return cent


def uniform_centroids(seed: int, n_cell: int, dim: int, cosine: bool = False,
                      n_init: int = 1) -> np.ndarray:
    """The ``"uniform"`` centroids: K-means over ``10 * n_cell`` uniform points of [0, 1)^dim,
    float32 ``(n_cell, dim)``, unit rows under cosine (cached: the core remakes the archive each
    generation with the same seed)."""
    return _uniform_centroids(int(seed), int(n_cell), int(dim), bool(cosine), int(n_init))
