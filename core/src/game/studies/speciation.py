"""Morphological speciation: k-modes over categorical genomes, and species per generation.

The paper ("Morphological speciation", Wrestling) clusters "all the elites' morphologies from
each generation" with k-modes (k = 5): "compared to k-means, which uses an Euclidean
distance, k-modes handles categorical data using the Hamming distance", and calls the
clusters species. Then, per species and generation, it counts the elites, notes the first
generation each species appears in ("all species are discovered in the first generation")
and averages the Elo of the intergenerational tournament.

:func:`kmodes` is Huang's k-modes, written here on numpy (the reference uses the ``kmodes``
package: random initialisation, ``n_init`` 5):

1. initial modes: ``k`` distinct rows drawn uniformly at random (without replacement among
   the distinct rows);
2. assign every row to its nearest mode by Hamming distance (ties: the lower cluster index);
3. each mode becomes, attribute by attribute, the most frequent value of its cluster (ties:
   the smaller value); a cluster left empty takes the row farthest from its own mode (ties:
   the lower row index) from a cluster of more than one row;
4. repeat 2-3 until no row changes cluster (or ``max_iter``).

The whole run is repeated ``n_init`` times from one seeded generator and the lowest cost (sum
of each row's Hamming distance to its mode) is kept (ties: the earlier). Updates are batch
(every row assigned, then every mode updated), where the package updates modes row by row;
both stop at a local optimum of the same cost. Species are then numbered by decreasing size
(ties: the earlier first appearance, then the smaller mode in lexicographic order), so a
report names the same species the same way for a given seed.
"""

from __future__ import annotations

from collections.abc import Sequence

import attrs
import numpy as np


@attrs.frozen(eq=False)
class KModes:
    """A k-modes clustering of categorical rows.

    Attributes:
        labels: ``(n,)`` int64, each row's species in ``0..k-1``.
        modes: ``(k, m)`` int64, each species' mode (one value per attribute).
        cost: the sum of every row's Hamming distance to its species' mode.
        n_iter: assignment steps of the kept run.
    """

    labels: np.ndarray
    modes: np.ndarray
    cost: int
    n_iter: int

    @property
    def k(self) -> int:
        """The number of species."""
        return int(len(self.modes))

    def sizes(self) -> np.ndarray:
        """``(k,)`` rows per species."""
        return np.bincount(self.labels, minlength=self.k)


def hamming(rows: np.ndarray, modes: np.ndarray) -> np.ndarray:
    """``(n, k)`` Hamming distances (attributes that differ) of ``rows`` ``(n, m)`` to
    ``modes`` ``(k, m)``."""
    rows = np.asarray(rows)
    modes = np.asarray(modes)
    return (rows[:, None, :] != modes[None, :, :]).sum(axis=2).astype(np.int64)


def column_modes(rows: np.ndarray) -> np.ndarray:
    """``(m,)`` the most frequent value of each column of ``rows`` ``(n, m)`` (n >= 1) of
    non-negative integers (ties: the smaller value)."""
    rows = np.asarray(rows, dtype=np.int64)
    top = int(rows.max()) + 1
    counts = np.zeros((rows.shape[1], top), dtype=np.int64)
    for j in range(rows.shape[1]):
        counts[j] = np.bincount(rows[:, j], minlength=top)
    return counts.argmax(axis=1)  # argmax takes the first maximum: the smaller value


def kmodes_from(rows: np.ndarray, modes: np.ndarray, max_iter: int = 100) -> KModes:
    """Huang's iteration (steps 2-4 of the module docstring) from the initial ``modes``
    ``(k, m)``; the species are numbered as the initial modes are."""
    x = _rows(rows)
    modes = np.array(modes, dtype=np.int64, copy=True)
    if modes.ndim != 2 or modes.shape[1] != x.shape[1] or not len(modes):
        raise ValueError(f"initial modes of shape {modes.shape} do not fit rows of "
                         f"{x.shape[1]} attributes")
    k = len(modes)
    labels = np.full(len(x), -1, dtype=np.int64)
    n_iter = 0
    while n_iter < max(1, int(max_iter)):
        n_iter += 1
        dist = hamming(x, modes)
        new = dist.argmin(axis=1)  # argmin takes the first minimum: the lower index
        new = _fill_empty(new, dist, k)
        changed = not np.array_equal(new, labels)
        labels = new
        for c in range(k):
            members = x[labels == c]
            if len(members):
                modes[c] = column_modes(members)
        if not changed:
            break
    cost = int(hamming(x, modes)[np.arange(len(x)), labels].sum())
    return KModes(labels, modes, cost, n_iter)


def _fill_empty(labels: np.ndarray, dist: np.ndarray, k: int) -> np.ndarray:
    """Give each empty cluster the row farthest from its own mode, taken from a cluster that
    keeps at least one row (step 3)."""
    labels = labels.copy()
    for c in range(k):
        if np.any(labels == c):
            continue
        sizes = np.bincount(labels, minlength=k)
        own = dist[np.arange(len(labels)), labels]
        movable = sizes[labels] > 1
        if not movable.any():
            break  # fewer rows than clusters: nothing to move
        far = np.where(movable, own, -1)
        labels[int(far.argmax())] = c
    return labels


