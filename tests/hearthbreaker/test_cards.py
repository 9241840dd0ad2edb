"""The card pool: its data file, the effect vocabulary, the support table."""

from pathlib import Path

import numpy as np
import pytest
from game_hearthbreaker.agents import RandomAgent, TradeAgent
from game_hearthbreaker.cards import CLASSES, MINION, pool, support_table
from game_hearthbreaker.decks import Deck, random_deck
from game_hearthbreaker.duel import play_duel

ROOT = Path(__file__).resolve().parents[2]


def test_at_least_250_cards_of_every_class_are_supported():
    p = pool()
    assert len(p.cards) == 382 and len(p.supported) >= 250
    for cls in CLASSES:
        own = [c for c in p.supported if c.cls == cls]
        assert len(own) >= 8, cls
    # every secret of the launch cards is in the vocabulary
    secrets = [c for c in p.cards if "secret:" in c.text.lower()]
    assert len(secrets) == 15 and all(c.supported and c.secret for c in secrets)


def test_the_shipped_data_is_what_the_generator_makes_from_hearthstone_data():
    pytest.importorskip("hearthstone_data")
    import json

    from game_hearthbreaker import data_gen

    with open(data_gen.PATH, encoding="utf-8") as fh:
        shipped = json.load(fh)
    fresh = data_gen.generate()
    assert fresh["cards"] == shipped["cards"]
    assert fresh["heroes"] == shipped["heroes"]


def test_cards_md_is_the_current_support_table():
    assert (ROOT / "plugins/hearthbreaker/CARDS.md").read_text() == support_table()


def test_card_text_becomes_the_effects_it_says():
    by_name = {c.name: c for c in pool().cards}
    assert by_name["Chillwind Yeti"].effects == () and by_name["Chillwind Yeti"].flags == 0
    assert by_name["Argent Commander"].flags == 2 | 4  # Charge, Divine Shield
    assert by_name["Al'Akir the Windlord"].flags == 1 | 2 | 4 | 8
    assert by_name["Malygos"].spell_damage == 5
    assert by_name["Lightning Bolt"].overload == 1
    assert by_name["Fireball"].effects == ((0, 1, 6, True, 1),)  # DAMAGE, CHOSEN, $6
    assert by_name["Elven Archer"].effects == ((0, 1, 1, False, 1),)  # battlecry: no $
    assert by_name["Loot Hoarder"].deathrattle == ((2, 0, 1, 0, 0),)  # DRAW 1
    assert by_name["Amani Berserker"].enrage == (3, 0)
    assert len(by_name["Keeper of the Grove"].choices) == 2
    assert by_name["Eviscerate"].combo == ((0, 1, 4, True, 1),)


def test_every_supported_card_can_be_played_without_an_engine_error():
    # decks that hold every supported card of a class, played by random and Trade agents
    p = pool()
    rng = np.random.default_rng(0)
    for cls in CLASSES:
        cards = [c.id for c in p.playable(cls)]
        rng.shuffle(cards)
        for i in range(0, len(cards), 30):
            chunk = (cards[i:i + 30] + cards[:30])[:30]
            deck = Deck.of(cls, chunk)
            other = random_deck(rng, CLASSES[(CLASSES.index(cls) + 4) % 9])
            for seed in range(4):
                agents = (("random", "trade"), ("trade", "random"))[seed % 2]
                g = play_duel(deck, other, seed, seed < 2, agents)
                assert g.over or g.turn == g.max_turns
    assert MINION == 0 and TradeAgent and RandomAgent
