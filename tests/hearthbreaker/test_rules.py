"""The rules of the game as a player sees them, on small hand-made game states."""

import random

import pytest
from game_hearthbreaker.agents import RandomAgent, TradeAgent
from game_hearthbreaker.cards import CLASSES, hero_power
from game_hearthbreaker.engine import (
    BOARD_LIMIT,
    HAND_LIMIT,
    Game,
    attack,
    draw,
    end_turn,
    play,
    play_game,
    start_turn,
    summon,
    use_power,
)

from .conftest import card, filler, make_game


def test_taunt_blocks_attacks_on_the_hero_and_other_minions():
    g = make_game(["Boulderfist Ogre", "Chillwind Yeti"], ["Goldshire Footman", "Wisp"])
    red, blue = g.players
    TradeAgent().attacks(g, red)
    # the footman (taunt) had to go first; only then could the rest hit anything else
    assert all(m.card.name != "Goldshire Footman" for m in blue.board)
    for seed in range(20):  # a random agent never gets past a Taunt either
        g = make_game(["Wisp"], ["Mogu'shan Warden", "Wisp"], seed=seed)
        RandomAgent().take_turn(g, g.players[0])
        assert g.players[1].hp == 30
        assert len(g.players[1].board) == 2


def test_divine_shield_absorbs_one_hit():
    g = make_game(["Chillwind Yeti"], ["Argent Squire"])
    red, blue = g.players
    squire = blue.board[0]
    attack(g, red, red.board[0], squire)
    assert squire.hp == 1 and not squire.shield and squire in blue.board
    assert red.board[0].hp == 4  # the squire still struck back
    red.board[0].attacks = 1
    attack(g, red, red.board[0], squire)
    assert squire not in blue.board


def test_fatigue_grows_by_one_each_draw_from_an_empty_deck():
    g = make_game()
    red = g.players[0]
    red.deck.clear()
    for expected in (29, 27, 24, 20):
        draw(red)
        assert red.hp == expected
    assert red.fatigue == 4


def test_the_board_holds_seven_minions_and_the_hand_ten_cards():
    g = make_game()
    red = g.players[0]
    for _ in range(9):
        summon(red, card("Wisp"))
    assert len(red.board) == BOARD_LIMIT
    red.mana = 10
    red.hand = [card("Wisp")]
    TradeAgent().play_cards(g, red)
    assert red.hand == [card("Wisp")]  # not playable on a full board
    red.hand = [card("Wisp")] * HAND_LIMIT
    before = len(red.deck)
    draw(red, 2)
    assert len(red.hand) == HAND_LIMIT and len(red.deck) == before - 2  # burnt


def test_charge_attacks_the_turn_it_is_played_other_minions_wait():
    g = make_game()
    red, blue = g.players
    red.mana = red.max_mana = 10
    red.hand = [card("Stonetusk Boar"), card("Chillwind Yeti")]
    play(g, red, card("Stonetusk Boar"))
    play(g, red, card("Chillwind Yeti"))
    boar, yeti = red.board
    assert boar.can_attack() and not yeti.can_attack()
    TradeAgent().attacks(g, red)
    assert blue.hp == 29


def test_the_coin_gives_one_mana_this_turn_to_the_second_player():
    g = Game(filler(), "mage", filler(), "rogue", random.Random(0))
    first, second = g.players
    assert len(first.hand) == 3 and len(second.hand) == 5  # 4 cards and The Coin
    assert not any(c.id == "GAME_005" for c in first.hand)
    coin = next(c for c in second.hand if c.id == "GAME_005")
    start_turn(g, first)
    end_turn(g, first)
    start_turn(g, second)
    assert second.mana == 1
    play(g, second, coin)
    assert second.mana == 2 and coin not in second.hand and second.max_mana == 1
    end_turn(g, second)
    start_turn(g, second)
    assert second.mana == 2  # this turn only: no crystal gained


def test_mana_grows_to_ten_and_overload_locks_crystals_next_turn():
    g = make_game()
    red = g.players[0]
    for turn in range(12):
        start_turn(g, red)
        assert red.max_mana == min(turn + 1, 10)
        end_turn(g, red)
    red.hand = [card("Lightning Bolt")]
    play(g, red, card("Lightning Bolt"), g.players[1])
    end_turn(g, red)
    start_turn(g, red)
    assert red.mana == 9


