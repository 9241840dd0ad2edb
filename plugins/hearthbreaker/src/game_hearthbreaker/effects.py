"""What each op does: one handler per :class:`~.vocabulary.Op`, in the table
:data:`HANDLERS` that the interpreter (:func:`.actions.run`) reads.

A handler takes ``(g, p, sel, a, b, c, src, chosen)``: the game, the player whose effect it
is, the effect's selector and its three arguments (its docstring says what they mean), the
minion whose text it is (None for a spell, a weapon or a hero power) and the chosen target
(or the event's subject for a trigger or a secret). The characters ``sel`` means come from
:func:`.targeting.select`.

To teach the engine an op: add the member to :class:`~.vocabulary.Op` (the next number), a
phrase rule that emits it (:mod:`.parsing`), and its handler here under ``@handles(Op.X)``;
``tests/hearthbreaker/test_effects.py`` fails while an op has no handler.
"""

from __future__ import annotations

from collections.abc import Callable

from .actions import (
    HANDLERS,
    Handler,
    _note,
    draw,
    freeze,
    heal,
    heal_hurts,
    hit,
    run,
    silence,
    summon,
)
from .cards import Card, by_name, costlier, demons, shadow_power, token, totems
from .state import BOARD_LIMIT, HAND_LIMIT, MAX_MANA, START_HEALTH, Minion, Player
from .targeting import select
from .vocabulary import (
    ADJACENT,
    CHARGE,
    IF_BEAST,
    IF_FRIENDLY_DEMON,
    IF_LOW_HEALTH,
    MINION,
    SHIELD,
    STEALTH,
    SUMMON_CARD,
    WINDFURY,
    Op,
)


def handles(op: Op) -> Callable[[Handler], Handler]:
    """Register the decorated function as the handler of ``op``."""

    def add(handler: Handler) -> Handler:
        assert op not in HANDLERS, f"two handlers for {op!r}"
        HANDLERS[op] = handler
        return handler

    return add


# -- damage and healing ---------------------------------------------------------------------

@handles(Op.DAMAGE)
def damage(g, p, sel, a, b, c, src, chosen):
    """``a`` damage (plus Spell Damage when ``b``) to each of ``sel`` (``c``: how many of a
    random selector)."""
    n = a + (p.spell_power() if b else 0)
    for t in select(g, p, sel, src, chosen, c, None):
        if t.__class__ is Minion and t.dead:
            continue
        hit(t, n)


@handles(Op.HEAL)
def heal_(g, p, sel, a, b, c, src, chosen):
    """Restore ``a`` health to each of ``sel`` (damage instead under Auchenai Soulpriest)."""
    hurts = heal_hurts(p)
    for t in select(g, p, sel, src, chosen, 1, None):
        if hurts:
            hit(t, a)
        else:
            heal(t, a)


@handles(Op.FULL_HEAL)
def full_heal(g, p, sel, a, b, c, src, chosen):
    """Restore each of ``sel`` to full health."""
    for t in select(g, p, sel, src, chosen, 1, None):
        heal(t, 100)


@handles(Op.SPLIT)
def split(g, p, sel, a, b, c, src, chosen):
    """``a`` damage (plus Spell Damage when ``b``) one at a time, each to a random living
    one of ``sel``."""
    n = a + (p.spell_power() if b else 0)
    for _ in range(n):
        pool = [t for t in select(g, p, sel, src, chosen, 1, None)
                if t.__class__ is Player or (not t.dead and t.hp > 0)]
        if not pool:
            break
        hit(g.rng.choice(pool), 1)


@handles(Op.DAMAGE_RANGE)
def damage_range(g, p, sel, a, b, c, src, chosen):
    """A random ``a`` to ``c`` damage (plus Spell Damage when ``b``) to each of ``sel``."""
    bonus = p.spell_power() if b else 0
    for t in select(g, p, sel, src, chosen, 1, None):
        hit(t, g.rng.randint(a, c) + bonus)


@handles(Op.DAMAGE_HERO_ATK)
def damage_hero_attack(g, p, sel, a, b, c, src, chosen):
    """Damage equal to the hero's attack (plus Spell Damage) to each of ``sel``."""
    n = p.weapon_atk + p.hero_temp
    for t in select(g, p, sel, src, chosen, 1, None):
        hit(t, n + p.spell_power())


