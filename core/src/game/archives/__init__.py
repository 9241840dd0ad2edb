"""Multi-task archives: growing (Cluster-Elites variant), CVT (uniform or data-fitted centroids)
and single-elite.

All share one constructor, ``Archive(*, n_task, n_cell, dim, metric, fitness, seed=0, **options)``,
and one interface: ``add(task, solution_id, fitness, size, behaviour) -> status (B,) int8``,
``num_elites``, ``elites()``, ``elite_ids()``, ``stats()``, ``flush()`` (insert the rows held
back; a no-op but for ``cvt-data``), ``state()`` / ``load_state()``; the suite
:class:`game.testing.ArchiveConformance` checks that contract. :func:`distances` is the one
distance definition everything uses.
"""

from .base import (
    COSINE_ZERO,
    FITNESS_RULES,
    IMPROVED,
    METRICS,
    NEW_CELL,
    PENDING,
    REJECTED,
    Archive,
    ArchiveStats,
    Elites,
    distances,
)
from .cvt import CVTArchive, DataCVTArchive
from .growing import GrowingArchive
from .single import SingleArchive

ARCHIVES: dict[str, type[Archive]] = {
    "growing": GrowingArchive,
    "cvt": CVTArchive,
    "cvt-data": DataCVTArchive,
    "single": SingleArchive,
}

__all__ = [
    "ARCHIVES",
    "COSINE_ZERO",
    "FITNESS_RULES",
    "IMPROVED",
    "METRICS",
    "NEW_CELL",
    "PENDING",
    "REJECTED",
    "Archive",
    "ArchiveStats",
    "CVTArchive",
    "DataCVTArchive",
    "Elites",
    "GrowingArchive",
    "SingleArchive",
    "distances",
]
