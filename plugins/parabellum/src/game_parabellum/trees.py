"""Behaviour trees: the genome of a Parabellum side, its text form, random trees, validation.

A tree is an immutable nested tuple, so it is hashable, picklable and cheap to copy:

- a composite ``("S", (child, ...))`` (Sequence: stops at the first child that fails) or
  ``("F", (child, ...))`` (Fallback: stops at the first child that succeeds), with at least one
  child;
- an action leaf ``("A", (name, *qualifiers))`` or a condition leaf ``("C", (name, *qualifiers))``.

Its text form (what the run store keeps, and what a user types) is the same structure written
out, e.g. ``F(S(C(in_sight enemy any), A(attack closest any)), A(stand))``; :func:`parse` and
:func:`unparse` are inverses (``unparse(parse(t)) == t`` for every printed ``t``, and
``parse(unparse(tree)) == tree`` for every tree). Whitespace around commas and parentheses is
free when parsing; printing uses one space after each comma. A bad text raises
:class:`TreeError` with one line that names the (1-based) character where it went wrong.

Atomics and their qualifiers (``<crit>``: closest farthest weakest strongest random; ``<type>``:
one of the five unit types or ``any``; ``<who>``: ally enemy; ``<name>``: a named target
position of the side, ``t0`` .. ``t4``, the reference's slots A .. E):

==================================================  ==============================================
``A(stand)``                                        do nothing (also what a unit does when no
                                                    action of its tree is valid)
``A(attack <crit> <type>)``                         attack the ``<crit>`` enemy of ``<type>`` in
                                                    reach
``A(heal <crit> <type>)``                           heal the ``<crit>`` damaged ally in reach
``A(move toward|away <crit> <who> <type>)``         one step toward / away from the ``<crit>``
                                                    ``<who>`` of ``<type>`` in sight
``A(go_to <name> 0|25|50|100)``                     step toward target position ``<name>`` until
                                                    within that % of sight of it
``A(set_target <name> <crit> <who> <type>)``        mark the position of the ``<crit>`` ``<who>``
                                                    of ``<type>`` in sight as ``<name>``
``C(in_sight <who> <type>)``                        an ally / enemy of ``<type>`` is in sight
``C(in_reach <who> <src> <s> <type>)``              ... ``them_from_me``: within my range
                                                    + ``s`` (0-3) steps of my speed;
                                                    ``me_from_them``: I am within its range
                                                    + ``s`` steps of its speed; the short
                                                    form ``C(in_reach <who> <type>)`` is
                                                    ``them_from_me 0`` (and prints so)
``C(is_dying self|ally|enemy 25|50|75)``            my health, or an ally's / enemy's in sight,
                                                    is below that % of its maximum
``C(is_type <unit type>)``                          I am of that type
``C(is_set_target <name>)``                         target position ``<name>`` has been set
==================================================  ==============================================

Validity (when an action "succeeds") is defined in :mod:`game_parabellum.battle`. A tree has at
most :data:`MAX_LEAVES` (100, the paper's limit) leaves and is nested at most :data:`MAX_DEPTH`
(100) levels deep (a lone leaf has depth 0); its ``size`` is its number of nodes. Parsing,
printing, walking and validating are iterative, so a deeply nested text or tuple is refused
with a :class:`TreeError` (or an invalid reason), never a ``RecursionError``.
"""

from __future__ import annotations

import re
import reprlib
from collections.abc import Iterator
from typing import Any

import numpy as np

UNIT_TYPES = ("spearman", "archer", "cavalry", "healer", "grenadier")
TYPES_ANY = (*UNIT_TYPES, "any")
CRITERIA = ("closest", "farthest", "weakest", "strongest", "random")
WHO = ("ally", "enemy")
TARGETS = ("t0", "t1", "t2", "t3", "t4")  # the reference's slots A..E
MARGINS = ("0", "25", "50", "100")
THRESHOLDS = ("25", "50", "75")
DIRECTIONS = ("toward", "away")
#: ``in_reach``'s source: ``them_from_me`` = within my range (+ steps x my speed),
#: ``me_from_them`` = I am within theirs (+ steps x their speed), as the reference's
SOURCES = ("me_from_them", "them_from_me")
STEPS = ("0", "1", "2", "3")

