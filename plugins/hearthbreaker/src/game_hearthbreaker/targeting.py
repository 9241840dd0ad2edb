"""Who an effect touches: one rule per selector (:class:`~.vocabulary.Sel`) in
:data:`SELECTORS`, the characters a player may choose as a card's target (:func:`targets`),
and the conditions on them (:func:`matches`).

Lists come in board order, the player's own minions first, then the opponent's, then the
heroes: the order effects resolve in.
"""

from __future__ import annotations

from collections.abc import Callable

from .state import START_HEALTH, Game, Minion, Player
from .vocabulary import (
    ANY_CHAR,
    ANY_MINION,
    ATK_GE,
    ATK_LE,
    DAMAGED,
    ELUSIVE,
    ENEMY_CHAR,
    ENEMY_MINION,
    FRIENDLY_MINION,
    HERO,
    RACE,
    STEALTH,
    TAUNT,
    TAUNTED,
    UNDAMAGED,
    Sel,
    UnknownWord,
    spelled,
)


def matches(t, cond, me: Player | None) -> bool:
    """Whether character ``t`` meets ``cond`` (``(Cond, value)``, None: always); a hero never
    meets one."""
    if cond is None:
        return True
    kind, value = cond
    if t.__class__ is Player:
        return False
    if kind == ATK_LE:
        return t.atk <= value
    if kind == ATK_GE:
        return t.atk >= value
    if kind == DAMAGED:
        return t.hp < t.max_hp
    if kind == UNDAMAGED:
        return t.hp >= t.max_hp
    if kind == RACE:
        return t.card.race == value
    if kind == TAUNTED:
        return bool(t.flags & TAUNT)
    return True


def targets(p: Player, kind: int, cond, spell: bool = False) -> list:
    """The characters ``p`` may choose for a target ``kind`` (no enemy in Stealth; no Elusive
    minion for a spell or hero power)."""
    o = p.opp
    hidden = STEALTH | ELUSIVE if spell else STEALTH
    enemy = [m for m in o.board if not m.flags & hidden]
    if kind == ANY_CHAR:
        out = [*p.board, *enemy, p, o]
    elif kind == ANY_MINION:
        out = [*p.board, *enemy]
    elif kind == ENEMY_CHAR:
        out = [*enemy, o]
    elif kind == ENEMY_MINION:
        out = enemy
    elif kind == FRIENDLY_MINION:
        out = list(p.board)
    elif kind == HERO:
        out = [p, o]
    else:
        out = []
    if spell:
        out = [t for t in out if t.__class__ is Player or not t.flags & ELUSIVE]
    if cond is not None:
        out = [t for t in out if matches(t, cond, p)]
    return out


# -- selectors: (game, player, source minion, chosen target, count, condition) -> characters ---

Selector = Callable[[Game, Player, "Minion | None", object, int, object], list]

#: one rule per :class:`~.vocabulary.Sel` (a test checks that there is one for each, no more)
SELECTORS: dict[Sel, Selector] = {}


def selects(sel: Sel) -> Callable[[Selector], Selector]:
    """Register the decorated function as the rule of ``sel``."""

    def add(rule: Selector) -> Selector:
        assert sel not in SELECTORS, f"two rules for {sel!r}"
        SELECTORS[sel] = rule
        return rule

    return add


def select(g: Game, p: Player, sel: int, src: Minion | None, chosen, count: int = 1,
           cond=None) -> list:
    """The characters ``sel`` means for ``p`` (``src``: the minion whose text it is,
    ``chosen``: the chosen target or the event's subject; ``count`` and ``cond`` for the
    random selectors)."""
    try:
        rule = SELECTORS[sel]
    except KeyError:
        raise UnknownWord(f"selector {spelled(Sel, sel)} has no rule in targeting.SELECTORS"
                          ) from None
    return rule(g, p, src, chosen, count, cond)


