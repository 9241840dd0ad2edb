"""The Hearthstone rules engine: a duel between two decks played by two agents.

Pure Python built for speed: slots classes, shared immutable card records
(:class:`~.cards.Card`), no copies of the game state, no exceptions in the normal flow,
one :class:`random.Random` per duel (so a duel is a function of its decks, agents and seed).

Rules: heroes have 30 health and armour; mana crystals grow by one a turn up to 10;
Overload locks crystals next turn; each turn starts with a draw; drawing from an empty deck
deals fatigue damage 1, 2, 3, ...; a card drawn into a full hand (10) is burnt; a board
holds 7 minions; minions cannot attack the turn they arrive unless they have Charge; the
first player starts with 3 cards, the second with 4 and The Coin; each class has its hero
power (2 mana, once a turn); weapons give the hero attack and lose durability as it attacks;
Taunt, Charge, Divine Shield, Windfury, Stealth, Spell Damage, Freeze, Enrage. The game ends
when a hero dies (both: a draw) or after ``max_turns`` turns in all (a draw).

Secrets: a secret spell goes up hidden (at most one copy of a secret, at most 5) and is set
off, once, by its trigger on the opponent's turn only, then removed (``reveal``): before an
attack (it may kill or return the attacker, which cancels the attack, or give it a new
target), when a spell is cast (before it resolves: it may be countered, or a spell on a
minion given a new target), after a minion is played (after its battlecry), when a friendly
minion dies, when a blow would kill the hero. Secrets of one event go off in the order
played.

"Whenever" triggers (``fire``): every event (a spell cast, a card played, a minion summoned,
dead, damaged or attacking, a character healed, a secret played or revealed, the hero
attacking, a turn's end) runs, in board order (the current player's minions first, each
player's weapon after its minions), the triggers that listen to it, each once per event;
a minion does not hear its own summoning; one dying of a blow still hears its own damage.
The scan only starts once a minion or weapon with such a trigger has come (``Game.hooks``).

Auras (``refresh_auras``): each minion holds what the auras on the board give it (attack,
health, Charge) and is brought up to date whenever deaths are resolved, so after each card,
attack, hero power and turn trigger: a bonus disappears with its source (lost health lowers
health only to the new maximum). Cost changes (``cost``): cost auras of both boards, a card's
own count-down, this turn's one-use discounts, and the opponent's "next turn" ones; never
below 0. Immune characters take no damage (this turn; a weapon's "immune while attacking").
Effects that last: Stealth until its owner's next turn (Conceal), control until the end of the
turn (Shadow Madness), death at the end of the turn (Power Overwhelming) or at the start of
the caster's next turn (Corruption), a card back to the hand next turn (Headcrack), minions
that cannot drop below 1 health this turn (Commanding Shout).

Simplifications, all deliberate: minions are always placed at the right end of the board;
a battlecry whose agent finds no target it wants does nothing (the real game forces a target
when one exists); deaths are resolved after each card, attack, hero power and turn trigger,
in board order, the current player's minions first; a weapon equipped in the middle of a
turn does not add a Windfury attack that turn; auras change only when deaths are resolved (not
in the middle of a card's effects), and a lost Charge aura does not put a minion back to
sleep; a secret's copy of a minion (Mirror Entity) or a minion returned to life (Redemption)
is a fresh copy of the card, without buffs, and so is Faceless Manipulator's; a "whenever it
attacks" trigger given to a minion (Blessing of Wisdom) draws for the minion's owner; Tracking
keeps the dearest of the three cards its owner could play next turn (else the cheapest);
a minion swapped in from the hand (Alarm-o-Bot) is not "summoned" for the triggers.

Hot paths (profiled with cProfile): the agents' card choice and attack loops, and death
resolution, which reads a ``dead`` flag that every way of dying sets instead of scanning
health. Card records are shared and read-only; a duel allocates only its minions and lists.
"""

from __future__ import annotations

import copy
import random