@handles(Op.DAMAGE_ARMOR)
def damage_armor(g, p, sel, a, b, c, src, chosen):
    """Damage equal to the hero's armour (plus Spell Damage) to each of ``sel``."""
    n = p.armor
    for t in select(g, p, sel, src, chosen, 1, None):
        hit(t, n + p.spell_power())


@handles(Op.BLADE_FLURRY)
def blade_flurry(g, p, sel, a, b, c, src, chosen):
    """Destroy the weapon; its attack (plus Spell Damage) to every enemy."""
    n = p.weapon_atk + p.spell_power()
    if p.weapon_dur:
        p.weapon_atk = p.weapon_dur = 0
        p.weapon_windfury = False
        for t in (*p.opp.board, p.opp):
            hit(t, n)


@handles(Op.DAMAGE_DRAWN_COST)
def damage_drawn_cost(g, p, sel, a, b, c, src, chosen):
    """Draw a card; its cost (plus Spell Damage) as damage to the chosen target."""
    if p.deck:
        card = p.deck.pop()
        if len(p.hand) < HAND_LIMIT:
            p.hand.append(card)
        if chosen is not None:
            hit(chosen, card.cost + p.spell_power())
    else:
        draw(p, 1)


@handles(Op.DAMAGE_COUNT)
def damage_count(g, p, sel, a, b, c, src, chosen):
    """As much damage as the last count (the damage just taken) to each of ``sel``."""
    for t in select(g, p, sel, src, chosen, 1, None):
        hit(t, g.count)


@handles(Op.BETRAY)
def betray(g, p, sel, a, b, c, src, chosen):
    """The chosen minion deals its attack to the minions next to it."""
    if chosen.__class__ is Minion and chosen in chosen.owner.board:
        board = chosen.owner.board
        i = board.index(chosen)
        for t in [board[j] for j in (i - 1, i + 1) if 0 <= j < len(board)]:
            hit(t, chosen.atk)


@handles(Op.SACRIFICE)
def sacrifice(g, p, sel, a, b, c, src, chosen):
    """Destroy the chosen friend; its attack (plus Spell Damage when ``b``) to each of the
    selector ``c``."""
    if chosen.__class__ is Minion and not chosen.dead:
        n = chosen.atk + (p.spell_power() if b else 0)
        chosen.dead = True
        for t in select(g, p, c, src, chosen, 1, None):
            if t.__class__ is Player or not t.dead:
                hit(t, n)


@handles(Op.INSTEAD)
def instead(g, p, sel, a, b, c, src, chosen):
    """The effects ``c``, unless condition ``b`` (:class:`~.vocabulary.InsteadIf`) holds:
    then ``a`` damage (plus Spell Damage) to the chosen target, or the effects ``a``."""
    if b == IF_BEAST:
        holds = any(m.card.race == "beast" for m in p.board)
    elif b == IF_LOW_HEALTH:
        holds = p.hp <= 12
    elif b == IF_FRIENDLY_DEMON:
        holds = chosen.__class__ is Minion and chosen.owner is p \
            and chosen.card.race == "demon"
    else:  # IF_FROZEN
        holds = chosen is not None and bool(chosen.frozen)
    if holds:
        if a.__class__ is tuple:  # other effects instead
            run(g, p, a, src, chosen)
        elif chosen is not None:
            hit(chosen, a + p.spell_power())
    else:
        run(g, p, c, src, chosen)


# -- cards: draw, discard, copy, add ----------------------------------------------------------

@handles(Op.DRAW)
def draw_(g, p, sel, a, b, c, src, chosen):
    """Draw ``a`` cards."""
    draw(p, a)


@handles(Op.DRAW_OPP)
def draw_opponent(g, p, sel, a, b, c, src, chosen):
    """The opponent draws ``a`` cards."""
    draw(p.opp, a)


@handles(Op.DRAW_IF_DEAD)
def draw_if_dead(g, p, sel, a, b, c, src, chosen):
    """Draw a card if the chosen minion died."""
    if chosen is not None and chosen.__class__ is Minion:
        if chosen.dead or chosen.hp <= 0:
            draw(p, 1)


@handles(Op.DRAW_IF_ALIVE)
def draw_if_alive(g, p, sel, a, b, c, src, chosen):
    """Draw a card if the chosen minion survived."""
    if chosen is not None and chosen.__class__ is Minion:
        if not (chosen.dead or chosen.hp <= 0):
            draw(p, 1)


