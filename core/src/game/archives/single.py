"""Single-elite archive: one elite per task (quality-only GAME, i.e. MT-ME).

``n_cell`` is accepted for a uniform constructor and ignored: the archive has one cell per task
(``n_cell == 1``, cell 0). The first solution of a task founds its cell (``NEW_CELL``); a later one
replaces the elite on the fitness rule (``IMPROVED``), so under ``"diversity"`` the first comer
stays. The elite's behaviour (as given) is kept for analysis; ``metric`` is validated but unused.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .base import IMPROVED, NEW_CELL, REJECTED, Archive, is_better


class SingleArchive(Archive):
    """One elite per task; see the module docstring."""

    kind = "single"

    def __init__(
        self,
        *,
        n_task: int,
        n_cell: int = 1,
        dim: int,
        metric: str,
        fitness: str,
        seed: int = 0,
        **options: Any,
    ):
        if isinstance(n_cell, bool) or not isinstance(n_cell, int | np.integer) or n_cell < 1:
            raise ValueError(f"n_cell must be an integer >= 1, got {n_cell!r}")
        super().__init__(
            n_task=n_task, n_cell=1, dim=dim, metric=metric, fitness=fitness, seed=seed, **options
        )

    def _add_rows(self, t, sid, fit, size, beh, status) -> None:
        occ, esid, efit = self._occupied, self._esid, self._efit
        esize, eraw = self._esize, self._eraw
        rule = self.fitness
        for i, (ti, si, fi, zi) in enumerate(
            zip(t.tolist(), sid.tolist(), fit.tolist(), size.tolist(), strict=True)
        ):
            if not occ[ti, 0]:
                occ[ti, 0] = True
                status[i] = NEW_CELL
            elif is_better(rule, fi, zi, efit[ti, 0], esize[ti, 0]):
                status[i] = IMPROVED
            else:
                status[i] = REJECTED
                continue
            esid[ti, 0] = si
            efit[ti, 0] = fi
            esize[ti, 0] = zi
            eraw[ti, 0] = beh[i]