def test_freeze_costs_the_next_attack():
    g = make_game(["Wisp"], ["Chillwind Yeti"])
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Frostbolt")]
    yeti = blue.board[0]
    play(g, red, card("Frostbolt"), yeti)
    assert yeti.hp == 2 and yeti.frozen
    end_turn(g, red)
    start_turn(g, blue)
    assert not yeti.can_attack()
    end_turn(g, blue)  # thaws at the end of its owner's turn
    start_turn(g, red)
    end_turn(g, red)
    start_turn(g, blue)
    assert yeti.can_attack()


def test_spell_damage_adds_to_spells_and_windfury_attacks_twice():
    g = make_game(["Kobold Geomancer", "Windfury Harpy"], ["Boulderfist Ogre"])
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Fireball")]
    play(g, red, card("Fireball"), blue)
    assert blue.hp == 23  # 6 + 1
    harpy = red.board[1]
    attack(g, red, harpy, blue)
    attack(g, red, harpy, blue)
    assert blue.hp == 15 and not harpy.can_attack()


def test_weapons_lose_durability_and_armour_absorbs_damage_first():
    g = make_game()
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Fiery War Axe")]
    play(g, red, card("Fiery War Axe"))
    blue.armor = 2
    red.hero_attacks = 1
    attack(g, red, red, blue)
    assert (blue.armor, blue.hp, red.weapon_dur) == (0, 29, 1)
    red.hero_attacks = 1
    attack(g, red, red, blue)
    assert blue.hp == 26 and red.weapon_dur == 0 and red.attack == 0


@pytest.mark.parametrize("cls", CLASSES)
def test_every_class_has_a_hero_power_that_does_something(cls):
    g = make_game(["Chillwind Yeti"], ["Chillwind Yeti"], cls0=cls)
    red, blue = g.players
    red.hp = 20
    red.mana = 2
    before = (red.hp, red.armor, blue.hp, len(red.board), len(red.hand), red.attack)
    target = {"mage": blue, "priest": red}.get(cls)
    use_power(g, red, target)
    assert red.mana == 0 and red.power_used
    assert (red.hp, red.armor, blue.hp, len(red.board), len(red.hand), red.attack) != before
    assert hero_power(cls).cost == 2


def test_the_trade_agent_takes_lethal_and_trades_up_otherwise():
    g = make_game(["Boulderfist Ogre", "Chillwind Yeti"], ["Bloodfen Raptor"])
    red, blue = g.players
    blue.hp = 10
    TradeAgent().attacks(g, red)
    assert blue.hp <= 0 and g.over  # 10 damage on board: face, ignoring the raptor
    g = make_game(["Chillwind Yeti"], ["Boulderfist Ogre", "Bloodfen Raptor"])
    red, blue = g.players
    TradeAgent().attacks(g, red)
    assert [m.card.name for m in blue.board] == ["Boulderfist Ogre"]  # the good trade


def test_a_game_ends_at_the_turn_limit_as_a_draw_of_full_health_heroes():
    g = make_game(cls0="warrior", cls1="warrior", max_turns=6)

    class Idle:
        def take_turn(self, g, p):
            pass

    play_game(g, (Idle(), Idle()))
    assert g.turn == 6 and not g.over
    assert [p.hp for p in g.players] == [30, 30]


def test_mana_crystals_never_exceed_ten():
    g = make_game(cls0="druid")
    red = g.players[0]
    red.max_mana = red.mana = 9
    red.hand = [card("Nourish"), card("Wild Growth")]
    play(g, red, card("Nourish"), None, 0)  # Choose One: gain 2 mana crystals
    assert (red.max_mana, red.mana) == (10, 5)  # one full crystal gained, 5 mana spent
    play(g, red, card("Wild Growth"))
    assert red.max_mana == 10
    for _ in range(3):
        end_turn(g, red)
        start_turn(g, red)
        assert red.max_mana == 10 and red.mana == 10