@handles(Op.DRAW_RACE)
def draw_race(g, p, sel, a, b, c, src, chosen):
    """Draw ``a`` random cards of race ``c`` from the deck."""
    for _ in range(a):
        idx = [i for i, c2 in enumerate(p.deck) if c2.race == c]
        if not idx:
            break
        card = p.deck.pop(g.rng.choice(idx))
        if len(p.hand) < HAND_LIMIT:
            p.hand.append(card)


@handles(Op.DRAW_PER_DAMAGED)
def draw_per_damaged(g, p, sel, a, b, c, src, chosen):
    """Draw a card for each damaged friendly character."""
    n = sum(1 for m in p.board if m.hp < m.max_hp) + (p.hp < START_HEALTH)
    draw(p, n)


@handles(Op.DRAW_CHANCE)
def draw_chance(g, p, sel, a, b, c, src, chosen):
    """Draw a card with ``a`` % chance."""
    if g.rng.random() * 100 < a:
        draw(p, 1)


@handles(Op.DRAW_CHEAPER)
def draw_cheaper(g, p, sel, a, b, c, src, chosen):
    """Draw a card that costs ``a`` less."""
    if p.deck:
        card = p.deck.pop()
        if len(p.hand) < HAND_LIMIT:
            p.hand.append(costlier(card, -a))
    else:
        draw(p, 1)


@handles(Op.HAND_UP_TO)
def hand_up_to(g, p, sel, a, b, c, src, chosen):
    """Draw until the hand holds as many cards as the opponent's."""
    if len(p.opp.hand) > len(p.hand):
        draw(p, len(p.opp.hand) - len(p.hand))


@handles(Op.TRACK)
def track(g, p, sel, a, b, c, src, chosen):
    """Look at the top ``a`` cards, keep one (the dearest playable next turn, else the
    cheapest), discard the others."""
    seen = [p.deck.pop() for _ in range(min(a, len(p.deck)))]
    if seen:
        soon = [c2 for c2 in seen if c2.cost <= p.max_mana + 1]
        keep = max(soon, key=lambda c2: c2.cost) if soon else min(seen, key=lambda c2: c2.cost)
        if len(p.hand) < HAND_LIMIT:
            p.hand.append(keep)


@handles(Op.DISCARD)
def discard(g, p, sel, a, b, c, src, chosen):
    """Discard ``a`` random cards."""
    for _ in range(a):
        if p.hand:
            p.hand.pop(g.rng.randrange(len(p.hand)))


@handles(Op.DISCARD_HAND)
def discard_hand(g, p, sel, a, b, c, src, chosen):
    """Discard the hand."""
    p.hand.clear()


@handles(Op.COPY_HAND)
def copy_hand(g, p, sel, a, b, c, src, chosen):
    """Copy ``a`` random cards of the opponent's hand into the hand."""
    for _ in range(a):
        if p.opp.hand and len(p.hand) < HAND_LIMIT:
            p.hand.append(g.rng.choice(p.opp.hand))


@handles(Op.COPY_DECK)
def copy_deck(g, p, sel, a, b, c, src, chosen):
    """Copy ``a`` random cards of the opponent's deck into the hand."""
    for _ in range(a):
        if p.opp.deck and len(p.hand) < HAND_LIMIT:
            p.hand.append(g.rng.choice(p.opp.deck))


@handles(Op.ADD_CARD)
def add_card(g, p, sel, a, b, c, src, chosen):
    """Add ``a`` copies of the pool's card named ``c`` to the hand."""
    card = by_name(c)
    for _ in range(a):
        if len(p.hand) < HAND_LIMIT:
            p.hand.append(card)


@handles(Op.ADD_CARD_OPP)
def add_card_opponent(g, p, sel, a, b, c, src, chosen):
    """Add ``a`` copies of card ``c`` to the opponent's hand."""
    for _ in range(a):
        if len(p.opp.hand) < HAND_LIMIT:
            p.opp.hand.append(c)


@handles(Op.COPY_SPELL_OTHER)
def copy_spell_other(g, p, sel, a, b, c, src, chosen):
    """A copy of the chosen spell to the hand of the player who did not cast it."""
    other = p.opp if g.current is p else p
    if chosen.__class__ is Card and len(other.hand) < HAND_LIMIT:
        other.hand.append(chosen)


@handles(Op.RETURN_NEXT_TURN)
def return_next_turn(g, p, sel, a, b, c, src, chosen):
    """Card ``c`` back to the hand at the start of the next turn."""
    p.returning.append(c)


