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

Simplifications, all deliberate: minions are always placed at the right end of the board;
a battlecry whose agent finds no target it wants does nothing (the real game forces a target
when one exists); deaths are resolved after each card, attack, hero power and turn trigger,
in board order, the current player's minions first; a weapon equipped in the middle of a
turn does not add a Windfury attack that turn.

Hot paths (profiled with cProfile): the agents' card choice and attack loops, and death
resolution, which reads a ``dead`` flag that every way of dying sets instead of scanning
health. Card records are shared and read-only; a duel allocates only its minions and lists.
"""

from __future__ import annotations

import random

from .cards import (
    ADJACENT,
    ANY_CHAR,
    ANY_MINION,
    ARMOR,
    ATK_GE,
    ATK_LE,
    ATK_TO_HP,
    BLADE_FLURRY,
    BOTH,
    BOUNCE,
    BUFF,
    CANT_ATTACK,
    CHARACTERS,
    CHARGE,
    CHOSEN,
    CHOSEN_ADJACENT,
    COPY_DECK,
    COPY_DECK_MINION,
    COPY_HAND,
    CRYSTAL,
    DAMAGE,
    DAMAGE_ARMOR,
    DAMAGE_DRAWN_COST,
    DAMAGE_HERO_ATK,
    DAMAGE_RANGE,
    DAMAGED,
    DESTROY,
    DESTROY_ALL_BUT_ONE,
    DESTROY_RACE,
    DISCARD,
    DISCARD_HAND,
    DOUBLE_ATK,
    DOUBLE_HP,
    DRAW,
    DRAW_IF_ALIVE,
    DRAW_IF_DEAD,
    DRAW_OPP,
    DRAW_PER_DAMAGED,
    DRAW_RACE,
    ELUSIVE,
    ENEMIES,
    ENEMY_CHAR,
    ENEMY_HERO,
    ENEMY_MINION,
    ENEMY_MINIONS,
    EQUIP,
    FREEZE,
    FREEZER,
    FRIENDLY_CHARACTERS,
    FRIENDLY_MINION,
    FRIENDLY_MINIONS,
    FULL_HEAL,
    HAND_UP_TO,
    HEAL,
    HERO_ATK,
    LOSE_CRYSTAL,
    LOSE_STEALTH,
    MINION,
    MINIONS,
    OPP_CRYSTAL,
    OPP_WEAPON_DUR,
    OTHER_CHARACTERS,
    OTHER_ENEMIES,
    OTHER_FRIENDLY_MINIONS,
    OTHER_MINIONS,
    OWN_HERO,
    PER_CARD,
    PER_FRIEND,
    PER_PLAYED,
    RACE,
    RANDOM_ENEMY,
    RANDOM_ENEMY_MINION,
    RANDOM_OTHER_FRIEND,
    SELF,
    SET_ATK,
    SET_HP,
    SHIELD,
    SILENCE,
    SPELL,
    SPLIT,
    STEAL,
    STEALTH,
    SUMMON,
    SUMMON_FILL,
    SUMMON_OPP,
    SUMMON_PER_ENEMY,
    SWAP,
    TAUNT,
    TAUNTED,
    TEMP_ATK,
    TEMP_MANA,
    TOTEM,
    TRANSFORM,
    UNDAMAGED,
    WEAPON_BUFF,
    WEAPON_DESTROY,
    WINDFURY,
    Card,
    hero_power,
    pool,
    token,
    totems,
)

START_HEALTH = 30
MAX_MANA = 10
HAND_LIMIT = 10
BOARD_LIMIT = 7
MAX_TURNS = 60


class Minion:
    """A minion on the board."""

    __slots__ = ("card", "atk", "hp", "max_hp", "flags", "shield", "frozen", "attacks",
                 "sick", "spell_damage", "temp_atk", "deathrattle", "start_turn", "end_turn",
                 "enrage", "enraged", "owner", "dead")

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
                 "game", "name")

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

    __slots__ = ("players", "rng", "turn", "max_turns", "over", "current")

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
    """``n`` damage to ``p``'s hero, armour first."""
    if n <= 0:
        return
    if p.armor:
        absorbed = min(p.armor, n)
        p.armor -= absorbed
        n -= absorbed
    p.hp -= n
    if p.hp <= 0:
        p.game.over = True


