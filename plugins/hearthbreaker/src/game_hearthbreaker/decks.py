"""Decks: the genome (a class and 30 cards), random decks, the variation, deck codes, and
each class's starting deck.

Deck rules (the game's): 30 cards, neutral or of the deck's class, at most 2 copies of a
card and 1 of a legendary. Only supported cards (:mod:`.cards`) are ever drawn. A random deck
draws 30 times a card uniformly among those still allowed; the variation, as the paper's,
picks k from a geometric distribution with P(k = 1) = 1/2 (k <= 30) and replaces k cards of
one parent, each by a card drawn uniformly among those the deck may still take (never the
card it replaces, so a replacement always changes the deck).

A genome's size (GAME-MO prefers smaller) is the deck's total mana cost: at equal fitness,
the cheaper deck.

The starting deck of a class (the ME baseline's task: each side evolves against the other
class's starting deck, ``init_tasks = "starting"``, :meth:`Decks.named_genomes`; and the
opponent of ``game hearthbreaker vs-starting``) is the paper's: the reference code's list
of 15 Basic cards per class, two copies of each (:data:`STARTING_DECKS`, written under the names the
reference used). Two rules turn a name into one of our cards (:func:`starting_card`): a card
Blizzard has renamed since 2014 is looked up under its new name (:data:`RENAMED`: Succubus is
Felstalker, EX1_306, the same 2-mana 4/3 Warlock minion that discards a random card); a card the
engine does not support would be replaced by :func:`nearest_supported`: the supported,
non-legendary card of the same type (minion, spell, weapon), of the card's class or neutral,
not already in the deck, nearest in cost, then in attack + health (minions and weapons), ties
broken by name. With the shipped card data every card of the nine decks is supported, so no
card is replaced (a test checks it); the plugin README lists the one renamed card.

Before these decks, ours was built by a rule (two of each supported Basic class card, then
Basic neutral minions filling the curve); it had no reason once the paper's decks were known,
and is gone.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import Any

import attrs
import numpy as np
from game import SearchSpace, Variation

from .cards import CLASSES, Card, Pool, pool

DECK_SIZE = 30


@attrs.frozen
class Deck:
    """A deck: its class and the ids of its 30 cards, sorted."""

    hero: str
    cards: tuple[str, ...]

    @classmethod
    def of(cls, hero: str, cards: Sequence[str]) -> Deck:
        """A deck with its cards in canonical (sorted) order."""
        return cls(hero, tuple(sorted(cards)))


def limit(card: Card) -> int:
    """How many copies of ``card`` a deck may hold."""
    return 1 if card.legendary else 2


def deck_problem(deck: Any, hero: str | None = None, p: Pool | None = None) -> str | None:
    """None when ``deck`` obeys the deck rules (and is of class ``hero``), else why not."""
    p = p or pool()
    if not isinstance(deck, Deck):
        return f"not a deck: {type(deck).__name__}"
    if deck.hero not in CLASSES:
        return f"unknown class {deck.hero!r}"
    if hero is not None and deck.hero != hero:
        return f"a {deck.hero} deck where a {hero} deck is expected"
    if len(deck.cards) != DECK_SIZE:
        return f"{len(deck.cards)} cards instead of {DECK_SIZE}"
    for cid, n in Counter(deck.cards).items():
        card = p.by_id.get(cid)
        if card is None:
            return f"unknown card {cid!r}"
        if not card.supported:
            return f"unsupported card {card.name} ({cid}): {card.reason}"
        if card.cls not in ("neutral", deck.hero):
            return f"{card.name} is a {card.cls} card, not for a {deck.hero} deck"
        if n > limit(card):
            return f"{n} copies of {card.name} (at most {limit(card)})"
    return None


def draw_card(rng: np.random.Generator, allowed: tuple[Card, ...], counts: Counter,
              exclude: str | None = None) -> Card:
    """A card drawn uniformly among those the deck may still take."""
    options = [c for c in allowed if counts[c.id] < limit(c) and c.id != exclude]
    return options[int(rng.integers(len(options)))]


def random_deck(rng: np.random.Generator, hero: str, p: Pool | None = None) -> Deck:
    """A random valid deck of class ``hero``."""
    allowed = (p or pool()).playable(hero)
    counts: Counter = Counter()
    for _ in range(DECK_SIZE):
        counts[draw_card(rng, allowed, counts).id] += 1
    return Deck.of(hero, list(counts.elements()))


def mutate(deck: Deck, rng: np.random.Generator, p: Pool | None = None) -> Deck:
    """``deck`` with k ~ Geometric(1/2) cards replaced by uniformly drawn valid cards."""
    allowed = (p or pool()).playable(deck.hero)
    k = min(int(rng.geometric(0.5)), DECK_SIZE)
    cards = list(deck.cards)
    for _ in range(k):
        i = int(rng.integers(len(cards)))
        out = cards[i]
        counts = Counter(cards)
        counts[out] -= 1
        cards[i] = draw_card(rng, allowed, counts, exclude=out).id
    return Deck.of(deck.hero, cards)


#: The paper's starting decks (the reference code's lists, Hearthbreaker/GAME.py): 15 cards of
#: each class, two copies each, in the reference's order and under its names.
STARTING_DECKS: dict[str, tuple[str, ...]] = {
    "mage": ("Arcane Missiles", "Murloc Raider", "Arcane Explosion", "Bloodfen Raptor",
             "Novice Engineer", "River Crocolisk", "Arcane Intellect", "Raid Leader",
             "Wolfrider", "Fireball", "Oasis Snapjaw", "Polymorph", "Sen'jin Shieldmasta",
             "Nightblade", "Boulderfist Ogre"),
    "hunter": ("Arcane Shot", "Stonetusk Boar", "Timber Wolf", "Tracking", "Bloodfen Raptor",
               "River Crocolisk", "Ironforge Rifleman", "Raid Leader", "Razorfen Hunter",
               "Silverback Patriarch", "Houndmaster", "Multi-Shot", "Oasis Snapjaw",
               "Stormpike Commando", "Core Hound"),
    "druid": ("Innervate", "Claw", "Elven Archer", "Mark of the Wild", "River Crocolisk",
              "Wild Growth", "Healing Touch", "Silverback Patriarch", "Chillwind Yeti",
              "Oasis Snapjaw", "Darkscale Healer", "Nightblade", "Boulderfist Ogre",
              "Lord of the Arena", "Core Hound"),
    "paladin": ("Blessing of Might", "Goldshire Footman", "Hand of Protection",
                "Light's Justice", "Stonetusk Boar", "Holy Light", "Ironforge Rifleman",
                "Raid Leader", "Gnomish Inventor", "Hammer of Wrath", "Stormwind Knight",
                "Nightblade", "Stormpike Commando", "Lord of the Arena", "Stormwind Champion"),
    "priest": ("Elven Archer", "Holy Smite", "Northshire Cleric", "Power Word: Shield",
               "Voodoo Doctor", "Bloodfen Raptor", "Frostwolf Grunt", "Mind Blast",
               "Shadow Word: Pain", "Shattered Sun Cleric", "Silverback Patriarch",
               "Chillwind Yeti", "Sen'jin Shieldmasta", "Gurubashi Berserker", "Core Hound"),
    "rogue": ("Backstab", "Deadly Poison", "Elven Archer", "Goldshire Footman",
              "Sinister Strike", "Bloodfen Raptor", "Novice Engineer", "Sap",
              "Ironforge Rifleman", "Dragonling Mechanic", "Gnomish Inventor",
              "Stormwind Knight", "Assassinate", "Nightblade", "Stormpike Commando"),
    "shaman": ("Ancestral Healing", "Frost Shock", "Stonetusk Boar", "Frostwolf Grunt",
               "Rockbiter Weapon", "Windfury", "Raid Leader", "Wolfrider", "Chillwind Yeti",
               "Hex", "Sen'jin Shieldmasta", "Booty Bay Bodyguard", "Frostwolf Warlord",
               "Boulderfist Ogre", "Reckless Rocketeer"),
    "warlock": ("Murloc Raider", "Voidwalker", "Voodoo Doctor", "Kobold Geomancer",
                "River Crocolisk", "Succubus", "Drain Life", "Shadow Bolt", "Wolfrider",
                "Chillwind Yeti", "Hellfire", "Ogre Magi", "Darkscale Healer",
                "Reckless Rocketeer", "War Golem"),
    "warrior": ("Charge", "Murloc Raider", "Execute", "Frostwolf Grunt", "Heroic Strike",
                "Murloc Tidehunter", "Fiery War Axe", "Razorfen Hunter", "Warsong Commander",
                "Wolfrider", "Dragonling Mechanic", "Sen'jin Shieldmasta",
                "Gurubashi Berserker", "Boulderfist Ogre", "Lord of the Arena"),
}

#: the reference's names of cards that hearthstone-data knows under a later name
RENAMED = {"Succubus": "Felstalker"}  # EX1_306, renamed by Blizzard since 2014


def nearest_supported(card: Card, hero: str, taken: Sequence[str] = (),
                      p: Pool | None = None) -> Card:
    """The supported card that stands in for ``card`` in a ``hero`` deck.

    Among the supported, non-legendary (two copies are wanted) cards of ``card``'s type, of
    ``card``'s class or neutral, playable by ``hero`` and not in ``taken`` (ids): the nearest in
    cost, then in attack + health (0 for spells), ties by name.
    """
    p = p or pool()
    options = [c for c in p.cards if c.supported and not c.legendary and c.kind == card.kind
               and c.cls in (card.cls, "neutral") and c.cls in (hero, "neutral")
               and c.id not in taken and c.id != card.id]
    return min(options, key=lambda c: (abs(c.cost - card.cost),
                                       abs(c.atk - card.atk) + abs(c.health - card.health),
                                       c.name))


def starting_card(name: str, hero: str, taken: Sequence[str] = (),
                  p: Pool | None = None) -> Card:
    """Our card for the reference's card ``name`` in ``hero``'s starting deck: the card of
    that name (or of its new name, :data:`RENAMED`), or its :func:`nearest_supported`."""
    p = p or pool()
    wanted = RENAMED.get(name, name)
    card = next((c for c in p.cards if c.name == wanted and c.cls in ("neutral", hero)), None)
    if card is None:
        raise KeyError(f"no {hero} or neutral card named {wanted!r}")
    return card if card.supported else nearest_supported(card, hero, taken, p)


def starting_deck(hero: str, p: Pool | None = None) -> Deck:
    """The class's starting deck: the paper's 15 cards (:data:`STARTING_DECKS`), two of each."""
    p = p or pool()
    ids: list[str] = []
    for name in STARTING_DECKS[hero]:
        ids.append(starting_card(name, hero, ids, p).id)
    return Deck.of(hero, [cid for cid in ids for _ in range(2)])


# -- deck codes ---------------------------------------------------------------------------------

def to_code(deck: Deck, p: Pool | None = None) -> str:
    """The deck as a Hearthstone deck code (Classic format: these are the launch cards)."""
    from hearthstone.deckstrings import write_deckstring
    from hearthstone.enums import FormatType

    p = p or pool()
    counts = Counter(deck.cards)
    cards = sorted((p.by_id[cid].dbf, n) for cid, n in counts.items())
    return write_deckstring(cards, [p.heroes[deck.hero]["dbf"]], FormatType.FT_CLASSIC)


class DeckCodeError(ValueError):
    """A deck code that cannot be read, or whose deck is not a valid deck of the pool."""


def from_code(code: str, p: Pool | None = None) -> Deck:
    """The deck of a Hearthstone deck code (Classic or Wild versions of the launch cards)."""
    from hearthstone.deckstrings import parse_deckstring

    p = p or pool()
    try:
        cards, heroes, _format, _side = parse_deckstring(code.strip())
    except Exception as exc:  # the parser raises bare ValueErrors, IndexErrors, ...
        raise DeckCodeError(f"not a Hearthstone deck code: {exc}") from None
    # bound the counts before anything is allocated: a code may claim any number of copies
    total = sum(n for _, n in cards)
    if total > DECK_SIZE or len(heroes) > 1:
        what = f"{total} cards" if total > DECK_SIZE else f"{len(heroes)} heroes"
        raise DeckCodeError(f"the deck code lists {what}; a deck holds {DECK_SIZE} cards and "
                            "one hero")
    by_hero = {v["dbf"]: cls for cls, v in p.heroes.items()}
    hero = by_hero.get(heroes[0]) if heroes else None
    ids = []
    for dbf, n in cards:
        card = p.by_dbf.get(dbf)
        if card is None:
            raise DeckCodeError(f"card dbfId {dbf} is not a launch Basic or Classic card")
        ids += [card.id] * n
    if hero is None:  # a hero skin: take the class of the deck's class cards
        classes = {p.by_id[i].cls for i in ids} - {"neutral"}
        if len(classes) != 1:
            raise DeckCodeError(f"cannot tell the deck's class from hero dbfId {heroes}")
        hero = classes.pop()
    deck = Deck.of(hero, ids)
    problem = deck_problem(deck)
    if problem:
        raise DeckCodeError(f"the deck is not valid here: {problem}")
    return deck


# -- the search space and the variation ------------------------------------------------------

def _check_class(name: str, value: Any) -> str:
    if value not in CLASSES:
        raise ValueError(f"domain.{name} must be one of {', '.join(CLASSES)}, got {value!r}")
    return value


class Decks(SearchSpace):
    """Decks of Red's class (``red_class``) and Blue's (``blue_class``)."""

    encoding = "hearthstone-deck"
    phenotype = "hearthstone-deck"

    def __init__(self, red_class: str = "warrior", blue_class: str = "warlock"):
        self.classes = {"red": _check_class("red_class", red_class),
                        "blue": _check_class("blue_class", blue_class)}
        self.pool = pool()

    def sample(self, rng: np.random.Generator, side: str) -> Deck:
        """A random valid deck of ``side``'s class."""
        return random_deck(rng, self.classes[side], self.pool)

    def validate(self, genome: Any, side: str) -> str | None:
        """None, or why ``genome`` is not a valid deck of ``side``."""
        return deck_problem(genome, self.classes[side], self.pool)

    def to_json(self, genome: Deck) -> dict[str, Any]:
        """``{"class": ..., "cards": [30 sorted ids]}``."""
        return {"class": genome.hero, "cards": list(genome.cards)}

    def from_json(self, data: dict[str, Any]) -> Deck:
        """The deck back from :meth:`to_json`'s data."""
        return Deck.of(data["class"], data["cards"])

    def size(self, genome: Deck) -> float:
        """The deck's total mana cost."""
        return float(sum(self.pool.by_id[c].cost for c in genome.cards))

    def named_genomes(self, side: str) -> dict[str, list[Deck]]:
        """``{"starting": [side's class's starting deck]}`` (``init_tasks = "starting"``)."""
        return {"starting": [starting_deck(self.classes[side], self.pool)]}


class Swap(Variation):
    """Replace k ~ Geometric(1/2) cards of one parent by uniformly drawn valid cards."""

    encoding = "hearthstone-deck"
    n_parents = 1

    def vary(self, parents: Sequence[Deck], rng: np.random.Generator, side: str,
             space: SearchSpace) -> Deck:
        """A mutated copy of the first parent."""
        return mutate(parents[0], rng)
