"""The search space (behaviour trees) and the paper's variation operator.

Variation (paper, "Behavior Tree as Controller"): each child is made by one of five operators,
drawn with the paper's probabilities (:data:`OPERATORS`):

- ``delete`` (35 %): remove a random subtree (never the root, never a composite's only child,
  so no composite is left empty; a tree with nothing removable gets ``add`` instead);
- ``add`` (21 %): insert a random node at a random place (a random position among the children
  of a random composite); the node is a random leaf, or with probability 1/3 a random
  composite holding one random leaf; a lone-leaf tree is wrapped in a new composite;
- ``change`` (7 %): change a random node's parameters: a leaf gets one qualifier re-drawn
  (``stand``, which has none, becomes another action), a composite flips Sequence/Fallback;
- ``replace`` (7 %): replace a random node with a random one of the same arity: a leaf with a
  random leaf, a composite with a random composite over the same children;
- ``crossover`` (30 %): copy a random subtree of the second parent to a random place of the
  first (as ``add`` places a node).

A child with more than :data:`~game_parabellum.trees.MAX_LEAVES` leaves, or nested deeper than
:data:`~game_parabellum.trees.MAX_DEPTH`, is re-drawn (up to 100
times, then the first parent is returned unchanged). ``size`` is the number of nodes.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from game import SearchSpace, Variation

from . import trees as T

ENCODING = "parabellum-tree"
#: (name, probability): the paper's
OPERATORS = (("delete", 0.35), ("add", 0.21), ("change", 0.07), ("replace", 0.07),
             ("crossover", 0.30))

#: hand-written trees: ``init_tasks = "<name>"`` starts Blue from them
NAMED = {
    "stand": ["A(stand)"],
    "classic": [
        "A(stand)",
        "F(A(attack closest any), A(move toward closest enemy any), A(stand))",
        "F(A(attack random any), A(heal weakest any), A(move toward closest enemy any))",
        "F(S(C(is_dying self 25), A(move away closest enemy any)), A(attack weakest any), "
        "A(move toward closest enemy any))",
    ],
}


class Trees(SearchSpace):
    """Behaviour trees, one per side, as nested tuples (see :mod:`game_parabellum.trees`)."""

    encoding = ENCODING
    phenotype = ENCODING

    def __init__(self, init_depth: int = 3, init_shape: str = "reference"):
        if init_depth < 0:
            raise ValueError(f"domain.init_depth must not be negative, got {init_depth}")
        if init_shape not in T.INIT_SHAPES:
            raise ValueError(f"domain.init_shape must be one of {', '.join(T.INIT_SHAPES)}, "
                             f"got {init_shape!r}")
        self.init_depth = init_depth
        self.init_shape = init_shape

    def sample(self, rng: np.random.Generator, side) -> T.Tree:
        """A random tree of depth at most ``init_depth``, drawn as ``init_shape`` says
        (:func:`~game_parabellum.trees.random_tree_reference` or
        :func:`~game_parabellum.trees.random_tree`)."""
        if self.init_shape == "reference":
            return T.random_tree_reference(rng, self.init_depth)
        return T.random_tree(rng, self.init_depth)

    def validate(self, genome: Any, side) -> str | None:
        """``None`` for a valid tree, else the one-line reason."""
        return T.invalid_reason(genome)

    def to_json(self, genome: T.Tree) -> str:
        """The tree's text form."""
        return T.unparse(genome)

    def from_json(self, data: Any) -> T.Tree:
        """The tree of a text form (``TreeError``, one line, when it is not one)."""
        return T.parse(data)

    def size(self, genome: T.Tree) -> float:
        """The number of nodes."""
        return float(T.n_nodes(genome))

    def named_genomes(self, side) -> dict[str, list[T.Tree]]:
        """Hand-written trees, by list name (``init_tasks``)."""
        return {k: [T.parse(t) for t in v] for k, v in NAMED.items()}


def _pick(rng: np.random.Generator, items: list) -> Any:
    return items[int(rng.integers(len(items)))]


def _place(tree: T.Tree, node: T.Tree, rng: np.random.Generator) -> T.Tree:
    """``node`` inserted at a random place of ``tree`` (a lone leaf is wrapped first)."""
    composites = [p for p, n in T.walk(tree) if n[0] in T.COMPOSITES]
    if not composites:
        kids = (tree, node) if rng.random() < 0.5 else (node, tree)
        return (T.COMPOSITES[int(rng.integers(2))], kids)
    path = _pick(rng, composites)
    return T.insert(tree, path, int(rng.integers(len(T.get(tree, path)[1]) + 1)), node)


def delete(tree: T.Tree, other: T.Tree, rng: np.random.Generator) -> T.Tree:
    """Remove a random subtree (not the root, not an only child)."""
    paths = [p for p, _ in T.walk(tree) if p and len(T.get(tree, p[:-1])[1]) >= 2]
    if not paths:
        return add(tree, other, rng)
    return T.replace(tree, _pick(rng, paths), None)


def add(tree: T.Tree, other: T.Tree, rng: np.random.Generator) -> T.Tree:
    """Insert a random leaf (or a composite holding one) at a random place."""
    node = T.random_leaf(rng)
    if rng.random() < 1 / 3:
        node = (T.COMPOSITES[int(rng.integers(2))], (node,))
    return _place(tree, node, rng)


def change(tree: T.Tree, other: T.Tree, rng: np.random.Generator) -> T.Tree:
    """Change a random node's parameters."""
    path, node = _pick(rng, list(T.walk(tree)))
    if node[0] in T.COMPOSITES:
        new = ("F" if node[0] == "S" else "S", node[1])
    elif len(node[1]) == 1:  # no qualifiers (stand): another action
        new = node
        while new == node:
            new = T.random_leaf(rng, node[0])
    else:
        new = T.random_params(rng, node)
    return T.replace(tree, path, new)


def replace(tree: T.Tree, other: T.Tree, rng: np.random.Generator) -> T.Tree:
    """Replace a random node with a random node of the same arity."""
    path, node = _pick(rng, list(T.walk(tree)))
    if node[0] in T.COMPOSITES:
        new = (T.COMPOSITES[int(rng.integers(2))], node[1])
    else:
        new = T.random_leaf(rng)
    return T.replace(tree, path, new)


def crossover(tree: T.Tree, other: T.Tree, rng: np.random.Generator) -> T.Tree:
    """Copy a random subtree of ``other`` to a random place of ``tree``."""
    return _place(tree, _pick(rng, list(T.walk(other)))[1], rng)


_FUNCTIONS = {"delete": delete, "add": add, "change": change, "replace": replace,
              "crossover": crossover}


class Mutation(Variation):
    """The paper's five operators with its probabilities; two parents (for crossover)."""

    encoding = ENCODING
    n_parents = 2

    def __init__(self):
        self.names = [name for name, _ in OPERATORS]
        self.p = np.array([p for _, p in OPERATORS])

    def vary(self, parents: Sequence[T.Tree], rng: np.random.Generator, side,
             space) -> T.Tree:
        """A child of ``parents[0]`` (and ``parents[1]`` for crossover), at most 100 leaves and
        100 levels deep."""
        first = parents[0]
        second = parents[1] if len(parents) > 1 else parents[0]
        for _ in range(100):
            op = self.names[int(rng.choice(len(self.names), p=self.p))]
            child = _FUNCTIONS[op](first, second, rng)
            if len(T.leaves(child)) <= T.MAX_LEAVES and T.depth(child) <= T.MAX_DEPTH:
                return child
        return first
