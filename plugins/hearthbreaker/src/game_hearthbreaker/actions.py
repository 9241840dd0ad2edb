"""The basic actions every effect is made of, and the interpreter that runs effects.

Basic actions: draw, damage (:func:`hit`, :func:`hit_hero`), heal, summon, freeze, destroy,
silence, deaths (:func:`resolve_deaths`, with deathrattles), "whenever" triggers
(:func:`fire`), secrets (:func:`reveal`) and auras (:func:`refresh_auras`).

The interpreter (:func:`run`) runs a tuple of effects ``(op, selector, a, b, c)``: for each,
the handler of its op in :data:`HANDLERS`. The handlers are the module :mod:`.effects`, which
fills the table when it is imported (the package imports it): they are built of the actions
here, and the actions run effects (a blow sets off a secret, a death a deathrattle), so the
table is filled from there rather than imported here. An op without a handler raises
:class:`~.vocabulary.UnknownWord`; it never passes silently.
"""

from __future__ import annotations

from collections.abc import Callable

from .cards import Card
from .state import BOARD_LIMIT, HAND_LIMIT, START_HEALTH, Game, Minion, Player
from .targeting import matches
from .vocabulary import (
    AURA_ADJACENT,
    AURA_ATK_IS_HP,
    AURA_FRIENDS,
    AURA_IF_WEAPON,
    AURA_OTHER_FRIENDS,
    AURA_PER_OTHER,
    CHARGE,
    EV_DAMAGED,
    EV_DIES,
    EV_HEALED,
    EV_REVEALED,
    EV_SUMMON,
    FATAL,
    FRIEND_DIES,
    HEAL_HURTS,
    HERO_DAMAGED,
    IS_MINION,
    ITSELF,
    OVERLOADS,
    OWN,
    WINDFURY,
    Op,
    UnknownWord,
    spelled,
)

#: a handler: ``(game, player, selector, a, b, c, source minion, chosen target) -> None``
Handler = Callable[..., None]

#: op -> its handler, filled by :mod:`.effects` (a test checks that every op has one)
HANDLERS: dict[Op, Handler] = {}


def run(g: Game, p: Player, effects: tuple, src: Minion | None, chosen) -> None:
    """Apply ``effects`` for ``p`` (``src``: the minion whose text it is; ``chosen``: target)."""
    for op, sel, a, b, c in effects:
        try:
            handler = HANDLERS[op]
        except KeyError:
            raise UnknownWord(f"op {spelled(Op, op)} has no handler in effects.HANDLERS "
                              f"(effect {(op, sel, a, b, c)!r})") from None
        handler(g, p, sel, a, b, c, src, chosen)


def draw(p: Player, n: int = 1) -> None:
    """``p`` draws ``n`` cards (fatigue from an empty deck, burnt into a full hand)."""
    for _ in range(n):
        if p.deck:
            card = p.deck.pop()
            if len(p.hand) < HAND_LIMIT:
                p.hand.append(card)
        else:
            p.fatigue += 1
            hit_hero(p, p.fatigue)


def hit_hero(p: Player, n: int) -> None:
    """``n`` damage to ``p``'s hero, armour first (none while it is immune; a fatal blow
    sets off an Ice Block secret first)."""
    if n <= 0:
        return
    if p.immune and p.immune == p.game.turn + 1:
        return
    if p.secrets and n >= p.hp + p.armor:
        reveal(p.game, p, (FATAL,), p)
        if p.immune == p.game.turn + 1:
            return
    if p.armor:
        absorbed = min(p.armor, n)
        p.armor -= absorbed
        n -= absorbed
    p.hp -= n
    if p.hp <= 0:
        p.game.over = True
    if p.secrets and n > 0:
        p.game.count = n
        reveal(p.game, p, (HERO_DAMAGED,), p)