from .cards import (
    ADD_CARD,
    ADD_CARD_OPP,
    ADJACENT,
    ANY,
    ANY_CHAR,
    ANY_MINION,
    ARMOR,
    ATK_GE,
    ATK_LE,
    ATK_TO_HP,
    AURA_ADJACENT,
    AURA_ATK_IS_HP,
    AURA_FRIENDS,
    AURA_IF_WEAPON,
    AURA_OTHER_FRIENDS,
    AURA_PER_OTHER,
    BECOME_COPY,
    BETRAY,
    BLADE_FLURRY,
    BLUNTS,
    BORROW,
    BOTH,
    BOUNCE,
    BOUNCE_COST,
    BUFF,
    CANT_ATTACK,
    CHARACTERS,
    CHARGE,
    CHOSEN,
    CHOSEN_ADJACENT,
    CONCEAL,
    COPY_DECK,
    COPY_DECK_MINION,
    COPY_HAND,
    COPY_MINION,
    COPY_SPELL_OTHER,
    COST_MOD,
    COUNTER,
    CRYSTAL,
    DAMAGE,
    DAMAGE_ARMOR,
    DAMAGE_COUNT,
    DAMAGE_DRAWN_COST,
    DAMAGE_HERO_ATK,
    DAMAGE_RANGE,
    DAMAGED,
    DESTROY,
    DESTROY_ALL_BUT_ONE,
    DESTROY_RACE,
    DESTROY_SECRETS,
    DEVOUR_ADJACENT,
    DIES_AT_END,
    DISCARD,
    DISCARD_HAND,
    DOOM,
    DOUBLE_ATK,
    DOUBLE_HP,
    DRAW,
    DRAW_CHANCE,
    DRAW_CHEAPER,
    DRAW_IF_ALIVE,
    DRAW_IF_DEAD,
    DRAW_OPP,
    DRAW_PER_DAMAGED,
    DRAW_RACE,
    ELUSIVE,
    ENEMIES,
    ENEMY_ATTACKS,
    ENEMY_CHAR,
    ENEMY_HERO,
    ENEMY_MINION,
    ENEMY_MINION_ATTACKS,
    ENEMY_MINIONS,
    EQUIP,
    EV_DAMAGED,
    EV_DIES,
    EV_HEALED,
    EV_HERO_ATTACKS,
    EV_MINION_ATTACKS,
    EV_PLAY,
    EV_REVEALED,
    EV_SECRET,
    EV_SPELL,
    EV_SPELL_AFTER,
    EV_SUMMON,
    EV_TURN_END,
    FATAL,
    FREEZE,
    FREEZER,
    FRIEND_DIES,
    FRIENDLY_CHARACTERS,
    FRIENDLY_MINION,
    FRIENDLY_MINIONS,
    FULL_HEAL,
    GAIN_WEAPON_ATK,
    GIVE_DEATHRATTLE,
    GIVE_REBIRTH,
    GIVE_WHENEVER,
    HAND_UP_TO,
    HEAL,
    HEAL_HURTS,
    HERO,
    HERO_ATK,
    HERO_ATTACKED,
    HERO_DAMAGED,
    IF_BEAST,
    IF_ENEMY_MINIONS,
    IF_FRIENDLY_DEMON,
    IF_LOW_HEALTH,
    IF_SECRET,
    IMMUNE,
    IMMUNE_ATTACKING,
    INSTEAD,
    IS_MINION,
    ITSELF,
    LOSE_CRYSTAL,
    LOSE_SHIELDS,
    LOSE_STEALTH,
    MINION,
    MINION_ATTACKED,
    MINION_ATTACKS_HERO,
    MINION_PLAYED,
    MINIONS,
    NEW_TARGET,
    OPP_CRYSTAL,
    OPP_WEAPON_DUR,
    OTHER_CHARACTERS,
    OTHER_ENEMIES,
    OTHER_FRIENDLY_MINIONS,
    OTHER_MINIONS,
    OVERLOADS,
    OWN,
    OWN_HERO,
    PER_CARD,
    PER_FRIEND,
    PER_HAND_CARD,
    PER_HERO_DAMAGE,
    PER_MINION,
    PER_PLAYED,
    PER_SHIELD,
    POISON,
    RACE,
    RACE_BUFF,
    RANDOM_ENEMY,
    RANDOM_ENEMY_MINION,
    RANDOM_HURT_FRIEND,
    RANDOM_OTHER_FRIEND,
    REDIRECT,
    RESURRECT,
    RETURN_NEXT_TURN,
    SACRIFICE,
    SECRETS,
    SELF,
    SET_ATK,
    SET_HERO_HP,
    SET_HP,
    SHADOWFORM,
    SHIELD,
    SHOUT,
    SILENCE,
    SPELL,
    SPELL_CAST,
    SPELL_DAMAGE_BUFF,
    SPELL_ON_MINION,
    SPLIT,
    STEAL,
    STEALTH,
    SUMMON,
    SUMMON_CARD,
    SUMMON_DEMON_IF_DEAD,
    SUMMON_FILL,
    SUMMON_ONE_OF,
    SUMMON_OPP,
    SUMMON_PER_ENEMY,
    SWAP,
    SWAP_HAND,
    TAUNT,
    TAUNTED,
    TEMP_ATK,
    TEMP_MANA,
    TOTEM,
    TRACK,
    TRANSFORM,
    TRANSFORM_RANDOM,
    UNDAMAGED,
    UPGRADE,
    WEAPON_BUFF,
    WEAPON_DESTROY,
    WINDFURY,
    Card,
    hero_power,
    pool,
    shadow_power,
    token,
    totems,
)