@handles(Op.COST_MOD)
def cost_mod(g, p, sel, a, b, c, src, chosen):
    """A cost change of ``a`` (``b``: (what, to zero, once)) this turn, or the opponent's next
    turn when ``c``."""
    what, zero, once = b
    (p.opp if c else p).cost_mods.append((what, a, zero, once, g.turn + c))
    g.costs = True


# -- minions: summon, transform, copy, return -------------------------------------------------

@handles(Op.SUMMON)
def summon_tokens(g, p, sel, a, b, c, src, chosen):
    """Summon ``a`` tokens of stats ``b`` (attack, health) and keywords ``c``."""
    card = token(b[0], b[1], c)
    for _ in range(a):
        summon(p, card)


@handles(Op.SUMMON_OPP)
def summon_for_opponent(g, p, sel, a, b, c, src, chosen):
    """Summon ``a`` tokens of stats ``b`` and keywords ``c`` for the opponent."""
    card = token(b[0], b[1], c)
    for _ in range(a):
        summon(p.opp, card)


@handles(Op.SUMMON_PER_ENEMY)
def summon_per_enemy(g, p, sel, a, b, c, src, chosen):
    """Summon a token of stats ``b`` and keywords ``c`` per enemy minion."""
    card = token(b[0], b[1], c)
    for _ in range(len(p.opp.board)):
        summon(p, card)


@handles(Op.SUMMON_FILL)
def summon_fill(g, p, sel, a, b, c, src, chosen):
    """Summon tokens of stats ``b`` and keywords ``c`` until the board is full."""
    card = token(b[0], b[1], c)
    while len(p.board) < BOARD_LIMIT:
        summon(p, card)


@handles(Op.SUMMON_CARD)
def summon_card(g, p, sel, a, b, c, src, chosen):
    """Summon ``a`` copies of card ``c``."""
    for _ in range(a):
        summon(p, c)


@handles(Op.SUMMON_ONE_OF)
def summon_one_of(g, p, sel, a, b, c, src, chosen):
    """Summon one of the cards ``c`` at random."""
    summon(p, g.rng.choice(c))


@handles(Op.TOTEM)
def totem(g, p, sel, a, b, c, src, chosen):
    """Summon a random basic totem not already on the board."""
    have = {m.card.id for m in p.board}
    options = [t for t in totems() if t.id not in have]
    if options:
        summon(p, g.rng.choice(options))


@handles(Op.COPY_DECK_MINION)
def copy_deck_minion(g, p, sel, a, b, c, src, chosen):
    """Summon a copy of a random minion of the opponent's deck."""
    pool = [c2 for c2 in p.opp.deck if c2.kind == MINION]
    if pool:
        summon(p, g.rng.choice(pool))


@handles(Op.SUMMON_DEMON_IF_DEAD)
def summon_demon_if_dead(g, p, sel, a, b, c, src, chosen):
    """Summon a random demon if the chosen minion died."""
    if chosen.__class__ is Minion and (chosen.dead or chosen.hp <= 0):
        summon(p, g.rng.choice(demons()))


@handles(Op.NEW_TARGET)
def new_target(g, p, sel, a, b, c, src, chosen):
    """Summon an ``a``/``b`` token with keywords ``c``, the new target of the attack or spell."""
    m = summon(p, token(a, b, c))
    if m is not None:
        g.redirect = m


@handles(Op.COPY_MINION)
def copy_minion(g, p, sel, a, b, c, src, chosen):
    """Summon a fresh copy of the chosen minion."""
    if chosen.__class__ is Minion:
        summon(p, chosen.card)


@handles(Op.RESURRECT)
def resurrect(g, p, sel, a, b, c, src, chosen):
    """Return the chosen (dead) minion to life for its owner with ``a`` health."""
    if chosen.__class__ is Minion:
        m = summon(chosen.owner, chosen.card)
        if m is not None:
            m.hp = a


