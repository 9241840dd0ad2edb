"""The report's plots: matplotlib's Agg renderer through ``Figure`` objects, never pyplot, so
that building a report changes no global matplotlib state. Every figure is saved as PNG (shown
on the page) and SVG beside it (:func:`save`); the per-generation curves the measure sections
share are :mod:`.curves`.

This module and :mod:`.page` import nothing of :mod:`game.studies`, whose package imports
them (a section may: :mod:`.curves` and :mod:`.compare` do)."""

from __future__ import annotations

import numpy as np

from ...model import BLUE, RED
from .page import Written

SIDE_COLOURS = {RED: "#c62828", BLUE: "#1f4fb4"}


def figure(width: float, height: float):
    """A matplotlib figure of ``width`` x ``height`` inches at 100 dpi."""
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=100, layout="constrained")


def save(fig, written: Written, name: str) -> str:
    """Save ``fig`` as ``name`` (``X.png``) and as ``X.svg`` beside it in the report's folder
    (both noted for the manifest); ``name``."""
    fig.savefig(written.folder / written.add(name), dpi=100)
    svg = name.rsplit(".", 1)[0] + ".svg"
    fig.savefig(written.folder / written.add(svg), metadata={"Date": None})
    return name


def cmap(side: str):
    """The side's sequential colour map without its near-white end, so that the lowest values
    still show on a white background."""
    from matplotlib import colormaps
    from matplotlib.colors import ListedColormap

    base = colormaps["Reds" if side == RED else "Blues"]
    return ListedColormap(base(np.linspace(0.25, 1.0, 256)))
