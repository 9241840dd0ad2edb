"""The statistics a study reports: replication bands, Mann-Whitney U tests with Bonferroni
correction, significance stars.

The paper draws every curve over replications as "the median, and the shaded area the min and
max" (:func:`band`), tests variants with "a Mann-Whitney U test and Bonferroni correction"
(:func:`mann_whitney`) and marks significance as "* = p < 0.05, ** = p < 0.01,
*** = p < 0.001, and ns = not significant" (:func:`stars`).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence

import attrs
import numpy as np


@attrs.frozen
class Band:
    """A per-generation measure over replications.

    Attributes:
        generations: the generations, sorted.
        median, low, high: per generation, the median, minimum and maximum over the
            replications that have the generation.
        n: per generation, how many replications have it.
    """

    generations: tuple[int, ...]
    median: tuple[float, ...]
    low: tuple[float, ...]
    high: tuple[float, ...]
    n: tuple[int, ...]

    def at(self, generation: int) -> dict[str, float]:
        """Median, min and max at one generation (``{"median", "min", "max", "n"}``)."""
        i = self.generations.index(generation)
        return {"median": self.median[i], "min": self.low[i], "max": self.high[i],
                "n": self.n[i]}

    def last(self) -> dict[str, float]:
        """:meth:`at` the last generation."""
        return self.at(self.generations[-1])


def band(series: Sequence[Mapping[int, float]]) -> Band:
    """The median and min-max over replications of per-generation values (``series``: one
    ``{generation: value}`` per replication; NaN values are left out)."""
    gens = sorted({int(g) for s in series for g in s})
    med, lo, hi, n = [], [], [], []
    for g in gens:
        values = np.array([float(s[g]) for s in series if g in s], dtype=float)
        values = values[np.isfinite(values)]
        if not len(values):
            med.append(math.nan)
            lo.append(math.nan)
            hi.append(math.nan)
            n.append(0)
            continue
        med.append(float(np.median(values)))
        lo.append(float(values.min()))
        hi.append(float(values.max()))
        n.append(int(len(values)))
    return Band(tuple(gens), tuple(med), tuple(lo), tuple(hi), tuple(n))


def stars(p: float | None) -> str:
    """The paper's significance mark of a p-value: ``***`` (p < 0.001), ``**`` (< 0.01),
    ``*`` (< 0.05), else ``ns``; ``n/a`` for a missing p."""
    if p is None or not math.isfinite(p):
        return "n/a"
    if p < 0.001:
        return "***"
    if p < 0.01:
        return "**"
    if p < 0.05:
        return "*"
    return "ns"


@attrs.frozen
class Test:
    """A two-sided Mann-Whitney U test between two groups.

    Attributes:
        a, b: the groups' names.
        n_a, n_b: their sizes.
        median_a, median_b: their medians.
        u: the U statistic of ``a``.
        p: the p-value.
        p_corrected: ``p`` times the number of tests (Bonferroni), at most 1.
        stars: :func:`stars` of ``p_corrected``.
    """

    a: str
    b: str
    n_a: int
    n_b: int
    median_a: float
    median_b: float
    u: float
    p: float
    p_corrected: float
    stars: str

    def to_json(self) -> dict[str, object]:
        return attrs.asdict(self)


def mann_whitney(groups: Mapping[str, Sequence[float]],
                 pairs: Sequence[tuple[str, str]] | None = None,
                 n_tests: int | None = None) -> list[Test]:
    """Two-sided Mann-Whitney U tests between ``pairs`` of ``groups`` (default: every pair,
    in order), each p multiplied by ``n_tests`` (default: the number of pairs tested) and
    capped at 1 (Bonferroni). A group of fewer than one value gives NaN."""
    from scipy.stats import mannwhitneyu  # heavy: imported on first use

    names = list(groups)
    chosen = list(pairs) if pairs is not None else list(itertools.combinations(names, 2))
    factor = n_tests if n_tests is not None else max(1, len(chosen))
    out = []
    for a, b in chosen:
        xa = np.asarray(groups[a], dtype=float)
        xb = np.asarray(groups[b], dtype=float)
        if len(xa) and len(xb):
            res = mannwhitneyu(xa, xb, alternative="two-sided")
            u, p = float(res.statistic), float(res.pvalue)
        else:
            u, p = math.nan, math.nan
        pc = min(1.0, p * factor) if math.isfinite(p) else math.nan
        out.append(Test(a, b, len(xa), len(xb),
                        float(np.median(xa)) if len(xa) else math.nan,
                        float(np.median(xb)) if len(xb) else math.nan, u, p, pc, stars(pc)))
    return out
