"""The state of a duel: the game, its two players (heroes) and their minions, all slots
records changed in place (never copied), and the limits of the game."""

from __future__ import annotations

import random

from .cards import Card, hero_power, pool
from .vocabulary import CANT_ATTACK, CHARGE, SHIELD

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
        # dealing is drawing (fatigue included), an action; actions imports this module, so
        # the import waits until a game is made
        from .actions import draw

        draw(a, 3)
        draw(b, 4)
        b.hand.append(pool().coin)