#: each action's qualifiers, in the order they are written
ACTIONS: dict[str, tuple[tuple[str, ...], ...]] = {
    "stand": (),
    "attack": (CRITERIA, TYPES_ANY),
    "heal": (CRITERIA, TYPES_ANY),
    "move": (DIRECTIONS, CRITERIA, WHO, TYPES_ANY),
    "go_to": (TARGETS, MARGINS),
    "set_target": (TARGETS, CRITERIA, WHO, TYPES_ANY),
}
#: each condition's qualifiers
CONDITIONS: dict[str, tuple[tuple[str, ...], ...]] = {
    "in_sight": (WHO, TYPES_ANY),
    "in_reach": (WHO, SOURCES, STEPS, TYPES_ANY),
    "is_dying": (("self", "ally", "enemy"), THRESHOLDS),
    "is_type": (UNIT_TYPES,),
    "is_set_target": (TARGETS,),
}
LEAVES = {"A": ACTIONS, "C": CONDITIONS}
COMPOSITES = ("S", "F")
MAX_LEAVES = 100
#: the deepest nesting of a valid tree (composites inside composites; a lone leaf has depth 0)
MAX_DEPTH = 100

Tree = tuple  # ("S"|"F", children) or ("A"|"C", params)


class TreeError(ValueError):
    """A tree text or structure that is not a valid behaviour tree; the message is one line."""


# -- text form ---------------------------------------------------------------------------------

_TOKEN = re.compile(r"\s*(?:([(),])|([A-Za-z0-9_]+))")


def parse(text: str) -> Tree:
    """The tree written in ``text``; :class:`TreeError` (one line, with the position) if bad."""
    if not isinstance(text, str):
        raise TreeError(f"a tree must be text, got {type(text).__name__}")
    tokens: list[tuple[int, str]] = []
    pos = 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            if text[pos:].strip() == "":
                break
            raise TreeError(f"bad tree at character {pos + 1}: unexpected {text[pos]!r}")
        tokens.append((m.start(m.lastindex) + 1, m.group(m.lastindex)))  # 1-based
        pos = m.end()
    if not tokens:
        raise TreeError("empty tree text")
    tree, i = _parse_node(tokens, 0)
    if i != len(tokens):
        raise TreeError(f"bad tree at character {tokens[i][0]}: text after the root node")
    reason = invalid_reason(tree)
    if reason:
        raise TreeError(reason)
    return tree


def _expect(tokens, i, want):
    if i >= len(tokens):
        raise TreeError(f"bad tree: text ends where {want!r} was expected")
    if tokens[i][1] != want:
        raise TreeError(f"bad tree at character {tokens[i][0]}: expected {want!r}, "
                        f"got {tokens[i][1]!r}")
    return i + 1


def _parse_node(tokens, i) -> tuple[Tree, int]:
    """The node starting at token ``i`` and the index after it (iterative: an explicit stack
    of the open composites, at most :data:`MAX_DEPTH` of them)."""
    stack: list[tuple[str, list[Tree]]] = []  # open composites: (kind, children so far)
    while True:
        if i >= len(tokens):
            raise TreeError("bad tree: text ends where a node was expected")
        at, kind = tokens[i]
        if kind not in ("S", "F", "A", "C"):
            raise TreeError(f"bad tree at character {at}: expected a node S(, F(, A( or C(, "
                            f"got {kind!r}")
        i = _expect(tokens, i + 1, "(")
        if kind in COMPOSITES:
            if len(stack) >= MAX_DEPTH:
                raise TreeError(f"bad tree at character {at}: nested more than {MAX_DEPTH} "
                                "levels deep")
            stack.append((kind, []))
            continue  # its first child
        words = []
        while i < len(tokens) and tokens[i][1] not in "(),":
            words.append(tokens[i][1])
            i += 1
        i = _expect(tokens, i, ")")
        if kind == "C" and len(words) == 3 and words[0] == "in_reach":
            words = [words[0], words[1], "them_from_me", "0", words[2]]  # the short form
        node: Tree = (kind, tuple(words))
        reason = _leaf_reason(node)
        if reason:
            raise TreeError(f"bad tree at character {at}: {reason}")
        while True:  # close the composites this node ends
            if not stack:
                return node, i
            stack[-1][1].append(node)
            if i < len(tokens) and tokens[i][1] == ",":
                i += 1
                break  # the next sibling
            i = _expect(tokens, i, ")")
            parent, children = stack.pop()
            node = (parent, tuple(children))


