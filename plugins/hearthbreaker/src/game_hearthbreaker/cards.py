"""The card pool: card records, each parsed once from its text, and the cards made in play.

Every card of ``data/cards.json`` (the 382 launch Basic and Classic cards, see
:mod:`.data_gen`) is parsed once, at import (~10 ms), into a :class:`Card`: a slots record
of numbers and tuples that the engine reads without any lookup. Its text becomes keywords and
effects of the vocabulary of :mod:`.vocabulary` by the phrase rules of :mod:`.parsing`. A card
is *supported* when all of its text is understood; the others are listed, with the first
phrase the parser did not understand, by ``game hearthbreaker cards`` (and in ``CARDS.md``)
and are never drawn into a deck.

Also here: the cards that are not in the pool but come into play (tokens, hero powers, totems,
Animal Companion's beasts, King Mukla's Bananas), cheaper or dearer copies of a card, and
lookups by name and race.

Not in the vocabulary (``CARDS.md`` names each card and phrase): generated cards with text
of their own (Ysera's Dream cards, Gelbin's inventions, the Power Chord cards), doubled
damage and healing (Prophet Velen), an enraged weapon bonus (Spiteful Smith), a hero
replaced (Lord Jaraxxus), a turn timer (Nozdormu).
"""

from __future__ import annotations

import copy
import json
from functools import cache
from pathlib import Path

from . import parsing  # a module, not its names: parsing builds cards of this module too
from .vocabulary import (
    BOUNCE,
    CHOSEN,
    ENEMY_MINION,
    HOSTILE,
    MINION,
    SPELL,
    TEMP_MANA,
    TOTEM,
    WEAPON,
    Unsupported,
)

DATA = Path(__file__).with_name("data") / "cards.json"
CLASSES = ("druid", "hunter", "mage", "paladin", "priest", "rogue", "shaman", "warlock",
           "warrior")
KINDS = {"minion": MINION, "spell": SPELL, "weapon": WEAPON}


def _hostile(effects: tuple, target: int) -> bool:
    """Whether the chosen target of these effects should be an enemy."""
    first = next((e[0] for e in effects if e[1] == CHOSEN), None)
    return first in HOSTILE or (first == BOUNCE and target == ENEMY_MINION)


class Option:
    """One option of a Choose One card: what the agents and the engine read of it."""

    __slots__ = ("effects", "target", "cond", "hostile", "needs_target")

    def __init__(self, effects: tuple, target: int, cond, kind: int):
        self.effects = effects
        self.target, self.cond = target, cond
        self.hostile = _hostile(effects, target)
        self.needs_target = kind == SPELL and target != 0


class Card:
    """One card, as the engine reads it (shared, never copied or changed)."""

    __slots__ = ("id", "dbf", "wild_dbf", "name", "cls", "kind", "rarity", "cost", "atk",
                 "health", "race", "text", "flags", "spell_damage", "overload", "target",
                 "cond", "effects", "combo", "deathrattle", "start_turn", "end_turn",
                 "supported", "reason", "index", "hostile", "needs_target", "legendary",
                 "basic", "enrage", "choices", "secret", "whenever", "aura", "cost_aura",
                 "self_cost")

    def __init__(self, record: dict, index: int):
        self.id: str = record["id"]
        self.dbf: int = record["dbf"]
        self.wild_dbf: int | None = record.get("wild_dbf")
        self.name: str = record["name"]
        self.cls: str = record["class"]
        self.kind: int = KINDS[record["type"]]
        self.rarity: str = record["rarity"]
        self.legendary = self.rarity == "legendary"
        self.basic = self.rarity == "free"
        self.cost: int = record["cost"] or 0
        self.atk: int = record["atk"] or 0
        self.health: int = record["health"] or 0
        self.race: str = record.get("race", "")
        self.text: str = record.get("text", "")
        self.index = index
        self.flags = self.spell_damage = self.overload = self.target = 0
        self.cond: tuple[int, int] | None = None
        self.effects: tuple = ()
        self.combo: tuple | None = None
        self.deathrattle: tuple = ()
        self.start_turn: tuple = ()
        self.end_turn: tuple = ()
        self.enrage: tuple[int, int] | None = None
        self.choices: tuple | None = None
        self.secret: tuple | None = None  # (trigger, effects)
        self.whenever: tuple = ()  # ((event, whose, cond, effects), ...)
        self.aura: tuple | None = None  # (scope, race, atk, hp, flags)
        self.cost_aura: tuple | None = None  # (whose, kind, delta, floor, first of the turn)
        self.self_cost = 0  # PER_MINION, ...: its cost is (1) less per each
        try:
            parsing.parse(self)
        except Unsupported as exc:
            self.supported, self.reason = False, str(exc)
        else:
            self.supported, self.reason = True, ""
        self.hostile = _hostile((*self.effects, *(self.combo or ())), self.target)
        # a spell with a chosen target cannot be cast without one
        self.needs_target = self.kind == SPELL and self.target != 0

    def __repr__(self) -> str:
        return f"Card({self.id!r}, {self.name!r})"


