"""The player's actions (play a card, use the hero power, attack), what a card costs now,
and the turn loop: what happens at the start and end of a turn, and a whole game."""

from __future__ import annotations

from .actions import (
    draw,
    fire,
    freeze,
    hit,
    hit_hero,
    refresh_auras,
    resolve_deaths,
    reveal,
    run,
    summon,
)
from .cards import Card
from .state import (
    BOARD_LIMIT,
    HAND_LIMIT,
    MAX_MANA,
    MAX_SECRETS,
    START_HEALTH,
    Game,
    Minion,
    Player,
)
from .vocabulary import (
    ANY,
    BLUNTS,
    ENEMY_ATTACKS,
    ENEMY_MINION_ATTACKS,
    EV_HERO_ATTACKS,
    EV_MINION_ATTACKS,
    EV_PLAY,
    EV_SECRET,
    EV_SPELL,
    EV_SPELL_AFTER,
    EV_TURN_END,
    FREEZER,
    HERO_ATTACKED,
    IMMUNE_ATTACKING,
    MINION,
    MINION_ATTACKED,
    MINION_ATTACKS_HERO,
    MINION_PLAYED,
    PER_HAND_CARD,
    PER_HERO_DAMAGE,
    PER_MINION,
    POISON,
    SECRETS,
    SPELL,
    SPELL_CAST,
    SPELL_ON_MINION,
    STEALTH,
    WINDFURY,
)

# -- costs ----------------------------------------------------------------------------------------

def _mod_matches(what: int, card: Card) -> bool:
    return card.secret is not None if what == SECRETS else card.kind == what


def cost(p: Player, card: Card) -> int:
    """What ``card`` costs ``p`` now: its cost, less its own count-down (a giant's), plus the
    cost auras of both boards (Sorcerer's Apprentice, Mana Wraith, ...), then this turn's
    cost changes (Preparation, Kirin Tor Mage, Millhouse Manastorm); never below 0."""
    c = card.cost
    if card.self_cost:
        k = card.self_cost
        if k == PER_MINION:
            c -= len(p.board) + len(p.opp.board)
        elif k == PER_HAND_CARD:
            c -= len(p.hand) - 1
        elif k == PER_HERO_DAMAGE:
            c -= START_HEALTH - p.hp
        else:
            c -= p.weapon_atk
    g = p.game
    if g.costs:
        floor = 0
        for q in (p, p.opp):
            for m in q.board:
                a = m.cost_aura
                if a is not None and (a[0] == ANY or q is p) and a[1] == card.kind \
                        and (not a[4] or p.minions_played == 0):
                    c += a[2]
                    floor = max(floor, a[3])
        if c < floor:
            c = min(floor, card.cost)
        for what, delta, zero, _once, turn in p.cost_mods:
            if turn == g.turn and _mod_matches(what, card):
                if zero:
                    return 0
                c += delta
    return c if c > 0 else 0


# -- the player's actions -----------------------------------------------------------------------

def can_play(p: Player, card: Card) -> bool:
    """Whether ``p`` can play ``card`` now (mana, board space; a target is checked apart)."""
    if cost(p, card) > p.mana:
        return False
    if card.kind == MINION and len(p.board) >= BOARD_LIMIT:
        return False
    if card.secret is not None and not can_add_secret(p, card):
        return False
    return True


def can_add_secret(p: Player, card: Card) -> bool:
    """Whether ``p`` may put up this secret: no copy of it up, fewer than 5 up."""
    return len(p.secrets) < MAX_SECRETS and card not in p.secrets


