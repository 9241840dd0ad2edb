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
def test_every_class_has_a_valid_starting_deck_of_fifteen_cards_twice(hero):
    deck = starting_deck(hero)
    obeys_the_rules(deck, hero)
    counts = Counter(deck.cards)
    assert len(counts) == 15 and set(counts.values()) == {2}
    assert any(pool().by_id[c].cls == hero for c in deck.cards)
    assert deck_problem(deck, hero) is None


def names(deck):
    by_id = pool().by_id
    return sorted(by_id[c].name for c in deck.cards)


# the paper's starting decks (REFERENCE.md section 8, the reference's H/GAME.py), written out
# here, not read from the module: 15 cards, two copies each
WARLOCK = ["Murloc Raider", "Voidwalker", "Voodoo Doctor", "Kobold Geomancer", "River Crocolisk",
           "Felstalker",  # the reference's "Succubus": the same card (EX1_306), renamed
           "Drain Life", "Shadow Bolt", "Wolfrider", "Chillwind Yeti", "Hellfire", "Ogre Magi",
           "Darkscale Healer", "Reckless Rocketeer", "War Golem"]
PRIEST = ["Elven Archer", "Holy Smite", "Northshire Cleric", "Power Word: Shield",
          "Voodoo Doctor", "Bloodfen Raptor", "Frostwolf Grunt", "Mind Blast",
          "Shadow Word: Pain", "Shattered Sun Cleric", "Silverback Patriarch", "Chillwind Yeti",
          "Sen'jin Shieldmasta", "Gurubashi Berserker", "Core Hound"]
WARRIOR = ["Charge", "Murloc Raider", "Execute", "Frostwolf Grunt", "Heroic Strike",
           "Murloc Tidehunter", "Fiery War Axe", "Razorfen Hunter", "Warsong Commander",
           "Wolfrider", "Dragonling Mechanic", "Sen'jin Shieldmasta", "Gurubashi Berserker",
           "Boulderfist Ogre", "Lord of the Arena"]
MAGE = ["Arcane Missiles", "Murloc Raider", "Arcane Explosion", "Bloodfen Raptor",
        "Novice Engineer", "River Crocolisk", "Arcane Intellect", "Raid Leader", "Wolfrider",
        "Fireball", "Oasis Snapjaw", "Polymorph", "Sen'jin Shieldmasta", "Nightblade",
        "Boulderfist Ogre"]


@pytest.mark.parametrize(("hero", "cards"), [("warlock", WARLOCK), ("priest", PRIEST),
                                             ("warrior", WARRIOR), ("mage", MAGE)])
def test_the_starting_decks_are_the_papers_card_by_card(hero, cards):
    assert names(starting_deck(hero)) == sorted(cards * 2)


def test_no_card_of_the_papers_decks_needed_a_stand_in():
    from game_hearthbreaker.decks import RENAMED, STARTING_DECKS

    p = pool()
    for hero, cards in STARTING_DECKS.items():
        for name in cards:
            card = next(c for c in p.cards if c.name == RENAMED.get(name, name))
            assert card.supported and card.cls in ("neutral", hero), (hero, name)


def test_an_unsupported_card_stands_in_for_the_nearest_supported_one():
    from game_hearthbreaker.decks import nearest_supported

    p = pool()
    card = {c.name: c for c in p.cards}
    # Spiteful Smith, a 5-mana 4/6 neutral minion (unsupported): among the supported
    # non-legendary 5-mana neutral minions, Darkscale Healer (4/5), Fen Creeper (3/6) and
    # Venture Co. Mercenary (4/5) are 1 point of attack + health away; the first by name wins
    smith = card["Spiteful Smith"]
    assert not smith.supported and (smith.cost, smith.atk, smith.health) == (5, 4, 6)
    assert nearest_supported(smith, "mage").name == "Darkscale Healer"
    assert nearest_supported(smith, "mage", taken=[card["Darkscale Healer"].id]).name == (
        "Fen Creeper")
    # Nozdormu, 9 mana 8/8: every other neutral minion of 8 or 9 mana is legendary, so the
    # nearest cost is 10, where Sea Giant (8/8) is the only non-legendary one
    assert nearest_supported(card["Nozdormu"], "mage").name == "Sea Giant"


def test_each_side_is_given_its_own_classs_starting_deck():
    from game.model import BLUE, RED

    space = Decks("warrior", "warlock")
    assert space.named_genomes(RED) == {"starting": [starting_deck("warrior")]}
    assert space.named_genomes(BLUE) == {"starting": [starting_deck("warlock")]}
    assert names(space.named_genomes(BLUE)["starting"][0]) == sorted(WARLOCK * 2)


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