START_HEALTH = 30
MAX_MANA = 10
HAND_LIMIT = 10
BOARD_LIMIT = 7
MAX_TURNS = 60
MAX_SECRETS = 5


class Minion:
    """A minion on the board."""

    __slots__ = ("card", "atk", "hp", "max_hp", "flags", "shield", "frozen", "attacks",
                 "sick", "spell_damage", "temp_atk", "deathrattle", "start_turn", "end_turn",
                 "enrage", "enraged", "owner", "dead", "whenever", "aura", "aura_atk",
                 "aura_hp", "cost_aura", "immune", "doomed", "concealed",
                 "borrowed", "dies_at_end")

    def __init__(self, card: Card, owner: Player, atk: int | None = None, hp: int | None = None,
                 flags: int | None = None):
        self.card = card
        self.owner = owner
        self.atk = card.atk if atk is None else atk
        self.hp = self.max_hp = card.health if hp is None else hp
        f = card.flags if flags is None else flags
        self.flags = f & ~SHIELD
        self.shield = bool(f & SHIELD)
        self.frozen = 0  # see freeze()
        self.attacks = 0  # attacks left this turn
        self.sick = not f & CHARGE
        self.spell_damage = card.spell_damage
        self.temp_atk = 0
        self.deathrattle = card.deathrattle
        self.start_turn = card.start_turn
        self.end_turn = card.end_turn
        self.enrage = card.enrage
        self.enraged = False
        self.dead = False
        self.whenever = card.whenever
        self.aura = card.aura
        self.cost_aura = card.cost_aura
        self.immune = 0  # the turn it is immune in, plus one (0: not)
        self.doomed = 0  # the turn at whose start it is destroyed (0: never)
        self.concealed = 0  # the turn at whose start its given Stealth goes (0: none given)
        self.borrowed = False  # goes back to the other player at the end of the turn
        self.dies_at_end = False  # dies at the end of the turn
        self.aura_atk = self.aura_hp = 0  # what auras add now (see refresh_auras)

    def can_attack(self) -> bool:
        """Whether it may attack now."""
        return (self.attacks > 0 and not self.sick and not self.frozen and self.atk > 0
                and not self.flags & CANT_ATTACK)

    def __repr__(self) -> str:
        return f"<{self.card.name} {self.atk}/{self.hp}>"


class Player:
    """A hero, its resources, hand, deck, board and weapon."""

    __slots__ = ("cls", "hp", "armor", "max_mana", "mana", "overload", "locked", "deck",
                 "hand", "board", "weapon_atk", "weapon_dur", "weapon_windfury", "hero_temp",
                 "hero_attacks", "frozen", "fatigue", "power", "power_used", "played", "opp",
                 "game", "name", "secrets", "cost_mods", "minions_played", "immune",
                 "weapon_immune", "weapon_whenever", "weapon_blunts", "shout",
                 "returning")

    def __init__(self, game: Game, cls: str, deck: list[Card], name: str):
        self.game = game
        self.cls = cls
        self.name = name
        self.hp = START_HEALTH
        self.armor = 0
        self.max_mana = self.mana = self.overload = self.locked = 0
        self.deck = deck
        self.hand: list[Card] = []
        self.board: list[Minion] = []
        self.weapon_atk = self.weapon_dur = 0
        self.weapon_windfury = False
        self.hero_temp = 0
        self.hero_attacks = 0
        self.frozen = 0
        self.fatigue = 0
        self.power = hero_power(cls)
        self.power_used = False
        self.played = 0
        self.secrets: list[Card] = []  # in the order played
        self.cost_mods: list[tuple] = []  # (what, delta, to zero, once, the turn it holds)
        self.minions_played = 0  # this turn
        self.immune = 0  # the turn its hero is immune in, plus one (0: not)
        self.weapon_immune = False  # its weapon makes it immune while attacking
        self.weapon_whenever: tuple = ()  # its weapon's "whenever" triggers
        self.weapon_blunts = False  # attacking a minion costs it attack, not durability
        self.shout = 0  # the turn its minions stay at 1 health or more in, plus one
        self.returning: list[Card] = []  # cards back to the hand at the start of its turn
        self.opp: Player = self

    @property
    def attack(self) -> int:
        """The hero's attack (weapon and this turn's bonus)."""
        return self.weapon_atk + self.hero_temp

    def hero_can_attack(self) -> bool:
        """Whether the hero may attack now."""
        return self.hero_attacks > 0 and not self.frozen and self.weapon_atk + self.hero_temp > 0

    def spell_power(self) -> int:
        """Spell Damage of the board."""
        s = 0
        for m in self.board:
            s += m.spell_damage
        return s

    def __repr__(self) -> str:
        return f"<{self.name} {self.cls} {self.hp}+{self.armor}>"