def kmodes(rows: np.ndarray, k: int, *, n_init: int = 5, seed: int = 0,
           max_iter: int = 100) -> KModes:
    """k-modes of categorical ``rows`` ``(n, m)`` (non-negative integers) into at most ``k``
    species (module docstring): the best of ``n_init`` runs from random distinct rows, with
    one generator seeded by ``seed``; species numbered by decreasing size. Fewer distinct
    rows than ``k`` make that many species."""
    x = _rows(rows)
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"k must be a whole number of at least 1, got {k!r}")
    if n_init < 1:
        raise ValueError(f"n_init must be at least 1, got {n_init!r}")
    distinct = np.unique(x, axis=0)
    k = min(int(k), len(distinct))
    rng = np.random.default_rng(seed)
    best: KModes | None = None
    for _ in range(int(n_init)):
        start = distinct[rng.choice(len(distinct), size=k, replace=False)]
        result = kmodes_from(x, start, max_iter)
        if best is None or result.cost < best.cost:
            best = result
    assert best is not None
    return _numbered(best)


def _numbered(result: KModes) -> KModes:
    """Species renumbered by decreasing size, then first row, then mode (lexicographic)."""
    sizes = result.sizes()
    first = np.array([np.flatnonzero(result.labels == c)[0] if sizes[c] else len(result.labels)
                      for c in range(result.k)])
    keys = [tuple(m) for m in result.modes.tolist()]
    order = sorted(range(result.k), key=lambda c: (-sizes[c], first[c], keys[c]))
    new = np.empty(result.k, dtype=np.int64)
    new[order] = np.arange(result.k)
    return KModes(new[result.labels], result.modes[order], result.cost, result.n_iter)


def _rows(rows: np.ndarray) -> np.ndarray:
    x = np.asarray(rows)
    if x.ndim != 2 or not len(x) or not x.shape[1]:
        raise ValueError(f"k-modes needs a non-empty (n, m) array of codes, got shape {x.shape}")
    if not np.issubdtype(x.dtype, np.integer):
        if not np.all(np.equal(np.mod(x, 1), 0)):
            raise ValueError("k-modes needs integer codes")
    x = x.astype(np.int64)
    if x.min() < 0:
        raise ValueError("k-modes needs non-negative integer codes")
    return x


def one_hot(rows: np.ndarray, n_values: int | None = None) -> np.ndarray:
    """``(n, m * n_values)`` float64 one-hot encoding of codes ``(n, m)`` in
    ``0..n_values-1`` (default: the largest code + 1), attribute by attribute."""
    x = _rows(rows)
    v = int(x.max()) + 1 if n_values is None else int(n_values)
    if x.max() >= v:
        raise ValueError(f"a code {int(x.max())} is not below n_values {v}")
    out = np.zeros((len(x), x.shape[1] * v))
    idx = np.arange(x.shape[1]) * v
    out[np.arange(len(x))[:, None], idx[None, :] + x] = 1.0
    return out


@attrs.frozen(eq=False)
class Species:
    """Species through generations.

    Attributes:
        generations: the generations, sorted.
        counts: ``(G, k)`` int64, rows of each species in each generation.
        first: ``(k,)`` the first generation each species appears in (None: never).
    """

    generations: tuple[int, ...]
    counts: np.ndarray
    first: tuple[int | None, ...]

    def share_first(self) -> float:
        """The share of species (among those that appear) already in the first generation."""
        seen = [f for f in self.first if f is not None]
        if not seen or not self.generations:
            return float("nan")
        return sum(f == self.generations[0] for f in seen) / len(seen)


def species_per_generation(labels: Sequence[int], generations: Sequence[int], k: int
                           ) -> Species:
    """How many rows of each species each generation holds, and each species' first
    generation (``labels[i]`` is row ``i``'s species, ``generations[i]`` its generation)."""
    lab = np.asarray(labels, dtype=np.int64)
    gen = np.asarray(generations, dtype=np.int64)
    if lab.shape != gen.shape:
        raise ValueError("labels and generations must have one value per row")
    gens = tuple(int(g) for g in np.unique(gen))
    counts = np.zeros((len(gens), k), dtype=np.int64)
    for i, g in enumerate(gens):
        counts[i] = np.bincount(lab[gen == g], minlength=k)[:k]
    first = tuple(next((gens[i] for i in range(len(gens)) if counts[i, c]), None)
                  for c in range(k))
    return Species(gens, counts, first)


def mean_per_generation(labels: Sequence[int], generations: Sequence[int],
                        values: Sequence[float], k: int) -> dict[int, np.ndarray]:
    """For each generation, ``(k,)`` the mean of ``values`` over each species' rows (NaN
    where the species has no row, or only NaN values, in that generation)."""
    lab = np.asarray(labels, dtype=np.int64)
    gen = np.asarray(generations, dtype=np.int64)
    val = np.asarray(values, dtype=np.float64)
    out: dict[int, np.ndarray] = {}
    for g in np.unique(gen):
        row = np.full(k, np.nan)
        for c in range(k):
            v = val[(gen == g) & (lab == c)]
            v = v[np.isfinite(v)]
            if len(v):
                row[c] = float(v.mean())
        out[int(g)] = row
    return out
