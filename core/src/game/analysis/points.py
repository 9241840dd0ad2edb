"""The tournament's duels as 2-D points: the plane coverage and QD-score are counted on, and
the points an analysis stores (table ``analysis_points``).

A duel's behaviour is projected on the two first principal components of one PCA fitted over
every tournament being compared (a seeded sample of at most :data:`.measures.PCA_SAMPLE`),
then min-max scaled to [0, 1] (:func:`project`). A 2-D behaviour needs no PCA: its plane is
min-max normalised over every tournament, as the reference does, or (``raw_units``) placed
within the descriptor's declared ``bounds``, each axis's ``[low, high]`` taken to [0, 1]
(:func:`within_bounds`; refused for a descriptor without finite bounds). A per-side
descriptor (``Descriptor.per_side``, e.g. hearthbreaker's ``mana``) is placed per side on
the side's own half of each duel's behaviour (its own PCA, or its own 2-D plane): the stored
points then hold a ``red`` and a ``blue`` point per duel instead of one ``both`` point.
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np

from ..components import archive_dim, axis_labels, bounds_array, side_part
from ..config import build
from ..errors import ConfigError, PluginError
from ..model import Side
from ..store import RunStore
from .measures import PCA_SAMPLE, Projection, minmax
from .results import Sides
from .tournament import AnalysisError, Tournament, behaviours, run_config

POINTS_SCHEMA = """
CREATE TABLE IF NOT EXISTS analysis_points (
    tag TEXT NOT NULL, side TEXT NOT NULL, red_id INTEGER NOT NULL, blue_id INTEGER NOT NULL,
    x REAL NOT NULL, y REAL NOT NULL, PRIMARY KEY (tag, side, red_id, blue_id));
