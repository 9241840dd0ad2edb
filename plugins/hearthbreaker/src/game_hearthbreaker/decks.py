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

The starting deck of a class (the ME baseline's only task, and the opponent of
``game hearthbreaker vs-starting``): Blizzard's basic decks are not in hearthstone-data, so
ours is built by a fixed rule from the class's Basic cards (rarity ``FREE``): two copies of
each of its supported Basic class cards, then two copies of supported Basic neutral minions
that fill the mana curve, cheapest first (round-robin over costs 1 to 7, in id order within a
cost) up to 30 cards.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from typing import Any

import attrs
import numpy as np
from game.components import SearchSpace, Variation

from .cards import CLASSES, MINION, Card, Pool, pool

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


def starting_deck(hero: str, p: Pool | None = None) -> Deck:
    """The class's starting deck (see the module docstring for the rule)."""
    p = p or pool()
    own = [c for c in p.cards if c.supported and c.basic and c.cls == hero]
    cards = [c.id for c in own for _ in range(limit(c))][:DECK_SIZE]
    neutral = [c for c in p.cards if c.supported and c.basic and c.cls == "neutral"
               and c.kind == MINION]
    by_cost = {cost: [c for c in neutral if c.cost == cost] for cost in range(1, 8)}
    while len(cards) < DECK_SIZE and any(by_cost.values()):
        for cost in range(1, 8):
            if by_cost[cost] and len(cards) < DECK_SIZE:
                card = by_cost[cost].pop(0)
                cards += [card.id] * min(2, DECK_SIZE - len(cards))
    return Deck.of(hero, cards)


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