@selects(Sel.CHOSEN)
def _chosen(g, p, src, chosen, count, cond):
    return [chosen] if chosen is not None else []


@selects(Sel.ENEMY_HERO)
def _enemy_hero(g, p, src, chosen, count, cond):
    return [p.opp]


@selects(Sel.OWN_HERO)
def _own_hero(g, p, src, chosen, count, cond):
    return [p]


@selects(Sel.SELF)
def _self(g, p, src, chosen, count, cond):
    return [src] if src is not None and not src.dead else []


@selects(Sel.ENEMY_MINIONS)
def _enemy_minions(g, p, src, chosen, count, cond):
    return list(p.opp.board)


@selects(Sel.ENEMIES)
def _enemies(g, p, src, chosen, count, cond):
    return [*p.opp.board, p.opp]


@selects(Sel.MINIONS)
def _minions(g, p, src, chosen, count, cond):
    return [*p.board, *p.opp.board]


@selects(Sel.CHARACTERS)
def _characters(g, p, src, chosen, count, cond):
    return [*p.board, *p.opp.board, p, p.opp]


@selects(Sel.OTHER_CHARACTERS)
def _other_characters(g, p, src, chosen, count, cond):
    return [t for t in (*p.board, *p.opp.board, p, p.opp) if t is not src]


@selects(Sel.FRIENDLY_MINIONS)
def _friendly_minions(g, p, src, chosen, count, cond):
    return list(p.board)


@selects(Sel.FRIENDLY_CHARACTERS)
def _friendly_characters(g, p, src, chosen, count, cond):
    return [*p.board, p]


@selects(Sel.OTHER_FRIENDLY_MINIONS)
def _other_friendly_minions(g, p, src, chosen, count, cond):
    return [m for m in p.board if m is not src]


def _next_to(centre) -> list:
    if centre is None or centre.__class__ is Player or centre not in centre.owner.board:
        return []
    board = centre.owner.board
    i = board.index(centre)
    return [board[j] for j in (i - 1, i + 1) if 0 <= j < len(board)]


@selects(Sel.ADJACENT)
def _adjacent(g, p, src, chosen, count, cond):
    return _next_to(src)


@selects(Sel.RANDOM_ENEMY_MINION)
def _random_enemy_minion(g, p, src, chosen, count, cond):
    pool = [m for m in p.opp.board if not m.dead and matches(m, cond, p)]
    if len(pool) <= count:
        return pool
    return g.rng.sample(pool, count)


@selects(Sel.RANDOM_ENEMY)
def _random_enemy(g, p, src, chosen, count, cond):
    pool = [*[m for m in p.opp.board if not m.dead], p.opp]
    return [g.rng.choice(pool)]


@selects(Sel.OTHER_MINIONS)
def _other_minions(g, p, src, chosen, count, cond):
    return [t for t in (*p.board, *p.opp.board) if t is not src]


@selects(Sel.BOTH)
def _both(g, p, src, chosen, count, cond):
    return [p, p.opp]


@selects(Sel.RANDOM_OTHER_FRIEND)
def _random_other_friend(g, p, src, chosen, count, cond):
    pool = [m for m in p.board if m is not src and not m.dead]
    return [g.rng.choice(pool)] if pool else []


@selects(Sel.CHOSEN_ADJACENT)
def _chosen_adjacent(g, p, src, chosen, count, cond):
    return _next_to(chosen)


@selects(Sel.OTHER_ENEMIES)
def _other_enemies(g, p, src, chosen, count, cond):
    return [t for t in (*p.opp.board, p.opp) if t is not chosen]


@selects(Sel.RANDOM_HURT_FRIEND)
def _random_hurt_friend(g, p, src, chosen, count, cond):
    pool = [t for t in (*p.board, p) if (t.hp < START_HEALTH if t is p else
                                        not t.dead and t.hp < t.max_hp)]
    return [g.rng.choice(pool)] if pool else []
