"""The reference's vocabulary of behaviour-tree atomics: 501 actions and 127 conditions (628).

The authors' code (REFERENCE.md section 2) builds its atomics as products of qualifier sets,
Q = the 5 criteria and T = the 5 unit types and ``any``:

=================  =================================================  =====
kind               product                                            count
=================  =================================================  =====
attack             Q x T                                              30
heal               Q x T                                              30
move               {toward, away} x Q x {foe, friend} x T             120
stand              (none)                                             1
go_to              slot {A..E} x {0, 25, 50, 100} % of sight          20
set_target         slot {A..E} x Q x {foe, friend} x T                300
in_sight           {foe, friend} x T                                  12
in_reach           {foe, friend} x {me_from_them, them_from_me}
                   x steps {0..3} x T                                 96
is_type            the 5 types                                        5
is_dying           {self, foe, friend} x {25, 50, 75} %               9
is_set_target      slot {A..E}                                        5
=================  =================================================  =====

Ids are stable: the actions first (0..500), then the conditions (501..627). The action order
is the one that gives the ids the reference's analysis names (REFERENCE.md section 3): attack
0..29 (``attack weakest archer`` = 13), move 30..149, ``stand`` = 150, heal 151..180
(``heal random archer`` = 176), then go_to 181..200 and set_target 201..500 (the order of these
two, and of the conditions, is ours: the reference names no id there). Within a kind the
qualifiers vary in the order written, the last fastest.

Our tree grammar (:mod:`.trees`) writes the same atomics with its own words: ``ally`` /
``enemy`` for friend / foe, slots ``t0`` .. ``t4`` for A .. E, and ``in_reach <who> <type>``
for ``in_reach <who> them_from_me 0 <type>`` (within my own range). :func:`atomic_id` maps a
tree leaf onto this vocabulary; :data:`EXPRESSIBLE` is the set of ids our grammar can write:
all 628.
"""

from __future__ import annotations

import itertools

from . import trees as T

Q = ("closest", "farthest", "weakest", "strongest", "random")
TYPES = ("spearman", "archer", "cavalry", "healer", "grenadier", "any")
UNIT_TYPES = TYPES[:5]
SLOTS = ("A", "B", "C", "D", "E")
DISTANCES = ("0", "25", "50", "100")
SIDES = ("foe", "friend")
SOURCES = ("me_from_them", "them_from_me")
STEPS = ("0", "1", "2", "3")
DYING_WHO = ("self", "foe", "friend")
DYING = ("25", "50", "75")

#: (kind, name, qualifier sets) in id order
SPEC: tuple[tuple[str, str, tuple[tuple[str, ...], ...]], ...] = (
    ("action", "attack", (Q, TYPES)),
    ("action", "move", (("toward", "away"), Q, SIDES, TYPES)),
    ("action", "stand", ()),
    ("action", "heal", (Q, TYPES)),
    ("action", "go_to", (SLOTS, DISTANCES)),
    ("action", "set_target", (SLOTS, Q, SIDES, TYPES)),
    ("condition", "in_sight", (SIDES, TYPES)),
    ("condition", "in_reach", (SIDES, SOURCES, STEPS, TYPES)),
    ("condition", "is_type", (UNIT_TYPES,)),
    ("condition", "is_dying", (DYING_WHO, DYING)),
    ("condition", "is_set_target", (SLOTS,)),
)

#: every atomic, in id order: (kind, name, qualifiers)
ATOMICS: tuple[tuple[str, str, tuple[str, ...]], ...] = tuple(
    (kind, name, quals) for kind, name, sets in SPEC for quals in itertools.product(*sets))
IDS = {(name, quals): i for i, (_, name, quals) in enumerate(ATOMICS)}
N_ACTIONS = sum(1 for a in ATOMICS if a[0] == "action")
N_CONDITIONS = len(ATOMICS) - N_ACTIONS
STAND = IDS[("stand", ())]
assert (len(ATOMICS), N_ACTIONS, STAND) == (628, 501, 150)
assert IDS[("attack", ("weakest", "archer"))] == 13
assert IDS[("heal", ("random", "archer"))] == 176


def text(i: int) -> str:
    """Atomic ``i`` in words, e.g. ``attack weakest archer``."""
    _, name, quals = ATOMICS[i]
    return " ".join((name, *quals))


def counts_by_name() -> dict[str, int]:
    """How many atomics each name has (attack 30, ..., is_set_target 5)."""
    out: dict[str, int] = {}
    for _, name, _ in ATOMICS:
        out[name] = out.get(name, 0) + 1
    return out


_WHO = {"ally": "friend", "enemy": "foe"}


def _slot(name: str) -> str:
    return SLOTS[T.TARGETS.index(name)]


def atomic_id(leaf: T.Tree) -> int:
    """The id in :data:`ATOMICS` of a tree leaf ``("A"|"C", (name, *qualifiers))``."""
    _, (name, *q) = leaf
    if name == "move":
        key = (q[0], q[1], _WHO[q[2]], q[3])
    elif name == "go_to":
        key = (_slot(q[0]), q[1])
    elif name == "set_target":
        key = (_slot(q[0]), q[1], _WHO[q[2]], q[3])
    elif name == "in_sight":
        key = (_WHO[q[0]], q[1])
    elif name == "in_reach":
        key = (_WHO[q[0]], q[1], q[2], q[3])
    elif name == "is_dying":
        key = (_WHO.get(q[0], q[0]), q[1])
    elif name == "is_set_target":
        key = (_slot(q[0]),)
    else:  # stand, attack, heal, is_type
        key = tuple(q)
    return IDS[(name, key)]


def _expressible() -> frozenset[int]:
    out = set()
    for kind, table in T.LEAVES.items():
        for name, sets in table.items():
            for quals in itertools.product(*sets):
                out.add(atomic_id((kind, (name, *quals))))
    return frozenset(out)


#: the ids our tree grammar can write
EXPRESSIBLE = _expressible()