@handles(Op.TRANSFORM)
def transform(g, p, sel, a, b, c, src, chosen):
    """Turn each minion of ``sel`` into an ``a``/``b`` token with keywords ``c``."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion:
            board = t.owner.board
            new = Minion(token(a, b, c), t.owner)
            board[board.index(t)] = new


@handles(Op.TRANSFORM_RANDOM)
def transform_random(g, p, sel, a, b, c, src, chosen):
    """Turn another random minion into a token of one of the stats ``c``, at random."""
    others = [t for t in (*p.board, *p.opp.board) if t is not src and not t.dead]
    if others:
        t = g.rng.choice(others)
        atk, hp = g.rng.choice(c)
        board = t.owner.board
        board[board.index(t)] = Minion(token(atk, hp), t.owner)


@handles(Op.BECOME_COPY)
def become_copy(g, p, sel, a, b, c, src, chosen):
    """The source minion becomes a fresh copy of the chosen minion."""
    if src is not None and chosen.__class__ is Minion and src in src.owner.board:
        board = src.owner.board
        new = Minion(chosen.card, src.owner)
        new.sick, new.attacks = src.sick, src.attacks
        board[board.index(src)] = new
        _note(g, chosen.card)


@handles(Op.SWAP_HAND)
def swap_hand(g, p, sel, a, b, c, src, chosen):
    """The source minion to the hand; a random minion of the hand takes its place."""
    if src is not None and src in p.board:
        idx = [i for i, c2 in enumerate(p.hand) if c2.kind == MINION]
        if idx:
            card = p.hand.pop(g.rng.choice(idx))
            p.hand.append(src.card)
            new = Minion(card, p)
            p.board[p.board.index(src)] = new
            _note(g, card)


@handles(Op.BOUNCE)
def bounce(g, p, sel, a, b, c, src, chosen):
    """Return each minion of ``sel`` to its owner's hand."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion and t in t.owner.board:
            t.owner.board.remove(t)
            if len(t.owner.hand) < HAND_LIMIT:
                t.owner.hand.append(t.card)


@handles(Op.BOUNCE_COST)
def bounce_cost(g, p, sel, a, b, c, src, chosen):
    """Return the chosen minion to its owner's hand, costing ``a`` more."""
    if chosen.__class__ is Minion and chosen in chosen.owner.board:
        owner = chosen.owner
        owner.board.remove(chosen)
        if len(owner.hand) < HAND_LIMIT:
            owner.hand.append(costlier(chosen.card, a))


@handles(Op.STEAL)
def steal(g, p, sel, a, b, c, src, chosen):
    """Take control of each enemy minion of ``sel`` (``b``: a condition for a random one)."""
    for t in select(g, p, sel, src, chosen, 1, b or None):
        if t.__class__ is Minion and t.owner is p.opp and not t.dead \
                and len(p.board) < BOARD_LIMIT:
            p.opp.board.remove(t)
            t.owner = p
            t.sick = not t.flags & CHARGE
            t.attacks = (2 if t.flags & WINDFURY else 1) if not t.sick else 0
            p.board.append(t)


@handles(Op.BORROW)
def borrow(g, p, sel, a, b, c, src, chosen):
    """Control the chosen enemy minion until the end of the turn, ready to attack."""
    if chosen.__class__ is Minion and chosen.owner is p.opp and not chosen.dead \
            and len(p.board) < BOARD_LIMIT:
        p.opp.board.remove(chosen)
        chosen.owner = p
        chosen.sick = False
        chosen.attacks = 2 if chosen.flags & WINDFURY else 1
        chosen.borrowed = True
        p.board.append(chosen)


# -- minions: destroy ---------------------------------------------------------------------------

@handles(Op.DESTROY)
def destroy(g, p, sel, a, b, c, src, chosen):
    """Destroy each minion of ``sel`` (``b``: a condition, ``c``: how many of a random one)."""
    for t in select(g, p, sel, src, chosen, c, b or None):
        if t.__class__ is Minion:
            t.dead = True


@handles(Op.DESTROY_RACE)
def destroy_race(g, p, sel, a, b, c, src, chosen):
    """Destroy each minion of ``sel`` (a chosen one of a race)."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion:
            t.dead = True


@handles(Op.DESTROY_ALL_BUT_ONE)
def destroy_all_but_one(g, p, sel, a, b, c, src, chosen):
    """Destroy all minions but one at random."""
    everyone = [*p.board, *p.opp.board]
    if len(everyone) > 1:
        keep = g.rng.choice(everyone)
        for m in everyone:
            if m is not keep:
                m.dead = True


@handles(Op.DEVOUR_ADJACENT)
def devour_adjacent(g, p, sel, a, b, c, src, chosen):
    """Destroy the minions next to the source, which gains their attack and health."""
    if src is not None:
        for t in select(g, p, ADJACENT, src, chosen, 1, None):
            if not t.dead:
                src.atk += t.atk
                src.hp += t.hp
                src.max_hp += t.hp
                t.dead = True


@handles(Op.DOOM)
def doom(g, p, sel, a, b, c, src, chosen):
    """Destroy each minion of ``sel`` at the start of ``p``'s next turn."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion:
            t.doomed = g.turn + 2