def unparse(tree: Tree) -> str:
    """The text form of ``tree`` (iterative: any depth)."""
    out: list[str] = []
    stack: list[Any] = [tree]  # nodes still to print, and the literal text between them
    while stack:
        item = stack.pop()
        if isinstance(item, str):
            out.append(item)
            continue
        kind, body = item
        if kind in COMPOSITES:
            out.append(f"{kind}(")
            parts: list[Any] = []
            for j, child in enumerate(body):
                if j:
                    parts.append(", ")
                parts.append(child)
            parts.append(")")
            stack.extend(reversed(parts))
        else:
            if body[0] == "in_reach" and body[2:4] == ("them_from_me", "0"):
                body = (body[0], body[1], body[4])  # the short form
            out.append(f"{kind}({' '.join(body)})")
    return "".join(out)


# -- structure ---------------------------------------------------------------------------------

def _leaf_reason(leaf: Tree) -> str | None:
    kind, params = leaf
    table = LEAVES[kind]
    what = "action" if kind == "A" else "condition"
    if not params:
        return f"{what} without a name; choose from: {', '.join(table)}"
    name, quals = params[0], params[1:]
    if name not in table:
        return f"unknown {what} {name!r}; choose from: {', '.join(table)}"
    spec = table[name]
    if len(quals) != len(spec):
        return (f"{what} {name!r} takes {len(spec)} qualifier(s) "
                f"({' '.join('|'.join(s) for s in spec) or 'none'}), got {len(quals)}")
    for q, choices in zip(quals, spec, strict=True):
        if q not in choices:
            return f"{what} {name!r}: qualifier {q!r} is not one of {'|'.join(choices)}"
    return None


def invalid_reason(tree: Any) -> str | None:
    """``None`` when ``tree`` is a valid behaviour tree, else a one-line reason."""
    n_leaves = 0
    stack = [(tree, 0)]  # (node, its depth)
    while stack:
        node, level = stack.pop()
        if not (isinstance(node, tuple) and len(node) == 2 and node[0] in ("S", "F", "A", "C")
                and isinstance(node[1], tuple)):
            return f"not a tree node: {_short(node)}"
        kind, body = node
        if kind in COMPOSITES:
            if not body:
                return f"a {kind} node needs at least one child"
            if level >= MAX_DEPTH:
                return f"the tree is nested more than {MAX_DEPTH} levels deep"
            stack.extend((child, level + 1) for child in body)
        else:
            if not all(isinstance(p, str) for p in body):
                return f"leaf qualifiers must be words: {_short(body)}"
            reason = _leaf_reason(node)
            if reason:
                return reason
            n_leaves += 1
            if n_leaves > 100 * MAX_LEAVES:  # stop: shared subtrees can repeat exponentially
                return f"the tree has more than {100 * MAX_LEAVES} leaves; at most " \
                       f"{MAX_LEAVES} are allowed"
    if n_leaves > MAX_LEAVES:
        return f"the tree has {n_leaves} leaves; at most {MAX_LEAVES} are allowed"
    return None


_REPR = reprlib.Repr()
_REPR.maxlevel, _REPR.maxstring, _REPR.maxother = 3, 40, 40


def _short(value: Any) -> str:
    """A short repr of ``value`` (at most 60 characters, a few levels: safe on any depth)."""
    return _REPR.repr(value)[:60]


def leaves(tree: Tree) -> list[Tree]:
    """The leaves of ``tree`` in preorder (leftmost depth-first), the order they are ticked."""
    out: list[Tree] = []
    stack = [tree]
    while stack:
        node = stack.pop()
        if node[0] in COMPOSITES:
            stack.extend(reversed(node[1]))
        else:
            out.append(node)
    return out


def n_nodes(tree: Tree) -> int:
    """The number of nodes of ``tree`` (composites and leaves): the solution size."""
    return sum(1 for _ in walk(tree))


def walk(tree: Tree, path: tuple[int, ...] = ()) -> Iterator[tuple[tuple[int, ...], Tree]]:
    """``(path, node)`` for every node in preorder; a path is the child indices from the root
    (iterative: any depth)."""
    stack = [(path, tree)]
    while stack:
        here, node = stack.pop()
        yield here, node
        if node[0] in COMPOSITES:
            stack.extend(((*here, i), child) for i, child in reversed(list(enumerate(node[1]))))


def depth(tree: Tree) -> int:
    """How deep ``tree`` is nested: 0 for a lone leaf, 1 for a composite of leaves, ..."""
    return max(len(path) for path, _ in walk(tree))


def get(tree: Tree, path: tuple[int, ...]) -> Tree:
    """The node of ``tree`` at ``path``."""
    for i in path:
        tree = tree[1][i]
    return tree