def hit(target, n: int) -> int:
    """``n`` damage to a minion or a hero; the damage dealt (0 when a shield took it)."""
    if n <= 0:
        return 0
    if target.__class__ is Player:
        hit_hero(target, n)
        return n
    if target.immune and target.immune == target.owner.game.turn + 1:
        return 0
    if target.shield:
        target.shield = False
        return 0
    if target.owner.shout and target.owner.shout == target.owner.game.turn + 1 \
            and n >= target.hp:
        n = target.hp - 1  # Commanding Shout
        if n <= 0:
            return 0
    target.hp -= n
    if target.hp <= 0:
        target.dead = True
    elif target.enrage and not target.enraged:
        target.enraged = True
        atk, flags = target.enrage
        target.atk += atk
        target.flags |= flags
        if flags & WINDFURY and target.attacks and not target.sick:
            target.attacks += 1
    g = target.owner.game
    if g.hooks:
        fire(g, EV_DAMAGED, target.owner, target)
    return n


def heal(target, n: int) -> None:
    """Restore ``n`` health to a minion or a hero, up to its maximum."""
    before = target.hp
    if target.__class__ is Player:
        target.hp = min(START_HEALTH, target.hp + n)
        if target.hp > before and target.game.hooks:
            fire(target.game, EV_HEALED, target, target)
        return
    target.hp = min(target.max_hp, target.hp + n)
    if target.hp > before and target.owner.game.hooks:
        fire(target.owner.game, EV_HEALED, target.owner, target)
    if target.enraged and target.hp >= target.max_hp:
        target.enraged = False
        atk, flags = target.enrage
        target.atk -= atk
        target.flags &= ~flags | target.card.flags


def summon(p: Player, card: Card, atk: int | None = None, hp: int | None = None,
           flags: int | None = None) -> Minion | None:
    """Put a minion on ``p``'s board (None when the board is full)."""
    if len(p.board) >= BOARD_LIMIT:
        return None
    m = Minion(card, p, atk, hp, flags)
    if not m.sick:
        m.attacks = 2 if m.flags & WINDFURY else 1
    p.board.append(m)
    g = p.game
    if card.aura or card.cost_aura or card.whenever:
        _note(g, card)
    if g.hooks:
        fire(g, EV_SUMMON, p, m)
    return m


def heal_hurts(p: Player) -> bool:
    """Whether ``p``'s healing deals damage instead (Auchenai Soulpriest)."""
    for m in p.board:
        if m.flags & HEAL_HURTS:
            return True
    return False


def _note(g: Game, card: Card) -> None:
    """Start the scans the card's text needs (triggers, auras, cost auras)."""
    if card.aura:
        g.auras = True
    if card.cost_aura:
        g.costs = True
    if card.whenever:
        g.hooks = True


def _event_cond(t, cond) -> bool:
    kind = cond[0]
    if kind == IS_MINION:
        return t.__class__ is Minion
    if kind == OVERLOADS:
        return t.overload > 0
    return matches(t, cond, None)


def fire(g: Game, ev: int, side: Player, subject) -> None:
    """Run the "whenever" triggers of both boards that listen to event ``ev`` of ``side``
    (a player) about ``subject`` (a minion, a character or a card; CHOSEN in the effects)."""
    for q in (g.current, g.current.opp):
        for m in q.board[:]:
            if not m.whenever:
                continue
            for e, whose, cond, eff in m.whenever:
                if e != ev or (whose == OWN and q is not side):
                    continue
                if whose == ITSELF:
                    if subject is not m:
                        continue
                elif m.dead or (ev == EV_SUMMON and subject is m):
                    continue
                if cond is not None and not _event_cond(subject, cond):
                    continue
                run(g, q, eff, m, subject)
        if q.weapon_whenever and q.weapon_dur > 0:
            for e, whose, cond, eff in q.weapon_whenever:
                if e == ev and (whose != OWN or q is side) and (
                        cond is None or _event_cond(subject, cond)):
                    run(g, q, eff, None, subject)


def reveal(g: Game, owner: Player, triggers: tuple, subject) -> None:
    """Set off ``owner``'s secrets whose trigger is one of ``triggers`` (only on the
    opponent's turn): each is removed, then its effects run with ``subject`` as CHOSEN."""
    if g.current is owner:
        return
    for s in owner.secrets[:]:
        if s.secret[0] in triggers and s in owner.secrets:
            owner.secrets.remove(s)
            run(g, owner, s.secret[1], None, subject)
            if g.hooks:
                fire(g, EV_REVEALED, owner, s)