class Game:
    """One duel: two players, a random generator, the turn counter."""

    __slots__ = ("players", "rng", "turn", "max_turns", "over", "current", "hooks", "auras",
                 "redirect", "countered", "costs", "count")

    def __init__(self, deck0: list[Card], cls0: str, deck1: list[Card], cls1: str,
                 rng: random.Random, max_turns: int = MAX_TURNS):
        self.rng = rng
        a = Player(self, cls0, deck0, "first")
        b = Player(self, cls1, deck1, "second")
        a.opp, b.opp = b, a
        self.players = (a, b)
        self.turn = 0
        self.max_turns = max_turns
        self.over = False
        self.current = a
        self.hooks = False  # a minion with a "whenever" trigger has been summoned
        self.auras = False  # a minion with an aura has been summoned
        self.redirect = None  # a secret's new target for the attack or spell it interrupts
        self.countered = False
        self.costs = False  # a cost aura or cost change has been seen
        self.count = 0  # what the last counting effect counted (shields lost)
        rng.shuffle(a.deck)
        rng.shuffle(b.deck)
        draw(a, 3)
        draw(b, 4)
        b.hand.append(pool().coin)


# -- basic actions ----------------------------------------------------------------------------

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
    return _matches(t, cond, None)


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


# -- effects ----------------------------------------------------------------------------------

def _matches(t, cond, me: Player) -> bool:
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
        out = [t for t in out if _matches(t, cond, p)]
    return out


def _select(g: Game, p: Player, sel: int, src: Minion | None, chosen, count: int, cond) -> list:
    o = p.opp
    if sel == CHOSEN:
        return [chosen] if chosen is not None else []
    if sel == ENEMY_HERO:
        return [o]
    if sel == OWN_HERO:
        return [p]
    if sel == SELF:
        return [src] if src is not None and not src.dead else []
    if sel == ENEMY_MINIONS:
        return list(o.board)
    if sel == ENEMIES:
        return [*o.board, o]
    if sel == MINIONS:
        return [*p.board, *o.board]
    if sel == CHARACTERS:
        return [*p.board, *o.board, p, o]
    if sel == OTHER_CHARACTERS:
        return [t for t in (*p.board, *o.board, p, o) if t is not src]
    if sel == OTHER_MINIONS:
        return [t for t in (*p.board, *o.board) if t is not src]
    if sel == FRIENDLY_MINIONS:
        return list(p.board)
    if sel == FRIENDLY_CHARACTERS:
        return [*p.board, p]
    if sel == OTHER_FRIENDLY_MINIONS:
        return [m for m in p.board if m is not src]
    if sel == ADJACENT or sel == CHOSEN_ADJACENT:
        centre = src if sel == ADJACENT else chosen
        if centre is None or centre.__class__ is Player or centre not in centre.owner.board:
            return []
        board = centre.owner.board
        i = board.index(centre)
        return [board[j] for j in (i - 1, i + 1) if 0 <= j < len(board)]
    if sel == RANDOM_ENEMY_MINION:
        pool = [m for m in o.board if not m.dead and _matches(m, cond, p)]
        if len(pool) <= count:
            return pool
        return g.rng.sample(pool, count)
    if sel == RANDOM_ENEMY:
        pool = [*[m for m in o.board if not m.dead], o]
        return [g.rng.choice(pool)]
    if sel == RANDOM_OTHER_FRIEND:
        pool = [m for m in p.board if m is not src and not m.dead]
        return [g.rng.choice(pool)] if pool else []
    if sel == RANDOM_HURT_FRIEND:
        pool = [t for t in (*p.board, p) if (t.hp < START_HEALTH if t is p else
                                            not t.dead and t.hp < t.max_hp)]
        return [g.rng.choice(pool)] if pool else []
    if sel == OTHER_ENEMIES:
        return [t for t in (*o.board, o) if t is not chosen]
    if sel == BOTH:
        return [p, o]
    return []