def replace(tree: Tree, path: tuple[int, ...], node: Tree | None) -> Tree:
    """``tree`` with the node at ``path`` replaced by ``node`` (removed when ``None``)."""
    if not path:
        if node is None:
            raise TreeError("cannot remove the root")
        return node
    kind, children = tree
    i = path[0]
    if len(path) == 1:
        new = children[:i] + (() if node is None else (node,)) + children[i + 1:]
    else:
        new = children[:i] + (replace(children[i], path[1:], node),) + children[i + 1:]
    return (kind, new)


def insert(tree: Tree, path: tuple[int, ...], index: int, node: Tree) -> Tree:
    """``tree`` with ``node`` inserted as child ``index`` of the composite at ``path``."""
    parent = get(tree, path)
    children = parent[1]
    return replace(tree, path, (parent[0], children[:index] + (node,) + children[index:]))


# -- random trees ------------------------------------------------------------------------------

def random_leaf(rng: np.random.Generator, kind: str | None = None) -> Tree:
    """A random action or condition (actions with probability 1/2 unless ``kind`` is given)."""
    kind = kind or ("A" if rng.random() < 0.5 else "C")
    table = LEAVES[kind]
    names = list(table)
    name = names[int(rng.integers(len(names)))]
    return (kind, (name, *(q[int(rng.integers(len(q)))] for q in table[name])))


def random_params(rng: np.random.Generator, leaf: Tree) -> Tree:
    """``leaf`` with one of its qualifiers re-drawn (another value), or unchanged if it has none."""
    kind, (name, *quals) = leaf
    spec = LEAVES[kind][name]
    if not spec:
        return leaf
    i = int(rng.integers(len(spec)))
    others = [v for v in spec[i] if v != quals[i]]
    quals[i] = others[int(rng.integers(len(others)))]
    return (kind, (name, *quals))


def random_tree(rng: np.random.Generator, max_depth: int = 3, max_children: int = 4) -> Tree:
    """A random tree of depth at most ``max_depth`` (a lone leaf has depth 0).

    The root is a composite with 1..``max_children`` children; each child is a composite
    (while depth allows) with probability 0.3, else a leaf. The last child of a Fallback root
    is an action, so a random tree usually does something.
    """
    def node(depth: int) -> Tree:
        if depth >= max_depth or (depth > 0 and rng.random() >= 0.3):
            return random_leaf(rng)
        kind = COMPOSITES[int(rng.integers(2))]
        k = int(rng.integers(1, max_children + 1))
        return (kind, tuple(node(depth + 1) for _ in range(k)))

    if max_depth <= 0:
        return random_leaf(rng, "A")
    tree = node(0)
    if tree[0] == "F":
        tree = (tree[0], (*tree[1][:-1], random_leaf(rng, "A")))
    return tree


#: ``domain.init_shape``: how random trees are drawn (:func:`random_tree_reference`, the
#: reference code's, or :func:`random_tree`, ours)
INIT_SHAPES = ("reference", "ours")


def random_tree_reference(rng: np.random.Generator, max_depth: int = 3) -> Tree:
    """A random tree drawn as the reference code draws them (REFERENCE.md 2): at each level a
    depth ``d`` uniform in ``0..max_depth`` (``max_depth`` at the root, ``d - 1`` below);
    ``d = 0`` gives a leaf (an action or a condition with probability 1/2 each, then a name,
    then its qualifiers, each uniform), else a Sequence or Fallback (1/2 each) of 2 or 3 (1/2
    each) children; then duplicate siblings are removed and a composite left with a single
    child is replaced by it (the reference's ``clean``). A tree may be a lone condition (the
    reference's too: its units always stand)."""
    def node(limit: int) -> Tree:
        d = int(rng.integers(limit + 1))
        if d == 0:
            return random_leaf(rng)
        kind = COMPOSITES[int(rng.integers(2))]
        return (kind, tuple(node(d - 1) for _ in range(int(rng.integers(2, 4)))))

    return clean(node(max(0, max_depth)))


def clean(tree: Tree) -> Tree:
    """``tree`` without duplicate siblings (the first of equal children is kept) and with every
    composite of a single child replaced by that child (bottom-up)."""
    if tree[0] not in COMPOSITES:
        return tree
    kids: list[Tree] = []
    for child in (clean(c) for c in tree[1]):
        if child not in kids:
            kids.append(child)
    return kids[0] if len(kids) == 1 else (tree[0], tuple(kids))