# -- the pool ---------------------------------------------------------------------------------

#: The Coin: given to the player who goes second; not in any deck
COIN = {"id": "GAME_005", "dbf": 1746, "name": "The Coin", "class": "neutral", "type": "spell",
        "rarity": "free", "cost": 0, "atk": 0, "health": 0,
        "text": "Gain 1 Mana Crystal this turn only."}


class Pool:
    """All cards of ``data/cards.json``, parsed; the supported ones are the deck-building pool.

    Attributes:
        cards: every card, in id order.
        by_id: card id -> :class:`Card` (supported or not).
        by_dbf: dbfId (launch or Wild version) -> :class:`Card`.
        heroes: class -> {"id", "dbf"} of its hero card.
        source: where the data came from (the hearthstone-data version).
        coin: The Coin.
    """

    def __init__(self, data: dict):
        self.source: str = data["source"]
        self.heroes: dict[str, dict] = data["heroes"]
        self.cards = [Card(r, i) for i, r in enumerate(data["cards"])]
        self.by_id = {c.id: c for c in self.cards}
        self.by_dbf: dict[int, Card] = {}
        for c in self.cards:
            self.by_dbf[c.dbf] = c
            if c.wild_dbf is not None:
                self.by_dbf.setdefault(c.wild_dbf, c)
        coin = Card(COIN, len(self.cards))
        coin.effects = ((TEMP_MANA, 0, 1, 0, 0),)
        self.coin = coin
        self._playable: dict[str, tuple[Card, ...]] = {}

    @property
    def supported(self) -> list[Card]:
        """The supported cards, in id order."""
        return [c for c in self.cards if c.supported]

    def playable(self, hero_class: str) -> tuple[Card, ...]:
        """The supported cards a deck of ``hero_class`` may hold (neutral and own class)."""
        if hero_class not in self._playable:
            self._playable[hero_class] = tuple(
                c for c in self.cards if c.supported and c.cls in ("neutral", hero_class))
        return self._playable[hero_class]


@cache
def pool() -> Pool:
    """The card pool, loaded and parsed once per process."""
    with open(DATA, encoding="utf-8") as fh:
        return Pool(json.load(fh))


def support_table(p: Pool | None = None) -> str:
    """The card-support table as Markdown (what ``CARDS.md`` holds)."""
    p = p or pool()
    sup = p.supported
    lines = [
        "# Card support",
        "",
        f"Generated by `game hearthbreaker cards --markdown` from {p.source}: the launch "
        "Basic and Classic collectible cards.",
        f"Supported: {len(sup)} of {len(p.cards)} cards.",
        "",
        "| class | supported | of |",
        "|---|---|---|",
    ]
    for cls in ("neutral", *CLASSES):
        n = [c for c in p.cards if c.cls == cls]
        lines.append(f"| {cls} | {sum(c.supported for c in n)} | {len(n)} |")
    for title, cards in (("Supported", sup), ("Unsupported", [c for c in p.cards
                                                               if not c.supported])):
        lines += ["", f"## {title}", "", "| id | name | class | cost | type | text |"
                  + (" not understood |" if title == "Unsupported" else ""),
                  "|---|---|---|---|---|---|" + ("---|" if title == "Unsupported" else "")]
        for c in sorted(cards, key=lambda c: (c.cls, c.cost, c.name)):
            kind = ("minion", "spell", "weapon")[c.kind]
            row = (f"| {c.id} | {c.name} | {c.cls} | {c.cost} | {kind} | "
                   f"{parsing.normalise(c.text).replace('|', '/')} |")
            lines.append(row + (f" {c.reason} |" if title == "Unsupported" else ""))
    return "\n".join(lines) + "\n"


# -- tokens, hero powers, totems ----------------------------------------------------------------

_TOKENS: dict[tuple[int, int, int], Card] = {}