@handles(Op.DIES_AT_END)
def dies_at_end(g, p, sel, a, b, c, src, chosen):
    """Each minion of ``sel`` dies at the end of the turn."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion:
            t.dies_at_end = True


# -- minions: stats and keywords ----------------------------------------------------------------

@handles(Op.BUFF)
def buff(g, p, sel, a, b, c, src, chosen):
    """+``a`` attack, +``b`` health and keywords ``c`` to each minion of ``sel``."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion:
            t.atk += a
            t.hp += b
            t.max_hp += b
            if c & SHIELD:
                t.shield = True
            if c & WINDFURY and not t.flags & WINDFURY and t.attacks and not t.sick:
                t.attacks += 1
            if c & CHARGE and t.sick:
                t.sick = False
                t.attacks = 2 if (t.flags | c) & WINDFURY else 1
            t.flags |= c & ~SHIELD


@handles(Op.TEMP_ATK)
def temporary_attack(g, p, sel, a, b, c, src, chosen):
    """+``a`` attack this turn to each minion of ``sel``."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion:
            t.atk += a
            t.temp_atk += a


@handles(Op.RACE_BUFF)
def race_buff(g, p, sel, a, b, c, src, chosen):
    """+``a``/+``b`` to the other minions of race ``c``: all of them (``sel`` 0) or ``p``'s
    (``sel`` 1)."""
    group = p.board if sel else (*p.board, *p.opp.board)
    for t in group:
        if t is not src and t.card.race == c:
            t.atk += a
            t.hp += b
            t.max_hp += b


def _grow(src: Minion | None, atk: int, hp: int) -> None:
    if src is not None:
        src.atk += atk
        src.hp += hp
        src.max_hp += hp


@handles(Op.PER_FRIEND)
def per_friend(g, p, sel, a, b, c, src, chosen):
    """The source gains +``a``/+``b`` per other friendly minion."""
    if src is not None:
        k = len(p.board) - 1
        _grow(src, a * k, b * k)


@handles(Op.PER_CARD)
def per_card(g, p, sel, a, b, c, src, chosen):
    """The source gains +``a``/+``b`` per card in the hand."""
    if src is not None:
        k = len(p.hand)
        _grow(src, a * k, b * k)


@handles(Op.PER_PLAYED)
def per_played(g, p, sel, a, b, c, src, chosen):
    """The source gains +``a``/+``b`` per card played earlier this turn."""
    if src is not None:
        k = p.played - 1
        _grow(src, a * k, b * k)


@handles(Op.PER_SHIELD)
def per_shield(g, p, sel, a, b, c, src, chosen):
    """The source gains +``a``/+``b`` per Divine Shield just lost (the last count)."""
    if src is not None:
        _grow(src, a * g.count, b * g.count)


@handles(Op.GAIN_WEAPON_ATK)
def gain_weapon_attack(g, p, sel, a, b, c, src, chosen):
    """The source gains the weapon's attack."""
    if src is not None:
        src.atk += p.weapon_atk


@handles(Op.SET_ATK)
def set_attack(g, p, sel, a, b, c, src, chosen):
    """Set the attack of each minion of ``sel`` to ``a``."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion:
            t.atk = a


@handles(Op.SET_HP)
def set_health(g, p, sel, a, b, c, src, chosen):
    """Set the health of each minion of ``sel`` to ``a``."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion:
            t.hp = t.max_hp = a


@handles(Op.DOUBLE_ATK)
def double_attack(g, p, sel, a, b, c, src, chosen):
    """Double the attack of each minion of ``sel``."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion:
            t.atk *= 2


@handles(Op.DOUBLE_HP)
def double_health(g, p, sel, a, b, c, src, chosen):
    """Double the health of each minion of ``sel``."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion:
            t.max_hp += t.hp
            t.hp *= 2