def play(g: Game, p: Player, card: Card, chosen=None, option: int = 0) -> None:
    """Play ``card`` from ``p``'s hand with target ``chosen`` (the agent checked it)."""
    price = cost(p, card) if g.costs or card.self_cost else card.cost  # while still in hand
    p.hand.remove(card)
    p.mana -= price
    if p.cost_mods:
        p.cost_mods = [mod for mod in p.cost_mods if mod[4] >= g.turn and not (
            mod[3] and mod[4] == g.turn and _mod_matches(mod[0], card))]
    if card.kind == MINION:
        p.minions_played += 1
    p.overload += card.overload
    effects = card.combo if card.combo is not None and p.played else card.effects
    if card.choices:
        effects = card.choices[option].effects
    p.played += 1
    o = p.opp
    hooks = g.hooks
    if hooks:
        fire(g, EV_PLAY, p, card)
    if card.kind == MINION:
        m = summon(p, card)
        run(g, p, effects, m, chosen)
        if o.secrets and m is not None and not m.dead and m in p.board:
            reveal(g, o, (MINION_PLAYED,), m)
    elif card.kind == SPELL:
        if hooks:
            fire(g, EV_SPELL, p, card)
        countered = False
        if o.secrets:
            g.countered, g.redirect = False, None
            reveal(g, o, (SPELL_CAST,), None)
            if chosen.__class__ is Minion and not g.countered:
                reveal(g, o, (SPELL_ON_MINION,), chosen)
                if g.redirect is not None:
                    chosen = g.redirect
            countered = g.countered
        if countered:
            pass
        elif card.secret is not None:
            if can_add_secret(p, card):
                p.secrets.append(card)
                if g.hooks:
                    fire(g, EV_SECRET, p, card)
        else:
            run(g, p, effects, None, chosen)
        if g.hooks:
            fire(g, EV_SPELL_AFTER, p, card)
    else:
        p.weapon_atk, p.weapon_dur = card.atk, card.health
        p.weapon_windfury = bool(card.flags & WINDFURY)
        p.weapon_immune = bool(card.flags & IMMUNE_ATTACKING)
        p.weapon_whenever = card.whenever
        p.weapon_blunts = bool(card.flags & BLUNTS)
        if card.whenever:
            g.hooks = True
        run(g, p, effects, None, chosen)
    resolve_deaths(g)


def use_power(g: Game, p: Player, chosen=None) -> None:
    """Use ``p``'s hero power (2 mana)."""
    p.mana -= 2
    p.power_used = True
    run(g, p, p.power.effects, None, chosen)
    resolve_deaths(g)


def attack(g: Game, p: Player, attacker, target) -> None:
    """``attacker`` (a minion of ``p``, or ``p`` itself) attacks ``target``.

    The defender's secrets go off first; one may give the attack a new target, and the
    attack does not happen when its attacker or its target is gone."""
    o = p.opp
    if o.secrets:
        if attacker is p:
            p.hero_attacks -= 1
        else:
            attacker.attacks -= 1
        g.redirect = None
        if target is o:
            trig = (HERO_ATTACKED, ENEMY_ATTACKS)
            if attacker is not p:
                trig += (MINION_ATTACKS_HERO, ENEMY_MINION_ATTACKS)
        else:
            trig = (MINION_ATTACKED, ENEMY_ATTACKS)
            if attacker is not p:
                trig += (ENEMY_MINION_ATTACKS,)
        reveal(g, o, trig, attacker)
        if g.redirect is not None:
            target = g.redirect
        if attacker is p:
            p.hero_attacks += 1
        elif attacker.dead or attacker not in p.board:
            resolve_deaths(g)
            return
        else:
            attacker.attacks += 1
        if g.over or (target.__class__ is Minion and (target.dead
                                                      or target not in target.owner.board)):
            if attacker is p:
                p.hero_attacks -= 1
            else:
                attacker.attacks -= 1
            resolve_deaths(g)
            return
    if attacker is p:
        p.hero_attacks -= 1
        if g.hooks:
            fire(g, EV_HERO_ATTACKS, p, p)
        dealt = hit(target, p.weapon_atk + p.hero_temp)
        if target.__class__ is Minion and not (p.weapon_immune and p.weapon_dur):
            hit_hero(p, target.atk)
            if target.flags & FREEZER and dealt:
                freeze(p)
        if p.weapon_blunts and p.weapon_dur and target.__class__ is Minion:
            p.weapon_atk -= 1  # Gorehowl: attack, not durability
            if p.weapon_atk <= 0:
                p.weapon_atk = p.weapon_dur = 0
        elif p.weapon_dur:
            p.weapon_dur -= 1
            if p.weapon_dur == 0:
                p.weapon_atk = 0
                p.weapon_windfury = False
    else:
        attacker.attacks -= 1
        attacker.flags &= ~STEALTH
        if g.hooks:
            fire(g, EV_MINION_ATTACKS, p, attacker)
        dealt = hit(target, attacker.atk)
        if dealt and attacker.flags & (FREEZER | POISON):
            if attacker.flags & FREEZER:
                freeze(target)
            if attacker.flags & POISON and target.__class__ is Minion:
                target.dead = True
        if target.__class__ is Minion:
            back = hit(attacker, target.atk)
            if back and target.flags & (FREEZER | POISON):
                if target.flags & FREEZER:
                    freeze(attacker)
                if target.flags & POISON:
                    attacker.dead = True
    resolve_deaths(g)