def hit(target, n: int) -> int:
    """``n`` damage to a minion or a hero; the damage dealt (0 when a shield took it)."""
    if n <= 0:
        return 0
    if target.__class__ is Player:
        hit_hero(target, n)
        return n
    if target.shield:
        target.shield = False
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
    return n


def heal(target, n: int) -> None:
    """Restore ``n`` health to a minion or a hero, up to its maximum."""
    if target.__class__ is Player:
        target.hp = min(START_HEALTH, target.hp + n)
        return
    target.hp = min(target.max_hp, target.hp + n)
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
    return m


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
            return
        for m in dead:
            if m.deathrattle:
                run(g, m.owner, m.deathrattle, None, None)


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
            for t in _select(g, p, sel, src, chosen, 1, None):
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


# -- the player's actions -----------------------------------------------------------------------

def can_play(p: Player, card: Card) -> bool:
    """Whether ``p`` can play ``card`` now (mana, board space; a target is checked apart)."""
    if card.cost > p.mana:
        return False
    if card.kind == MINION and len(p.board) >= BOARD_LIMIT:
        return False
    return True


def play(g: Game, p: Player, card: Card, chosen=None, option: int = 0) -> None:
    """Play ``card`` from ``p``'s hand with target ``chosen`` (the agent checked it)."""
    p.hand.remove(card)
    p.mana -= card.cost
    p.overload += card.overload
    effects = card.combo if card.combo is not None and p.played else card.effects
    if card.choices:
        effects = card.choices[option].effects
    p.played += 1
    if card.kind == MINION:
        m = summon(p, card)
        run(g, p, effects, m, chosen)
    elif card.kind == SPELL:
        run(g, p, effects, None, chosen)
    else:
        p.weapon_atk, p.weapon_dur = card.atk, card.health
        p.weapon_windfury = bool(card.flags & WINDFURY)
        run(g, p, effects, None, chosen)
    resolve_deaths(g)


def use_power(g: Game, p: Player, chosen=None) -> None:
    """Use ``p``'s hero power (2 mana)."""
    p.mana -= 2
    p.power_used = True
    run(g, p, p.power.effects, None, chosen)
    resolve_deaths(g)


def attack(g: Game, p: Player, attacker, target) -> None:
    """``attacker`` (a minion of ``p``, or ``p`` itself) attacks ``target``."""
    if attacker is p:
        p.hero_attacks -= 1
        dealt = hit(target, p.weapon_atk + p.hero_temp)
        if target.__class__ is Minion:
            hit_hero(p, target.atk)
            if target.flags & FREEZER and dealt:
                freeze(p)
        if p.weapon_dur:
            p.weapon_dur -= 1
            if p.weapon_dur == 0:
                p.weapon_atk = 0
                p.weapon_windfury = False
    else:
        attacker.attacks -= 1
        attacker.flags &= ~STEALTH
        dealt = hit(target, attacker.atk)
        if dealt and attacker.flags & FREEZER:
            freeze(target)
        if target.__class__ is Minion:
            back = hit(attacker, target.atk)
            if back and target.flags & FREEZER:
                freeze(attacker)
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
    p.played = 0
    p.hero_attacks = 2 if p.weapon_windfury else 1
    for m in p.board:
        m.sick = False
        m.attacks = 2 if m.flags & WINDFURY else 1
    draw(p)
    for m in p.board:
        if m.start_turn and not m.dead:
            run(g, p, m.start_turn, m, None)
    resolve_deaths(g)


def end_turn(g: Game, p: Player) -> None:
    """End-of-turn triggers, this turn's attack bonuses gone, thaw."""
    for m in list(p.board):
        if m.end_turn and not m.dead:
            run(g, p, m.end_turn, m, None)
    resolve_deaths(g)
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
