"""Decks: the deck rules, random decks, the variation, starting decks and deck codes."""

from collections import Counter

import numpy as np
import pytest
from game_hearthbreaker import Deck, Decks, Swap, from_code, starting_deck, to_code
from game_hearthbreaker.cards import CLASSES, pool
from game_hearthbreaker.decks import DeckCodeError, deck_problem, mutate, random_deck
from hypothesis import given, settings
from hypothesis import strategies as st

seeds = st.integers(min_value=0, max_value=2**32 - 1)
classes = st.sampled_from(CLASSES)


def obeys_the_rules(deck, hero):
    p = pool()
    counts = Counter(deck.cards)
    assert len(deck.cards) == 30 and deck.hero == hero
    for cid, n in counts.items():
        c = p.by_id[cid]
        assert c.supported and c.cls in ("neutral", hero)
        assert n <= (1 if c.rarity == "legendary" else 2)


@given(seeds, classes)
@settings(max_examples=60, deadline=None)
def test_random_decks_obey_the_deck_rules(seed, hero):
    deck = random_deck(np.random.default_rng(seed), hero)
    obeys_the_rules(deck, hero)
    assert deck_problem(deck, hero) is None
    assert list(deck.cards) == sorted(deck.cards)


@given(seeds, classes)
@settings(max_examples=60, deadline=None)
def test_variation_keeps_decks_valid_and_changes_them(seed, hero):
    rng = np.random.default_rng(seed)
    deck = random_deck(rng, hero)
    for _ in range(5):
        child = mutate(deck, rng)
        obeys_the_rules(child, hero)
        assert child != deck
        deck = child


def test_the_number_of_replaced_cards_is_geometric_with_half_at_one():
    rng = np.random.default_rng(0)
    space = Decks("mage", "priest")
    changed = []
    for _ in range(600):
        parent = space.sample(rng, "red")
        child = Swap().vary([parent], rng, "red", space)
        changed.append(sum((Counter(parent.cards) - Counter(child.cards)).values()))
    share = np.bincount(changed, minlength=4) / len(changed)
    # a replaced card can come back by chance, so k is an upper bound of the change
    assert 0.44 < share[1] < 0.58 and 0.18 < share[2] < 0.32 and share[0] < 0.02


@pytest.mark.parametrize("hero", CLASSES)
def test_every_class_has_a_valid_starting_deck_of_basic_cards(hero):
    deck = starting_deck(hero)
    obeys_the_rules(deck, hero)
    p = pool()
    assert all(p.by_id[c].rarity == "free" for c in deck.cards)
    assert any(p.by_id[c].cls == hero for c in deck.cards)
    assert Decks(hero, hero).named_genomes("blue") == {"starting": [deck]}


def test_bad_decks_say_why():
    p = pool()
    deck = starting_deck("mage")
    assert deck_problem(deck, "priest") == "a mage deck where a priest deck is expected"
    assert "29 cards" in deck_problem(Deck.of("mage", deck.cards[1:]))
    fireball = next(c.id for c in p.cards if c.name == "Fireball")
    rest = [c for c in deck.cards if c != fireball]
    assert "3 copies of Fireball" in deck_problem(Deck.of("mage", [fireball] * 3 + rest[:27]))
    smite = next(c.id for c in p.cards if c.name == "Holy Smite")
    assert "priest card" in deck_problem(Deck.of("mage", [smite, *deck.cards[1:]]))
    secret = next(c for c in p.cards if c.name == "Nozdormu")
    assert "unsupported card Nozdormu" in deck_problem(Deck.of("mage", [secret.id,
                                                                          *deck.cards[1:]]))
    assert deck_problem([1, 2, 3]) == "not a deck: list"


@given(seeds, classes)
@settings(max_examples=30, deadline=None)
def test_deck_codes_round_trip(seed, hero):
    deck = random_deck(np.random.default_rng(seed), hero)
    code = to_code(deck)
    assert from_code(code) == deck


def test_deck_codes_name_the_hero_and_the_classic_format():
    from hearthstone.deckstrings import parse_deckstring
    from hearthstone.enums import FormatType

    cards, heroes, fmt, _ = parse_deckstring(to_code(starting_deck("warrior")))
    assert heroes == [7] and fmt == FormatType.FT_CLASSIC  # Garrosh Hellscream
    assert sum(n for _, n in cards) == 30


def test_a_wild_deck_code_of_the_same_cards_is_read_too():
    from hearthstone.deckstrings import write_deckstring
    from hearthstone.enums import FormatType

    p = pool()
    deck = starting_deck("warlock")
    wild = [(p.by_id[c].wild_dbf, n) for c, n in Counter(deck.cards).items()]
    code = write_deckstring(wild, [p.heroes["warlock"]["dbf"]], FormatType.FT_WILD)
    assert from_code(code) == deck


def test_bad_deck_codes_are_refused_with_a_reason():
    with pytest.raises(DeckCodeError, match="not a Hearthstone deck code"):
        from_code("hello")
    from hearthstone.deckstrings import write_deckstring
    from hearthstone.enums import FormatType

    with pytest.raises(DeckCodeError, match="not a launch Basic or Classic card"):
        from_code(write_deckstring([(999999, 30)], [7], FormatType.FT_WILD))
    with pytest.raises(DeckCodeError, match="not valid here: 2 cards"):
        from_code(write_deckstring([(401, 2)], [7], FormatType.FT_WILD))


def test_bad_class_names_are_refused():
    with pytest.raises(ValueError, match="domain.red_class must be one of druid, hunter"):
        Decks(red_class="paladinn")
