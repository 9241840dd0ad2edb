"""Studies: each of the paper's experiments as data, run and reported by one command each.

``game study list`` shows the installed studies, ``game study run NAME --scale small --out
DIR`` runs (or continues) every run of one, ``game study report DIR`` writes its figures
(PNG and SVG), tables (CSV) and ``findings.json``. A domain ships its studies through the
``register_studies`` hook: ``register(name, factory, help="")`` where ``factory()`` returns a
:class:`Study`. This package is public API for plugins, as :mod:`game.testing` is: a study's
definition and its domain's own report sections use the names below.

- the data: :class:`Study`, :class:`Arm`, :class:`StudyMatchup`, :class:`Scale`
  (:mod:`.model`);
- what a section reads and writes: :class:`StudyContext`, :class:`StudyRun`
  (:mod:`.context`), and :class:`Section`, :func:`esc`, :func:`note`, :func:`num`,
  :func:`figure` for its HTML and plots;
- duels a section plays: :func:`round_robin`, :func:`play_pairs`, :func:`genomes_of`,
  :func:`top_tasks` (:mod:`.play`);
- the core's sections (:mod:`.sections`) and measures (:mod:`.stats`, and the modules below).
"""

from __future__ import annotations

from ..analysis.report.page import Section, esc, note, num
from ..analysis.report.plots import figure
from .binning import (
    GridTable,
    grid_table,
    normalise,
    plane_cells,
    rebin_best,
    top_by_fitness,
    union_bounds,
)
from .context import StudyContext, StudyRun
from .frames import FrameRobustness, frame_robustness, overlap, quartiles, selection_overlaps
from .model import SCALES, Arm, RunSpec, Scale, Study, StudyMatchup
from .planes import JointPlane, RunPlane, joint_plane
from .play import Duels, RoundRobin, genomes_of, play_pairs, round_robin, top_tasks
from .speciation import (
    KModes,
    Species,
    kmodes,
    mean_per_generation,
    one_hot,
    species_per_generation,
)

#: the submodules a plugin may import (``from game.studies import sections``)
PUBLIC_MODULES = ("sections", "stats")

__all__ = [
    "SCALES", "Arm", "Duels", "FrameRobustness", "JointPlane", "KModes", "RoundRobin",
    "RunPlane", "RunSpec", "Scale", "Section", "Species", "Study", "StudyContext",
    "StudyMatchup", "StudyRun", "esc", "figure", "frame_robustness", "genomes_of",
    "joint_plane", "kmodes", "mean_per_generation", "note", "num", "one_hot", "overlap",
    "play_pairs", "quartiles", "round_robin", "selection_overlaps", "species_per_generation",
    "top_tasks",
    # binning (2-D planes)
    "GridTable", "grid_table", "normalise", "plane_cells", "rebin_best", "top_by_fitness",
    "union_bounds",
]