def run(g: Game, p: Player, effects: tuple, src: Minion | None, chosen) -> None:
    """Apply ``effects`` for ``p`` (``src``: the minion whose text it is; ``chosen``: target)."""
    for op, sel, a, b, c in effects:
        if op == DAMAGE:
            n = a + (p.spell_power() if b else 0)
            for t in _select(g, p, sel, src, chosen, c, None):
                if t.__class__ is Minion and t.dead:
                    continue
                hit(t, n)
        elif op == HEAL:
            hurts = heal_hurts(p)
            for t in _select(g, p, sel, src, chosen, 1, None):
                if hurts:
                    hit(t, a)
                else:
                    heal(t, a)
        elif op == DRAW:
            draw(p, a)
        elif op == DRAW_OPP:
            draw(p.opp, a)
        elif op == SUMMON or op == SUMMON_OPP:
            owner = p if op == SUMMON else p.opp
            atk, hp = b
            card = token(atk, hp, c)
            for _ in range(a):
                summon(owner, card)
        elif op == BUFF:
            for t in _select(g, p, sel, src, chosen, 1, None):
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
        elif op == TEMP_ATK:
            for t in _select(g, p, sel, src, chosen, 1, None):
                if t.__class__ is Minion:
                    t.atk += a
                    t.temp_atk += a
        elif op == HERO_ATK:
            p.hero_temp += a
        elif op == ARMOR:
            p.armor += a
        elif op == DESTROY:
            for t in _select(g, p, sel, src, chosen, c, b or None):
                if t.__class__ is Minion:
                    t.dead = True
        elif op == FREEZE:
            for t in _select(g, p, sel, src, chosen, 1, None):
                freeze(t)
        elif op == SILENCE:
            for t in _select(g, p, sel, src, chosen, 1, None):
                if t.__class__ is Minion:
                    silence(t)
        elif op == EQUIP:
            p.weapon_atk, p.weapon_dur, p.weapon_windfury = a, b, bool(c)
            p.weapon_immune = False
            p.weapon_whenever = ()
            p.weapon_blunts = False
        elif op == CRYSTAL:  # c: full crystals (Nourish), else empty ones (Wild Growth)
            k = min(a, MAX_MANA - p.max_mana)
            p.max_mana += k
            if c:
                p.mana = min(MAX_MANA, p.mana + k)
        elif op == TEMP_MANA:
            p.mana = min(MAX_MANA, p.mana + a)
        elif op == OPP_CRYSTAL:
            if p.opp.max_mana < MAX_MANA:
                p.opp.max_mana += 1
        elif op == LOSE_CRYSTAL:
            p.max_mana = max(0, p.max_mana - a)
            p.mana = min(p.mana, p.max_mana)
        elif op == WEAPON_DESTROY:
            if a and p.opp.weapon_dur:
                draw(p, p.opp.weapon_dur)
            p.opp.weapon_atk = p.opp.weapon_dur = 0
            p.opp.weapon_windfury = False
        elif op == OPP_WEAPON_DUR:
            o = p.opp
            if o.weapon_dur:
                o.weapon_dur -= a
                if o.weapon_dur <= 0:
                    o.weapon_atk = o.weapon_dur = 0
                    o.weapon_windfury = False
        elif op == WEAPON_BUFF:
            if p.weapon_dur:
                p.weapon_atk += a
                p.weapon_dur += b
                if p.weapon_dur <= 0:
                    p.weapon_atk = p.weapon_dur = 0
                    p.weapon_windfury = False
        elif op == TRANSFORM:
            for t in _select(g, p, sel, src, chosen, 1, None):
                if t.__class__ is Minion:
                    board = t.owner.board
                    new = Minion(token(a, b, c), t.owner)
                    board[board.index(t)] = new
        elif op == SET_ATK or op == SET_HP or op == DOUBLE_ATK or op == DOUBLE_HP \
                or op == ATK_TO_HP or op == SWAP:
            for t in _select(g, p, sel, src, chosen, 1, None):
                if t.__class__ is not Minion:
                    continue
                if op == SET_ATK:
                    t.atk = a
                elif op == SET_HP:
                    t.hp = t.max_hp = a
                elif op == DOUBLE_ATK:
                    t.atk *= 2
                elif op == DOUBLE_HP:
                    t.max_hp += t.hp
                    t.hp *= 2
                elif op == ATK_TO_HP:
                    t.atk = t.hp
                else:
                    t.atk, t.hp = t.hp, t.atk
                    t.max_hp = t.hp
                    if t.hp <= 0:
                        t.dead = True
        elif op == DISCARD:
            for _ in range(a):
                if p.hand:
                    p.hand.pop(g.rng.randrange(len(p.hand)))
        elif op == TOTEM:
            have = {m.card.id for m in p.board}
            options = [t for t in totems() if t.id not in have]
            if options:
                summon(p, g.rng.choice(options))
        elif op == BOUNCE:
            for t in _select(g, p, sel, src, chosen, 1, None):
                if t.__class__ is Minion and t in t.owner.board:
                    t.owner.board.remove(t)
                    if len(t.owner.hand) < HAND_LIMIT:
                        t.owner.hand.append(t.card)
        elif op == DRAW_IF_DEAD or op == DRAW_IF_ALIVE:
            if chosen is not None and chosen.__class__ is Minion:
                gone = chosen.dead or chosen.hp <= 0
                if gone == (op == DRAW_IF_DEAD):
                    draw(p, 1)
        elif op == SPLIT:
            n = a + (p.spell_power() if b else 0)
            for _ in range(n):
                pool = [t for t in _select(g, p, sel, src, chosen, 1, None)
                        if t.__class__ is Player or (not t.dead and t.hp > 0)]
                if not pool:
                    break
                hit(g.rng.choice(pool), 1)
        elif op == STEAL:
            for t in _select(g, p, sel, src, chosen, 1, b or None):
                if t.__class__ is Minion and t.owner is p.opp and not t.dead \
                        and len(p.board) < BOARD_LIMIT:
                    p.opp.board.remove(t)
                    t.owner = p
                    t.sick = not t.flags & CHARGE
                    t.attacks = (2 if t.flags & WINDFURY else 1) if not t.sick else 0
                    p.board.append(t)
        elif op == PER_FRIEND or op == PER_CARD:
            if src is not None:
                k = (len(p.board) - 1) if op == PER_FRIEND else len(p.hand)
                src.atk += a * k
                src.hp += b * k
                src.max_hp += b * k
        elif op == COPY_HAND:
            for _ in range(a):
                if p.opp.hand and len(p.hand) < HAND_LIMIT:
                    p.hand.append(g.rng.choice(p.opp.hand))
        elif op == COPY_DECK:
            for _ in range(a):
                if p.opp.deck and len(p.hand) < HAND_LIMIT:
                    p.hand.append(g.rng.choice(p.opp.deck))
        elif op == COPY_DECK_MINION:
            pool = [c2 for c2 in p.opp.deck if c2.kind == MINION]
            if pool:
                summon(p, g.rng.choice(pool))
        elif op == DRAW_RACE:
            for _ in range(a):
                idx = [i for i, c2 in enumerate(p.deck) if c2.race == c]
                if not idx:
                    break
                card = p.deck.pop(g.rng.choice(idx))
                if len(p.hand) < HAND_LIMIT:
                    p.hand.append(card)
        elif op == FULL_HEAL:
            for t in _select(g, p, sel, src, chosen, 1, None):
                heal(t, 100)
        elif op == DESTROY_ALL_BUT_ONE:
            everyone = [*p.board, *p.opp.board]
            if len(everyone) > 1:
                keep = g.rng.choice(everyone)
                for m in everyone:
                    if m is not keep:
                        m.dead = True
        elif op == HAND_UP_TO:
            if len(p.opp.hand) > len(p.hand):
                draw(p, len(p.opp.hand) - len(p.hand))
        elif op == SUMMON_PER_ENEMY:
            atk, hp = b
            card = token(atk, hp, c)
            for _ in range(len(p.opp.board)):
                summon(p, card)
        elif op == SUMMON_FILL:
            atk, hp = b
            card = token(atk, hp, c)
            while len(p.board) < BOARD_LIMIT:
                summon(p, card)
        elif op == DAMAGE_RANGE:
            bonus = p.spell_power() if b else 0
            for t in _select(g, p, sel, src, chosen, 1, None):
                hit(t, g.rng.randint(a, c) + bonus)
        elif op == LOSE_STEALTH:
            for m in (*p.board, *p.opp.board):
                m.flags &= ~STEALTH
        elif op == DISCARD_HAND:
            p.hand.clear()
        elif op == DAMAGE_HERO_ATK or op == DAMAGE_ARMOR:
            n = (p.weapon_atk + p.hero_temp) if op == DAMAGE_HERO_ATK else p.armor
            for t in _select(g, p, sel, src, chosen, 1, None):
                hit(t, n + p.spell_power())
        elif op == BLADE_FLURRY:
            n = p.weapon_atk + p.spell_power()
            if p.weapon_dur:
                p.weapon_atk = p.weapon_dur = 0
                p.weapon_windfury = False
                for t in (*p.opp.board, p.opp):
                    hit(t, n)
        elif op == DAMAGE_DRAWN_COST:
            if p.deck:
                card = p.deck.pop()
                if len(p.hand) < HAND_LIMIT:
                    p.hand.append(card)
                if chosen is not None:
                    hit(chosen, card.cost + p.spell_power())
            else:
                draw(p, 1)
        elif op == DRAW_PER_DAMAGED:
            n = sum(1 for m in p.board if m.hp < m.max_hp) + (p.hp < START_HEALTH)
            draw(p, n)
        elif op == PER_PLAYED:
            if src is not None:
                k = p.played - 1
                src.atk += a * k
                src.hp += b * k
                src.max_hp += b * k
        elif op == DESTROY_RACE:
            for t in _select(g, p, sel, src, chosen, 1, None):
                if t.__class__ is Minion:
                    t.dead = True
        elif op == COUNTER:
            g.countered = True
        elif op == REDIRECT:  # the attack goes to another random character
            others = [t for t in (*p.board, *p.opp.board, p.opp)
                      if t is not chosen and (t.__class__ is Player or not t.dead)]
            if others:
                g.redirect = g.rng.choice(others)
        elif op == NEW_TARGET:
            m = summon(p, token(a, b, c))
            if m is not None:
                g.redirect = m
        elif op == COPY_MINION:
            if chosen.__class__ is Minion:
                summon(p, chosen.card)
        elif op == RESURRECT:
            if chosen.__class__ is Minion:
                m = summon(chosen.owner, chosen.card)
                if m is not None:
                    m.hp = a
        elif op == BOUNCE_COST:
            if chosen.__class__ is Minion and chosen in chosen.owner.board:
                owner = chosen.owner
                owner.board.remove(chosen)
                if len(owner.hand) < HAND_LIMIT:
                    owner.hand.append(costlier(chosen.card, a))
        elif op == ADD_CARD:
            card = by_name(c)
            for _ in range(a):
                if len(p.hand) < HAND_LIMIT:
                    p.hand.append(card)
        elif op == COST_MOD:  # b: (what, to zero, once); c: for the opponent's next turn
            what, zero, once = b
            (p.opp if c else p).cost_mods.append((what, a, zero, once, g.turn + c))
            g.costs = True
        elif op == DRAW_CHEAPER:
            if p.deck:
                card = p.deck.pop()
                if len(p.hand) < HAND_LIMIT:
                    p.hand.append(costlier(card, -a))
            else:
                draw(p, 1)
        elif op == IMMUNE:  # this turn
            for t in _select(g, p, sel, src, chosen, 1, None):
                t.immune = g.turn + 1
        elif op == TRACK:  # the top a cards: keep one (the dearest playable next turn)
            seen = [p.deck.pop() for _ in range(min(a, len(p.deck)))]
            if seen:
                soon = [c2 for c2 in seen if c2.cost <= p.max_mana + 1]
                keep = max(soon, key=lambda c2: c2.cost) if soon else min(
                    seen, key=lambda c2: c2.cost)
                if len(p.hand) < HAND_LIMIT:
                    p.hand.append(keep)
        elif op == SUMMON_ONE_OF:
            summon(p, g.rng.choice(c))
        elif op == RACE_BUFF:  # sel 0: all other minions of race c, 1: your minions of race c
            group = p.board if sel else (*p.board, *p.opp.board)
            for t in group:
                if t is not src and t.card.race == c:
                    t.atk += a
                    t.hp += b
                    t.max_hp += b
        elif op == GAIN_WEAPON_ATK:
            if src is not None:
                src.atk += p.weapon_atk
        elif op == IF_ENEMY_MINIONS:
            if len(p.opp.board) >= a:
                run(g, p, c, src, chosen)
        elif op == SET_HERO_HP:
            if chosen.__class__ is Player:
                chosen.hp = a
        elif op == DRAW_CHANCE:
            if g.rng.random() * 100 < a:
                draw(p, 1)
        elif op == LOSE_SHIELDS:
            g.count = 0
            for t in (*p.board, *p.opp.board):
                if t.shield:
                    t.shield = False
                    g.count += 1
        elif op == PER_SHIELD:
            if src is not None:
                src.atk += a * g.count
                src.hp += b * g.count
                src.max_hp += b * g.count
        elif op == ADD_CARD_OPP:
            for _ in range(a):
                if len(p.opp.hand) < HAND_LIMIT:
                    p.opp.hand.append(c)
        elif op == COPY_SPELL_OTHER:  # chosen: the spell; to the player who did not cast it
            other = p.opp if g.current is p else p
            if chosen.__class__ is Card and len(other.hand) < HAND_LIMIT:
                other.hand.append(chosen)
        elif op == BECOME_COPY:
            if src is not None and chosen.__class__ is Minion and src in src.owner.board:
                board = src.owner.board
                new = Minion(chosen.card, src.owner)
                new.sick, new.attacks = src.sick, src.attacks
                board[board.index(src)] = new
                _note(g, chosen.card)
        elif op == TRANSFORM_RANDOM:
            others = [t for t in (*p.board, *p.opp.board) if t is not src and not t.dead]
            if others:
                t = g.rng.choice(others)
                atk, hp = g.rng.choice(c)
                board = t.owner.board
                board[board.index(t)] = Minion(token(atk, hp), t.owner)
        elif op == SPELL_DAMAGE_BUFF:
            for t in _select(g, p, sel, src, chosen, 1, None):
                t.spell_damage += a
        elif op == UPGRADE:  # give the weapon +a/+b, or equip a c[0]/c[1] one
            if p.weapon_dur:
                p.weapon_atk += a
                p.weapon_dur += b
            else:
                p.weapon_atk, p.weapon_dur = c
                p.weapon_windfury = p.weapon_immune = p.weapon_blunts = False
                p.weapon_whenever = ()
        elif op == SWAP_HAND:  # src goes to the hand, a random minion of the hand takes its place
            if src is not None and src in p.board:
                idx = [i for i, c2 in enumerate(p.hand) if c2.kind == MINION]
                if idx:
                    card = p.hand.pop(g.rng.choice(idx))
                    p.hand.append(src.card)
                    new = Minion(card, p)
                    p.board[p.board.index(src)] = new
                    _note(g, card)
        elif op == BETRAY:
            if chosen.__class__ is Minion and chosen in chosen.owner.board:
                board = chosen.owner.board
                i = board.index(chosen)
                for t in [board[j] for j in (i - 1, i + 1) if 0 <= j < len(board)]:
                    hit(t, chosen.atk)
        elif op == DEVOUR_ADJACENT:
            if src is not None:
                for t in _select(g, p, ADJACENT, src, chosen, 1, None):
                    if not t.dead:
                        src.atk += t.atk
                        src.hp += t.hp
                        src.max_hp += t.hp
                        t.dead = True
        elif op == GIVE_DEATHRATTLE:
            for t in _select(g, p, sel, src, chosen, 1, None):
                t.deathrattle = t.deathrattle + c
        elif op == GIVE_REBIRTH:
            if chosen.__class__ is Minion:
                chosen.deathrattle = chosen.deathrattle + ((SUMMON_CARD, 0, 1, 0, chosen.card),)
        elif op == SUMMON_CARD:
            for _ in range(a):
                summon(p, c)
        elif op == SHADOWFORM:  # a fresh hero power: deal a, or b when already in Shadowform
            p.power = shadow_power(b if p.power.id.startswith("power_shadow") else a)
            p.power_used = False
        elif op == SUMMON_DEMON_IF_DEAD:
            if chosen.__class__ is Minion and (chosen.dead or chosen.hp <= 0):
                summon(p, g.rng.choice(demons()))
        elif op == DOOM:  # destroyed at the start of p's next turn
            for t in _select(g, p, sel, src, chosen, 1, None):
                if t.__class__ is Minion:
                    t.doomed = g.turn + 2
        elif op == DAMAGE_COUNT:  # as much damage as the last count (the damage taken)
            for t in _select(g, p, sel, src, chosen, 1, None):
                hit(t, g.count)
        elif op == CONCEAL:  # Stealth until the start of p's next turn
            for t in _select(g, p, sel, src, chosen, 1, None):
                if not t.flags & STEALTH:
                    t.flags |= STEALTH
                    t.concealed = g.turn + 2
        elif op == BORROW:  # control until the end of the turn, ready to attack
            if chosen.__class__ is Minion and chosen.owner is p.opp and not chosen.dead \
                    and len(p.board) < BOARD_LIMIT:
                p.opp.board.remove(chosen)
                chosen.owner = p
                chosen.sick = False
                chosen.attacks = 2 if chosen.flags & WINDFURY else 1
                chosen.borrowed = True
                p.board.append(chosen)
        elif op == DIES_AT_END:
            for t in _select(g, p, sel, src, chosen, 1, None):
                if t.__class__ is Minion:
                    t.dies_at_end = True
        elif op == RETURN_NEXT_TURN:
            p.returning.append(c)
        elif op == GIVE_WHENEVER:
            for t in _select(g, p, sel, src, chosen, 1, None):
                if t.__class__ is Minion:
                    t.whenever = t.whenever + c
                    g.hooks = True
        elif op == SACRIFICE:  # destroy the chosen friend, its attack as damage to group c
            if chosen.__class__ is Minion and not chosen.dead:
                n = chosen.atk + (p.spell_power() if b else 0)
                chosen.dead = True
                for t in _select(g, p, c, src, chosen, 1, None):
                    if t.__class__ is Player or not t.dead:
                        hit(t, n)
        elif op == SHOUT:
            p.shout = g.turn + 1
        elif op == DESTROY_SECRETS:
            p.opp.secrets.clear()
        elif op == INSTEAD:  # c: the effects to run unless condition b holds, then a damage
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
        elif op == IF_SECRET:
            if p.secrets:
                run(g, p, c, src, chosen)


_COSTLIER: dict[tuple[str, int], Card] = {}


def costlier(card: Card, n: int) -> Card:
    """A copy of ``card`` that costs ``n`` more (``n`` < 0: less; made once per card and ``n``)."""
    key = (card.id, card.cost, n)
    out = _COSTLIER.get(key)
    if out is None:
        out = _COSTLIER[key] = copy.copy(card)
        out.cost = max(0, card.cost + n)
    return out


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


_DEMONS: list[Card] = []


def demons() -> list[Card]:
    """The supported collectible demons (Bane of Doom's random demon)."""
    if not _DEMONS:
        _DEMONS.extend(c for c in pool().cards if c.supported and c.kind == MINION
                       and c.race == "demon")
    return _DEMONS


_BY_NAME: dict[str, Card] = {}


def by_name(name: str) -> Card:
    """The pool's card called ``name`` (lower case)."""
    if not _BY_NAME:
        _BY_NAME.update((c.name.lower(), c) for c in pool().cards)
    return _BY_NAME[name]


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


# -- turns ---------------------------------------------------------------------------------------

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