"""


def side_parts(descriptor: Any) -> dict[str, slice]:
    """The parts of a duel's behaviour analysed apart: each side's half for a per-side
    descriptor (keys ``red``, ``blue``), else the whole behaviour (key ``both``)."""

    if not descriptor.per_side:
        return {"both": slice(None)}
    return {side: side_part(descriptor, side) for side in ("red", "blue")}


def by_side(parts: dict[str, Any]) -> Sides[Any]:
    """Each side's value of what :func:`side_parts`' keys map to (``both``'s for both)."""
    return Sides(*(parts.get(side, parts.get("both")) for side in ("red", "blue")))


@attrs.frozen
class Plane:
    """The 2-D points of the duels of one or more tournaments, on one plane.

    Attributes:
        points: for each tournament, its duels' points keyed as :func:`side_parts`, each
            ``(R, B, 2)`` float64, in [0, 1] (with ``raw_units``, a 2-D plane's values
            within the descriptor's bounds: :func:`within_bounds`), NaN where a duel is
            invalid or has no behaviour.
        explained: the PCA's explained variance ratio for each side; None when the
            behaviours (or each side's half) are 2-D: no PCA.
    """

    points: tuple[dict[str, np.ndarray], ...]
    explained: Sides[tuple[float, ...]] | None

    @property
    def pca(self) -> bool:
        """True when the points are principal components (not a 2-D descriptor's plane)."""
        return self.explained is not None

    def sides(self, k: int) -> Sides[np.ndarray]:
        """Each side's ``(R, B, 2)`` points of tournament ``k``."""
        return by_side(self.points[k])


def project(stores_and_tournaments: list[tuple[RunStore, Tournament]], seed: int = 0,
            sample: int = PCA_SAMPLE, part: slice = slice(None)
            ) -> tuple[list[np.ndarray], Projection]:
    """One PCA over the behaviours (their ``part``) of every given tournament; ``(R, B, 2)``
    points in [0, 1] (NaN where invalid) for each, and the projection."""
    rng = np.random.default_rng(seed)
    picks = []
    total = sum(int(t.valid.sum()) for _, t in stores_and_tournaments)
    share = min(1.0, sample / max(total, 1))
    for _, t in stores_and_tournaments:
        idx = np.argwhere(t.valid)
        keep = idx[rng.random(len(idx)) < share] if share < 1 else idx
        picks.append({(int(i), int(j)) for i, j in keep})
    fit = [x for (store, t), only in zip(stores_and_tournaments, picks, strict=True)
           for _, _, x in behaviours(store, t, only=only, part=part)]
    if not fit:
        raise AnalysisError("the tournament has no valid duel with a behaviour")
    proj = Projection(np.concatenate(fit), seed=seed)
    out = []
    for store, t in stores_and_tournaments:
        pts = np.full((*t.valid.shape, 2), np.nan)
        for rows, cols, x in behaviours(store, t, part=part):
            pts[rows, cols] = proj.transform(x)
        out.append(pts)
    proj.fit_scale(np.concatenate([p.reshape(-1, 2) for p in out]))
    return [proj.scale(p) for p in out], proj


def plane_bounds(descriptor: Any, part: slice = slice(None)) -> np.ndarray:
    """``(2, 2)`` float64 ``[low, high]`` of each axis of a 2-D plane (the ``part`` of the
    behaviour a side's archives hold) from the descriptor's ``bounds``.

    Raises:
        AnalysisError: the descriptor declares no bounds, or infinite ones on the plane
            (``--raw-units`` has nothing to bin within).
    """
    bounds = bounds_array(descriptor)
    mine = None if bounds is None else bounds[part]
    if mine is None or not np.isfinite(mine).all():
        what = "no bounds" if bounds is None else "infinite bounds"
        raise AnalysisError(
            f"--raw-units bins a 2-D descriptor within its declared bounds, but the run's "
            f"descriptor declares {what}; leave --raw-units out (the plane is then min-max "
            "normalised, the reference's)")
    return mine


def raw_limits(descriptor: Any, raw_units: bool) -> dict[str, np.ndarray]:
    """The bounds ``(2, 2)`` of each analysed part's plane (:func:`side_parts`) when a 2-D
    descriptor is binned in its raw units; empty otherwise. Raises :class:`AnalysisError`
    as :func:`plane_bounds` (call it before playing anything, so the refusal comes first)."""
    if not raw_units or archive_dim(descriptor) != 2:
        return {}
    return {key: plane_bounds(descriptor, part) for key, part in side_parts(descriptor).items()}


def within_bounds(points: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    """Points ``(..., 2)`` placed in [0, 1]² by a plane's ``bounds`` ``(2, 2)``: each axis's
    ``[low, high]`` to [0, 1] (a value outside, e.g. of a run made before the descriptor
    declared them, clipped to the nearer edge; NaN kept)."""
    lo, hi = bounds[:, 0], bounds[:, 1]
    return np.clip((np.asarray(points, dtype=np.float64) - lo) / (hi - lo), 0.0, 1.0)


def duel_points(stores_and_tournaments: list[tuple[RunStore, Tournament]], descriptor: Any,
                raw_units: bool = False) -> Plane:
    """Each tournament's 2-D duel points on one plane.

    One PCA is fitted over every given tournament (per side for a per-side descriptor). A 2-D
    plane is min-max normalised over every given tournament (per side likewise), as the
    reference does, unless ``raw_units``: its values within the descriptor's bounds
    (:func:`within_bounds`, the same for every run, so coverage is at most 1 and comparable
    between runs whatever their spread).

    Raises:
        AnalysisError: ``raw_units`` for a 2-D descriptor without finite bounds.
    """

    raw2d = archive_dim(descriptor) == 2
    limits = raw_limits(descriptor, raw_units)
    runs: list[dict[str, np.ndarray]] = [{} for _ in stores_and_tournaments]
    explained: dict[str, tuple[float, ...]] = {}
    for key, part in side_parts(descriptor).items():
        if raw2d:
            for k, (store, t) in enumerate(stores_and_tournaments):
                pts = np.full((*t.valid.shape, 2), np.nan)
                for rows, cols, x in behaviours(store, t, part=part):
                    pts[rows, cols] = x
                runs[k][key] = pts
            if raw_units:
                for run in runs:
                    run[key] = within_bounds(run[key], limits[key])
            else:
                scaled = minmax([run[key] for run in runs])
                for run, pts in zip(runs, scaled, strict=True):
                    run[key] = pts
        else:
            points, proj = project(stores_and_tournaments, part=part)
            for k, pts in enumerate(points):
                runs[k][key] = pts
            explained[key] = tuple(proj.explained_variance_ratio)
    return Plane(tuple(runs), None if raw2d else by_side(explained))


@attrs.frozen
class StoredPoints:
    """The analysed tournament's points as stored, one per duel (ordered by Red, then Blue id).

    Attributes:
        xy: ``(N, 2)`` float64 points on the analysis' plane.
        fitness_red: ``(N,)`` float64 Red's fitness in each duel.
        fitness_blue: ``(N,)`` float64 Blue's.
        red_id: ``(N,)`` int64 the Red solution of each duel.
        blue_id: ``(N,)`` int64 the Blue one.
    """

    xy: np.ndarray
    fitness_red: np.ndarray
    fitness_blue: np.ndarray
    red_id: np.ndarray
    blue_id: np.ndarray

    def fitness(self, side: str) -> np.ndarray:
        """``(N,)`` the fitness of ``side`` (``"red"`` or ``"blue"``)."""
        return self.fitness_red if side == "red" else self.fitness_blue


def store_points(store: RunStore, t: Tournament, points: dict[str, np.ndarray]) -> None:
    """Store tournament ``t``'s valid points (keyed as :func:`side_parts`, each
    ``(R, B, 2)``) in ``analysis_points``, replacing the tag's earlier ones (TEMP tables on a
    read-only store: see :meth:`RunStore.ensure_tables`)."""
    rows = [(t.tag, key, int(t.red_ids[i]), int(t.blue_ids[j]), float(pts[i, j, 0]),
             float(pts[i, j, 1]))
            for key, pts in points.items()
            for i, j in zip(*np.nonzero(np.isfinite(pts).all(axis=2)), strict=True)]
    if store.writable:
        with store.conn:
            columns = [r[1] for r in store.conn.execute("PRAGMA table_info(analysis_points)")]
            if columns and "side" not in columns:  # an older store's points: derived, redrawn
                store.conn.execute("DROP TABLE analysis_points")
    store.ensure_tables(POINTS_SCHEMA)
    with store.conn:
        store.conn.execute("DELETE FROM analysis_points WHERE tag = ?", (t.tag,))
        store.conn.executemany("INSERT INTO analysis_points VALUES (?, ?, ?, ?, ?, ?)", rows)


def tournament_points(store: RunStore, side: str = "red") -> StoredPoints:
    """The analysed tournament's 2-D points (on the analysis' plane) with both sides' fitness.

    ``side``: whose points, for a per-side descriptor (otherwise every duel has one point).

    Raises:
        AnalysisError: the run has not been analysed.
    """
    try:
        rows = store.conn.execute(
            "SELECT p.x, p.y, d.fitness_red, d.fitness_blue, p.red_id, p.blue_id"
            " FROM analysis_points p JOIN analysis_duels d ON d.tag = p.tag AND"
            " d.red_id = p.red_id AND d.blue_id = p.blue_id WHERE p.tag = 'main'"
            " AND p.side IN (?, 'both') ORDER BY p.red_id, p.blue_id", (side,)).fetchall()
    except Exception:  # noqa: BLE001 - tables absent: never analysed
        rows = []
    if not rows:
        raise AnalysisError("this run has not been analysed: run `game analyze` first")
    a = np.array(rows, dtype=np.float64)
    return StoredPoints(a[:, :2], a[:, 2], a[:, 3], a[:, 4].astype(np.int64),
                        a[:, 5].astype(np.int64))


def run_descriptor(store: RunStore) -> Any:
    """The run's descriptor, built and bound as the run built it (for its ``labels`` and
    ``bounds``); None when this installation cannot build it (a plugin missing, a config it
    refuses)."""
    try:
        return build(run_config(store)).descriptor
    except (AnalysisError, ConfigError, PluginError):
        return None


def plane_labels(descriptor: Any, side: Side) -> tuple[str, str]:
    """The axis names of ``side``'s 2-D plane: the descriptor's ``labels`` of the part its
    archives hold (:func:`game.components.axis_labels`); ``descriptor 1``, ``descriptor 2``
    without a descriptor."""
    if descriptor is None:
        return ("descriptor 1", "descriptor 2")
    x, y = axis_labels(descriptor)[side_part(descriptor, side)][:2]
    return (x, y)