@handles(Op.ATK_TO_HP)
def attack_to_health(g, p, sel, a, b, c, src, chosen):
    """Set the attack of each minion of ``sel`` to its health."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion:
            t.atk = t.hp


@handles(Op.SWAP)
def swap(g, p, sel, a, b, c, src, chosen):
    """Swap the attack and health of each minion of ``sel``."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion:
            t.atk, t.hp = t.hp, t.atk
            t.max_hp = t.hp
            if t.hp <= 0:
                t.dead = True


@handles(Op.FREEZE)
def freeze_(g, p, sel, a, b, c, src, chosen):
    """Freeze each of ``sel``."""
    for t in select(g, p, sel, src, chosen, 1, None):
        freeze(t)


@handles(Op.SILENCE)
def silence_(g, p, sel, a, b, c, src, chosen):
    """Silence each minion of ``sel``."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion:
            silence(t)


@handles(Op.IMMUNE)
def immune(g, p, sel, a, b, c, src, chosen):
    """Each of ``sel`` is immune this turn."""
    for t in select(g, p, sel, src, chosen, 1, None):
        t.immune = g.turn + 1


@handles(Op.LOSE_STEALTH)
def lose_stealth(g, p, sel, a, b, c, src, chosen):
    """All minions lose Stealth."""
    for m in (*p.board, *p.opp.board):
        m.flags &= ~STEALTH


@handles(Op.LOSE_SHIELDS)
def lose_shields(g, p, sel, a, b, c, src, chosen):
    """All minions lose Divine Shield; counts them (:data:`Op.PER_SHIELD` reads the count)."""
    g.count = 0
    for t in (*p.board, *p.opp.board):
        if t.shield:
            t.shield = False
            g.count += 1


@handles(Op.SPELL_DAMAGE_BUFF)
def spell_damage_buff(g, p, sel, a, b, c, src, chosen):
    """+``a`` Spell Damage to each minion of ``sel``."""
    for t in select(g, p, sel, src, chosen, 1, None):
        t.spell_damage += a


@handles(Op.CONCEAL)
def conceal(g, p, sel, a, b, c, src, chosen):
    """Stealth for each minion of ``sel`` until the start of ``p``'s next turn."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if not t.flags & STEALTH:
            t.flags |= STEALTH
            t.concealed = g.turn + 2


@handles(Op.SHOUT)
def shout(g, p, sel, a, b, c, src, chosen):
    """``p``'s minions cannot drop below 1 health this turn."""
    p.shout = g.turn + 1


@handles(Op.GIVE_DEATHRATTLE)
def give_deathrattle(g, p, sel, a, b, c, src, chosen):
    """The deathrattle effects ``c`` to each minion of ``sel``."""
    for t in select(g, p, sel, src, chosen, 1, None):
        t.deathrattle = t.deathrattle + c


@handles(Op.GIVE_REBIRTH)
def give_rebirth(g, p, sel, a, b, c, src, chosen):
    """The chosen minion comes back (a fresh copy) when it dies."""
    if chosen.__class__ is Minion:
        chosen.deathrattle = chosen.deathrattle + ((SUMMON_CARD, 0, 1, 0, chosen.card),)


@handles(Op.GIVE_WHENEVER)
def give_whenever(g, p, sel, a, b, c, src, chosen):
    """The "whenever" triggers ``c`` to each minion of ``sel``."""
    for t in select(g, p, sel, src, chosen, 1, None):
        if t.__class__ is Minion:
            t.whenever = t.whenever + c
            g.hooks = True


# -- heroes, mana, weapons ---------------------------------------------------------------------

@handles(Op.HERO_ATK)
def hero_attack(g, p, sel, a, b, c, src, chosen):
    """+``a`` attack to the hero this turn."""
    p.hero_temp += a


@handles(Op.ARMOR)
def armor(g, p, sel, a, b, c, src, chosen):
    """``a`` armour."""
    p.armor += a


@handles(Op.SET_HERO_HP)
def set_hero_health(g, p, sel, a, b, c, src, chosen):
    """Set the chosen hero's health to ``a``."""
    if chosen.__class__ is Player:
        chosen.hp = a


@handles(Op.SHADOWFORM)
def shadowform(g, p, sel, a, b, c, src, chosen):
    """A fresh hero power: deal ``a``, or ``b`` when already in Shadowform."""
    p.power = shadow_power(b if p.power.id.startswith("power_shadow") else a)
    p.power_used = False