def token(atk: int, hp: int, flags: int = 0) -> Card:
    """A token minion card of these stats and keywords (shared, made once)."""
    key = (atk, hp, flags)
    card = _TOKENS.get(key)
    if card is None:
        card = Card({"id": f"token_{atk}_{hp}_{flags}", "dbf": 0, "name": f"{atk}/{hp} token",
                     "class": "neutral", "type": "minion", "rarity": "free",
                     "cost": (atk + hp) // 2, "atk": atk, "health": hp, "text": ""}, -1)
        card.flags = flags
        _TOKENS[key] = card
    return card


@cache
def shadow_power(n: int) -> Card:
    """Shadowform's hero power: a 2-mana spell, deal ``n`` damage."""
    card = Card({"id": f"power_shadow_{n}", "dbf": 0, "name": "Mind Spike" if n == 2 else
                 "Mind Shatter", "class": "priest", "type": "spell", "rarity": "free",
                 "cost": 2, "atk": 0, "health": 0, "text": f"Deal {n} damage."}, -1)
    assert card.supported, card.reason
    return card


@cache
def bananas() -> Card:
    """King Mukla's Bananas: a 1-mana spell, give a minion +1/+1."""
    card = Card({"id": "bananas", "dbf": 0, "name": "Bananas", "class": "neutral",
                 "type": "spell", "rarity": "free", "cost": 1, "atk": 0, "health": 0,
                 "text": "Give a minion +1/+1."}, -1)
    assert card.supported, card.reason
    return card


@cache
def companions() -> tuple[Card, ...]:
    """Animal Companion's three beasts: Huffer, Leokk, Misha."""
    out = []
    for name, atk, hp, text in (("Huffer", 4, 2, "<b>Charge</b>"),
                                ("Leokk", 2, 4, "Your other minions have +1 Attack."),
                                ("Misha", 4, 4, "<b>Taunt</b>")):
        card = Card({"id": f"companion_{name.lower()}", "dbf": 0, "name": name,
                     "class": "hunter", "type": "minion", "rarity": "free", "cost": 3,
                     "atk": atk, "health": hp, "race": "beast", "text": text}, -1)
        assert card.supported, (name, card.reason)
        out.append(card)
    return tuple(out)


#: each class's basic hero power, as card text the parser reads (Shaman's is special)
HERO_POWERS = {
    "druid": ("Shapeshift", "Give your hero +1 Attack this turn. Gain 1 Armor."),
    "hunter": ("Steady Shot", "Deal 2 damage to the enemy hero."),
    "mage": ("Fireblast", "Deal 1 damage."),
    "paladin": ("Reinforce", "Summon a 1/1 Silver Hand Recruit."),
    "priest": ("Lesser Heal", "Restore 2 Health."),
    "rogue": ("Dagger Mastery", "Equip a 1/2 Dagger."),
    "shaman": ("Totemic Call", ""),
    "warlock": ("Life Tap", "Draw a card. Deal 2 damage to your hero."),
    "warrior": ("Armor Up!", "Gain 2 Armor."),
}


@cache
def hero_power(cls: str) -> Card:
    """``cls``'s hero power as a 2-mana spell card."""
    name, text = HERO_POWERS[cls]
    card = Card({"id": f"power_{cls}", "dbf": 0, "name": name, "class": cls, "type": "spell",
                 "rarity": "free", "cost": 2, "atk": 0, "health": 0, "text": text or "x"}, -1)
    if cls == "shaman":
        card.effects, card.supported, card.reason = ((TOTEM, 0, 0, 0, 0),), True, ""
    assert card.supported, (cls, card.reason)
    return card


@cache
def totems() -> tuple[Card, ...]:
    """The Shaman's basic totems: Healing, Searing, Stoneclaw, Wrath of Air."""
    records = [("healing", 0, 2, "At the end of your turn, restore 1 Health to your minions."),
               ("searing", 1, 1, ""), ("stoneclaw", 0, 2, "<b>Taunt</b>"),
               ("wrath_of_air", 0, 2, "<b>Spell Damage +1</b>")]
    out = []
    for name, atk, hp, text in records:
        card = Card({"id": f"totem_{name}", "dbf": 0, "name": f"{name} totem", "class": "shaman",
                     "type": "minion", "rarity": "free", "cost": 1, "atk": atk, "health": hp,
                     "race": "totem", "text": text}, -1)
        assert card.supported, (name, card.reason)
        out.append(card)
    return tuple(out)


# -- copies and lookups -------------------------------------------------------------------------

_COSTLIER: dict[tuple[str, int, int], Card] = {}


def costlier(card: Card, n: int) -> Card:
    """A copy of ``card`` that costs ``n`` more (``n`` < 0: less; made once per card and ``n``)."""
    key = (card.id, card.cost, n)
    out = _COSTLIER.get(key)
    if out is None:
        out = _COSTLIER[key] = copy.copy(card)
        out.cost = max(0, card.cost + n)
    return out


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
