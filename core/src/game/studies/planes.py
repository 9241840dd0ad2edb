"""One plane over several runs' tournaments, with each duel's stored features: what a domain's
section colours by a feature of its own (Wrestling's "2D PCA of the visual embedding with
velocity": "a single PCA is used for all replications of all variants").

:func:`joint_plane` loads each run's analysed intergenerational tournament (tag ``main``) and
places every valid duel on one plane (:func:`game.analysis.points.duel_points`: one PCA over
every run's behaviours, min-max scaled to [0, 1]; a 2-D behaviour's min-max plane), with the
features the run stored for it (those of at most
:data:`game.model.MAX_STORED_FEATURE` numbers).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import attrs
import numpy as np

from ..analysis.points import duel_points
from ..analysis.tournament import load, run_config, sides
from ..config import build
from ..errors import AnalysisError
from .context import StudyRun


@attrs.frozen(eq=False)
class RunPlane:
    """One run's tournament duels on the joint plane.

    Attributes:
        run: the run.
        red_ids, blue_ids: ``(R,)``, ``(B,)`` the tournament's Red and Blue tasks.
        points: ``(R, B, 2)`` float64, each duel's point (Red's half for a per-side
            descriptor), NaN where the duel is invalid.
        features: ``(R, B)`` object array of the duels' stored feature dicts.
        valid: ``(R, B)`` bool.
        fitness_red, fitness_blue: ``(R, B)`` float64 (NaN where invalid).
    """

    run: StudyRun
    red_ids: np.ndarray
    blue_ids: np.ndarray
    points: np.ndarray
    features: np.ndarray
    valid: np.ndarray
    fitness_red: np.ndarray
    fitness_blue: np.ndarray

    def feature(self, name: str, reduce: Any = np.mean) -> np.ndarray:
        """``(R, B)`` float64: ``reduce`` of feature ``name`` of every valid duel (NaN where
        the duel is invalid or lacks it)."""
        out = np.full(self.valid.shape, np.nan)
        for i, j in zip(*np.nonzero(self.valid), strict=True):
            f = self.features[i, j]
            if isinstance(f, dict) and name in f:
                out[i, j] = float(reduce(np.asarray(f[name], dtype=np.float64)))
        return out


@attrs.frozen(eq=False)
class JointPlane:
    """Several runs' tournaments on one plane.

    Attributes:
        runs: one :class:`RunPlane` per run, in the order given.
        explained: the PCA's explained variance ratio (its first two components); None for
            a 2-D descriptor (no PCA).
    """

    runs: tuple[RunPlane, ...]
    explained: tuple[float, ...] | None


def joint_plane(runs: Sequence[StudyRun]) -> JointPlane:
    """Every run's analysed tournament on one plane (module docstring); the runs must share
    their descriptor (the first run's places them all).

    Raises:
        AnalysisError: no run, or a run without a store or analysis.
    """
    if not runs:
        raise AnalysisError("a joint plane needs at least one analysed run")
    loaded = []
    for r in runs:
        if r.store is None or r.analysis is None:
            raise AnalysisError(f"run {r.name} is not analysed")
        a = r.analysis
        red, blue = sides(r.store, sorted({*a.generations.red, *a.generations.blue}))
        loaded.append((r.store, load(r.store, "main", red, blue)))
    descriptor = build(run_config(runs[0].store)).descriptor  # type: ignore[arg-type]
    plane = duel_points(loaded, descriptor)
    out = []
    for k, (r, (_, t)) in enumerate(zip(runs, loaded, strict=True)):
        out.append(RunPlane(r, t.red_ids, t.blue_ids, plane.sides(k).red, t.features, t.valid,
                            t.fitness_red, t.fitness_blue))
    return JointPlane(tuple(out), None if plane.explained is None
                      else tuple(float(v) for v in plane.explained.red))