# -- turns ------------------------------------------------------------------------------------

def start_turn(g: Game, p: Player) -> None:
    """Mana, the draw, attacks refreshed, start-of-turn triggers."""
    g.turn += 1
    g.current = p
    if p.max_mana < MAX_MANA:
        p.max_mana += 1
    p.locked, p.overload = p.overload, 0
    p.mana = max(0, p.max_mana - p.locked)
    p.power_used = False
    p.played = p.minions_played = 0
    p.hero_attacks = 2 if p.weapon_windfury else 1
    for m in p.board:
        m.sick = False
        m.attacks = 2 if m.flags & WINDFURY else 1
    draw(p)
    if p.returning:
        for card in p.returning:
            if len(p.hand) < HAND_LIMIT:
                p.hand.append(card)
        p.returning.clear()
    for m in (*p.board, *p.opp.board):
        if m.doomed and m.doomed <= g.turn:
            m.dead = True
        if m.concealed and m.concealed <= g.turn:
            m.flags &= ~STEALTH
            m.concealed = 0
    for m in p.board:
        if m.start_turn and not m.dead:
            run(g, p, m.start_turn, m, None)
    resolve_deaths(g)


def end_turn(g: Game, p: Player) -> None:
    """End-of-turn triggers, this turn's attack bonuses gone, thaw."""
    for m in list(p.board):
        if m.end_turn and not m.dead:
            run(g, p, m.end_turn, m, None)
    if g.hooks:
        fire(g, EV_TURN_END, p, None)
    for m in p.board:
        if m.dies_at_end:
            m.dead = True
    resolve_deaths(g)
    for m in [m for m in p.board if m.borrowed]:  # Shadow Madness: back to its owner
        m.borrowed = False
        p.board.remove(m)
        if len(p.opp.board) < BOARD_LIMIT:
            m.owner = p.opp
            p.opp.board.append(m)
    if g.auras:
        refresh_auras(g)
    p.hero_temp = 0
    for m in p.board:
        if m.temp_atk:
            m.atk -= m.temp_atk
            m.temp_atk = 0
        # a character frozen before this turn thaws now; one frozen this turn misses the next
        if m.frozen and m.frozen <= g.turn:
            m.frozen = 0
    if p.frozen and p.frozen <= g.turn:
        p.frozen = 0


def play_game(g: Game, agents) -> None:
    """Play turns until a hero dies or the turn limit; ``agents[i]`` plays player ``i``."""
    a, b = g.players
    while not g.over and g.turn < g.max_turns:
        for p, agent in ((a, agents[0]), (b, agents[1])):
            start_turn(g, p)
            if g.over:
                return
            agent.take_turn(g, p)
            if g.over:
                return
            end_turn(g, p)
            if g.over or g.turn >= g.max_turns:
                return