@handles(Op.CRYSTAL)
def crystal(g, p, sel, a, b, c, src, chosen):
    """``a`` mana crystals, full when ``c`` (Nourish), else empty (Wild Growth)."""
    k = min(a, MAX_MANA - p.max_mana)
    p.max_mana += k
    if c:
        p.mana = min(MAX_MANA, p.mana + k)


@handles(Op.TEMP_MANA)
def temporary_mana(g, p, sel, a, b, c, src, chosen):
    """``a`` mana this turn only."""
    p.mana = min(MAX_MANA, p.mana + a)


@handles(Op.OPP_CRYSTAL)
def opponent_crystal(g, p, sel, a, b, c, src, chosen):
    """An empty mana crystal for the opponent."""
    if p.opp.max_mana < MAX_MANA:
        p.opp.max_mana += 1


@handles(Op.LOSE_CRYSTAL)
def lose_crystal(g, p, sel, a, b, c, src, chosen):
    """Destroy ``a`` of ``p``'s mana crystals."""
    p.max_mana = max(0, p.max_mana - a)
    p.mana = min(p.mana, p.max_mana)


@handles(Op.EQUIP)
def equip(g, p, sel, a, b, c, src, chosen):
    """Equip an ``a``/``b`` weapon (Windfury when ``c``)."""
    p.weapon_atk, p.weapon_dur, p.weapon_windfury = a, b, bool(c)
    p.weapon_immune = False
    p.weapon_whenever = ()
    p.weapon_blunts = False


@handles(Op.WEAPON_BUFF)
def weapon_buff(g, p, sel, a, b, c, src, chosen):
    """+``a`` attack, +``b`` durability to the weapon (gone at 0 durability)."""
    if p.weapon_dur:
        p.weapon_atk += a
        p.weapon_dur += b
        if p.weapon_dur <= 0:
            p.weapon_atk = p.weapon_dur = 0
            p.weapon_windfury = False


@handles(Op.UPGRADE)
def upgrade(g, p, sel, a, b, c, src, chosen):
    """+``a``/+``b`` to the weapon, or equip a ``c[0]``/``c[1]`` one."""
    if p.weapon_dur:
        p.weapon_atk += a
        p.weapon_dur += b
    else:
        p.weapon_atk, p.weapon_dur = c
        p.weapon_windfury = p.weapon_immune = p.weapon_blunts = False
        p.weapon_whenever = ()


@handles(Op.WEAPON_DESTROY)
def weapon_destroy(g, p, sel, a, b, c, src, chosen):
    """Destroy the opponent's weapon (draw its durability when ``a``)."""
    if a and p.opp.weapon_dur:
        draw(p, p.opp.weapon_dur)
    p.opp.weapon_atk = p.opp.weapon_dur = 0
    p.opp.weapon_windfury = False


@handles(Op.OPP_WEAPON_DUR)
def opponent_weapon_durability(g, p, sel, a, b, c, src, chosen):
    """Remove ``a`` durability from the opponent's weapon."""
    o = p.opp
    if o.weapon_dur:
        o.weapon_dur -= a
        if o.weapon_dur <= 0:
            o.weapon_atk = o.weapon_dur = 0
            o.weapon_windfury = False


# -- secrets and conditions --------------------------------------------------------------------

@handles(Op.COUNTER)
def counter(g, p, sel, a, b, c, src, chosen):
    """Counter the spell being cast."""
    g.countered = True


@handles(Op.REDIRECT)
def redirect(g, p, sel, a, b, c, src, chosen):
    """The attack goes to another random character."""
    others = [t for t in (*p.board, *p.opp.board, p.opp)
              if t is not chosen and (t.__class__ is Player or not t.dead)]
    if others:
        g.redirect = g.rng.choice(others)


@handles(Op.DESTROY_SECRETS)
def destroy_secrets(g, p, sel, a, b, c, src, chosen):
    """Destroy the opponent's secrets."""
    p.opp.secrets.clear()


@handles(Op.IF_SECRET)
def if_secret(g, p, sel, a, b, c, src, chosen):
    """The effects ``c`` if ``p`` has a secret up."""
    if p.secrets:
        run(g, p, c, src, chosen)


@handles(Op.IF_ENEMY_MINIONS)
def if_enemy_minions(g, p, sel, a, b, c, src, chosen):
    """The effects ``c`` if the opponent has ``a`` minions or more."""
    if len(p.opp.board) >= a:
        run(g, p, c, src, chosen)