def refresh_auras(g: Game) -> None:
    """Give every minion what the auras on the board give it now, no more (the difference
    from what it had is added or taken away; lost aura health lowers health to the new
    maximum, never below 1). A Charge aura wakes a minion; losing it later does not put the
    minion back to sleep."""
    a, b = g.players
    sources = [m for m in (*a.board, *b.board) if m.aura and not m.dead]
    if not sources:
        g.auras = False  # until the next minion with an aura arrives (see _note)
    for q in (a, b):
        board = q.board
        for i, m in enumerate(board):
            atk = hp = flags = 0
            for s in sources:
                scope, race, da, dh, df = s.aura
                if scope == AURA_ATK_IS_HP:
                    if s is m:
                        atk += m.hp - (m.atk - m.aura_atk)
                    continue
                if scope == AURA_IF_WEAPON:
                    if s is m and q.weapon_dur:
                        flags |= df
                    continue
                if scope == AURA_PER_OTHER:
                    if s is m:
                        atk += da * sum(1 for o in (*a.board, *b.board)
                                        if o is not m and o.card.race == race)
                    continue
                if race and m.card.race != race:
                    continue
                if scope == AURA_ADJACENT:
                    ok = s.owner is q and abs(board.index(s) - i) == 1
                elif scope == AURA_OTHER_FRIENDS:
                    ok = s.owner is q and s is not m
                elif scope == AURA_FRIENDS:
                    ok = s.owner is q
                else:  # AURA_OTHERS
                    ok = s is not m
                if ok:
                    atk += da
                    hp += dh
                    flags |= df
            if atk != m.aura_atk:
                m.atk += atk - m.aura_atk
                m.aura_atk = atk
            if hp != m.aura_hp:
                d = hp - m.aura_hp
                m.max_hp += d
                m.hp = m.hp + d if d > 0 else min(m.hp, m.max_hp)
                m.aura_hp = hp
            if flags & CHARGE and m.sick:
                m.sick = False
                m.attacks = 2 if m.flags & WINDFURY else 1


def freeze(target) -> None:
    """Freeze a minion or a hero: it loses its next attack.

    ``frozen`` holds the turn it was frozen in, plus one (0: not frozen): a character frozen
    before its owner's turn thaws at the end of that turn, one frozen during it (attacking a
    Water Elemental) misses its owner's next turn too.
    """
    g = target.owner.game if target.__class__ is Minion else target.game
    target.frozen = g.turn + 1


def destroy(m: Minion) -> None:
    """Mark a minion for death (removed when deaths are resolved)."""
    m.dead = True


def silence(m: Minion) -> None:
    """Remove a minion's text, keywords and buffs to its maximum health."""
    card = m.card
    m.atk = card.atk  # buffs and debuffs alike are gone
    m.temp_atk = 0
    m.max_hp = min(m.max_hp, card.health)
    m.hp = min(m.hp, m.max_hp)
    m.flags = 0
    m.shield = False
    m.frozen = 0
    m.spell_damage = 0
    m.deathrattle = m.start_turn = m.end_turn = ()
    m.enrage = None
    m.enraged = False
    m.whenever = ()
    m.aura = m.cost_aura = None
    m.aura_atk = m.aura_hp = 0  # the reset above took them off; refresh_auras puts back


def resolve_deaths(g: Game) -> None:
    """Remove dead minions, in board order (current player's first), running deathrattles.

    Every way a minion dies sets its ``dead`` flag (damage to 0 health included), so this
    reads the flag only.
    """
    while True:
        dead: list[Minion] = []
        for p in (g.current, g.current.opp):
            board = p.board
            for m in board:
                if m.dead:
                    break
            else:
                continue
            keep = []
            for m in board:
                if m.dead:
                    dead.append(m)
                else:
                    keep.append(m)
            p.board = keep
        if not dead:
            if g.auras:
                refresh_auras(g)
            return
        for m in dead:
            if m.deathrattle:
                run(g, m.owner, m.deathrattle, None, None)
            if g.hooks:
                fire(g, EV_DIES, m.owner, m)
            if m.owner.secrets:
                reveal(g, m.owner, (FRIEND_DIES,), m)
