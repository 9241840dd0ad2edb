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
    can_play,
    cost,
    draw,
    end_turn,
    hit,
    play,
    play_game,
    resolve_deaths,
    silence,
    start_turn,
    summon,
    targets,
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


# -- secrets, "whenever" triggers, auras ----------------------------------------------------------

def _secret(g, p, name):
    """``p`` plays the secret ``name`` (mana given), as on its own turn."""
    g.current = p
    p.mana = 10
    p.hand.append(card(name))
    play(g, p, card(name))
    g.current = p.opp


def test_a_secret_is_hidden_until_the_opponent_sets_it_off_once_then_it_is_gone():
    g = make_game(["Chillwind Yeti", "Wisp"], [], cls1="hunter")
    red, blue = g.players
    _secret(g, blue, "Explosive Trap")
    assert blue.secrets == [card("Explosive Trap")] and len(red.board) == 2
    attack(g, red, red.board[0], blue)  # the trap goes off first: the Wisp dies, the Yeti hits
    assert blue.secrets == [] and [m.card.name for m in red.board] == ["Chillwind Yeti"]
    assert red.board[0].hp == 3 and red.hp == 28 and blue.hp == 26
    red.board[0].attacks = 1
    attack(g, red, red.board[0], blue)  # gone: nothing more happens
    assert red.board[0].hp == 3 and blue.hp == 22
    # on its owner's own turn a secret waits
    _secret(g, blue, "Explosive Trap")
    g.current = blue
    blue.weapon_atk, blue.weapon_dur, blue.hero_attacks = 1, 1, 1
    attack(g, blue, blue, red)
    assert blue.secrets == [card("Explosive Trap")]


def test_one_copy_of_a_secret_at_a_time_and_at_most_five():
    g = make_game(cls1="mage")
    blue = g.players[1]
    blue.mana = 10
    blue.hand = [card("Counterspell")]
    g.current = blue
    play(g, blue, card("Counterspell"))
    assert not can_play(blue, card("Counterspell"))
    blue.hand = [card("Counterspell")]
    TradeAgent().play_cards(g, blue)
    assert blue.hand == [card("Counterspell")]  # the agent does not waste a second copy
    for name in ("Ice Barrier", "Mirror Entity", "Vaporize", "Spellbender"):
        blue.mana = 10
        blue.hand.append(card(name))
        TradeAgent().play_cards(g, blue)  # a secret is played by the mana rule like any card
    assert len(blue.secrets) == 5
    blue.secrets.remove(card("Vaporize"))
    assert can_play(blue, card("Vaporize"))
    blue.secrets.append(card("Vaporize"))
    assert not can_play(blue, card("Vaporize"))


def test_counterspell_counters_a_spell_and_snipe_hits_a_played_minion():
    g = make_game([], ["Chillwind Yeti"], cls1="mage")
    red, blue = g.players
    _secret(g, blue, "Counterspell")
    red.mana = 10
    red.hand = [card("Fireball"), card("Fireball")]
    play(g, red, card("Fireball"), blue.board[0])
    assert blue.board[0].hp == 5 and blue.secrets == [] and red.mana == 6  # countered, paid
    play(g, red, card("Fireball"), blue.board[0])
    assert blue.board == []
    g = make_game(cls1="hunter")
    red, blue = g.players
    _secret(g, blue, "Snipe")
    red.mana = 10
    red.hand = [card("Chillwind Yeti"), card("Boulderfist Ogre")]
    play(g, red, card("Chillwind Yeti"))
    play(g, red, card("Boulderfist Ogre"))
    assert [(m.card.name, m.hp) for m in red.board] == [("Chillwind Yeti", 1),
                                                       ("Boulderfist Ogre", 7)]  # once


def test_secrets_that_change_the_attack_target_or_undo_the_attack():
    g = make_game(["Chillwind Yeti"], ["Wisp"], cls1="paladin")
    red, blue = g.players
    _secret(g, blue, "Noble Sacrifice")
    attack(g, red, red.board[0], blue)  # the 2/1 defender takes the blow instead
    assert blue.hp == 30 and red.board[0].hp == 3 and [m.card.name for m in blue.board] == [
        "Wisp"]
    g = make_game(["Chillwind Yeti"], [], cls1="hunter")
    red, blue = g.players
    _secret(g, blue, "Freezing Trap")
    attack(g, red, red.board[0], blue)
    assert red.board == [] and blue.hp == 30
    assert [(c.name, c.cost) for c in red.hand] == [("Chillwind Yeti", 6)]  # costs (2) more
    g = make_game(["Chillwind Yeti"], [], cls1="mage")
    red, blue = g.players
    _secret(g, blue, "Vaporize")
    attack(g, red, red.board[0], blue)
    assert red.board == [] and blue.hp == 30


def test_an_aura_gives_its_bonus_while_its_source_lives():
    g = make_game(["Wisp", "Raid Leader", "Wisp"], ["Wisp"])
    red, blue = g.players
    resolve_deaths(g)  # auras are brought up to date with deaths, after every action
    assert [m.atk for m in red.board] == [2, 2, 2] and blue.board[0].atk == 1
    red.board[1].dead = True
    resolve_deaths(g)
    assert [m.atk for m in red.board] == [1, 1]
    g = make_game(["Wisp", "Wisp", "Dire Wolf Alpha", "Wisp"])
    resolve_deaths(g)
    assert [m.atk for m in g.players[0].board] == [1, 2, 2, 2]  # adjacent only
    g = make_game(["Wisp", "Stormwind Champion"])
    red = g.players[0]
    resolve_deaths(g)
    assert (red.board[0].atk, red.board[0].hp, red.board[0].max_hp) == (2, 2, 2)
    silence(red.board[1])  # a silenced source gives nothing
    resolve_deaths(g)
    assert (red.board[0].atk, red.board[0].hp) == (1, 1) and red.board[0] in red.board


def test_whenever_triggers_fire_once_per_event():
    g = make_game(["Knife Juggler"], [], cls1="mage")
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Murloc Tidehunter")]  # two minions summoned: two knives
    play(g, red, card("Murloc Tidehunter"))
    assert blue.hp == 28
    g = make_game(["Mana Wyrm", "Acolyte of Pain"])
    red = g.players[0]
    red.mana = 10
    red.hand = [card("Arcane Explosion"), card("Arcane Explosion")]
    for _ in range(2):
        play(g, red, card("Arcane Explosion"))
    assert red.board[0].atk == 3  # two spells cast
    g = make_game(["Acolyte of Pain"], ["Wild Pyromancer"])
    red, blue = g.players
    hand = len(red.hand)
    for _ in range(2):
        hit(red.board[0], 1)
    assert len(red.hand) == hand + 2
    g = make_game(["Scavenging Hyena", "River Crocolisk"], ["Chillwind Yeti"])
    red, blue = g.players
    red.board[1].dead = True  # a crocolisk is a beast
    resolve_deaths(g)
    assert (red.board[0].atk, red.board[0].hp) == (4, 3)


def test_cost_changes_auras_own_count_downs_and_one_use_discounts():
    g = make_game(["Sorcerer's Apprentice"], ["Mana Wraith"])
    red, blue = g.players
    assert cost(red, card("Fireball")) == 3 and cost(blue, card("Fireball")) == 4
    assert cost(red, card("Chillwind Yeti")) == 5 == cost(blue, card("Chillwind Yeti"))
    assert cost(red, card("Sea Giant")) == 10 - 2 + 1  # two other minions, a Wraith's (1) more
    red.hp = 20
    assert cost(red, card("Molten Giant")) == 20 - 10 + 1
    g = make_game(cls0="rogue")
    red = g.players[0]
    red.mana = 10
    red.hand = [card("Preparation"), card("Fireball"), card("Fireball")]
    play(g, red, card("Preparation"))
    assert cost(red, card("Fireball")) == 1
    play(g, red, card("Fireball"), g.players[1])
    assert red.mana == 9 and cost(red, card("Fireball")) == 4  # the next spell only
    g = make_game()
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Millhouse Manastorm")]
    play(g, red, card("Millhouse Manastorm"))
    assert cost(blue, card("Fireball")) == 4  # next turn, not this one
    end_turn(g, red)
    start_turn(g, blue)
    assert cost(blue, card("Fireball")) == 0 and cost(blue, card("Chillwind Yeti")) == 4


def test_a_condition_can_replace_a_spells_effect_and_secrets_feed_end_of_turn_triggers():
    g = make_game([], ["Boulderfist Ogre"], cls0="hunter")
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Kill Command"), card("Kill Command")]
    play(g, red, card("Kill Command"), blue.board[0])
    assert blue.board[0].hp == 4
    summon(red, card("River Crocolisk"))  # a beast: 5 damage instead
    play(g, red, card("Kill Command"), blue.board[0])
    assert blue.board == []
    g = make_game(["Ethereal Arcanist"], [], cls0="mage")
    red = g.players[0]
    end_turn(g, red)
    assert red.board[0].atk == 3
    red.secrets.append(card("Ice Barrier"))
    end_turn(g, red)
    assert (red.board[0].atk, red.board[0].hp) == (5, 5)


def test_immune_characters_take_no_damage_and_ice_block_stops_a_fatal_blow():
    g = make_game(["Boulderfist Ogre"], [], cls1="mage")
    red, blue = g.players
    _secret(g, blue, "Ice Block")
    blue.hp = 5
    red.mana = 10
    red.hand = [card("Fireball")]
    play(g, red, card("Fireball"), blue)  # fatal: prevented, and immune for the turn
    assert blue.hp == 5 and blue.secrets == []
    attack(g, red, red.board[0], blue)
    assert blue.hp == 5
    end_turn(g, red)
    start_turn(g, blue)
    hit(blue, 3)  # no longer immune
    assert blue.hp == 2
    g = make_game(["River Crocolisk"], ["Boulderfist Ogre"], cls0="hunter")
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Bestial Wrath")]
    TradeAgent().play_cards(g, red)  # on the beast that can attack
    croc = red.board[0]
    assert croc.atk == 4
    attack(g, red, croc, blue.board[0])
    assert croc.hp == 3 and blue.board[0].hp == 3
    g = make_game([], ["Boulderfist Ogre"], cls0="hunter")
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Gladiator's Longbow")]
    play(g, red, card("Gladiator's Longbow"))
    red.hero_attacks = 1
    attack(g, red, red, blue.board[0])
    assert red.hp == 30 and blue.board[0].hp == 2 and red.weapon_dur == 1


def test_weapon_triggers_poison_tracking_and_a_random_companion():
    g = make_game(["Wisp"], [], cls1="hunter")
    red, blue = g.players
    blue.mana = 10
    blue.hand = [card("Eaglehorn Bow")]
    g.current = blue
    play(g, blue, card("Eaglehorn Bow"))
    _secret(g, blue, "Snake Trap")
    assert blue.weapon_dur == 2
    summon(blue, card("Wisp"))
    attack(g, red, red.board[0], blue.board[0])  # snakes come, the bow grows; the wisps trade
    assert blue.weapon_dur == 3 and len(blue.board) == 3
    g = make_game([], ["Chillwind Yeti"], cls0="paladin")
    red, blue = g.players
    red.hp, red.mana = 20, 10
    red.hand = [card("Truesilver Champion")]
    play(g, red, card("Truesilver Champion"))
    red.hero_attacks = 1
    attack(g, red, red, blue)
    assert red.hp == 22 and blue.hp == 26
    g = make_game(["Emperor Cobra"], ["Boulderfist Ogre"])
    attack(g, g.players[0], g.players[0].board[0], g.players[1].board[0])
    assert g.players[0].board == [] and g.players[1].board == []  # it poisons as it dies
    g = make_game(cls0="hunter")
    red = g.players[0]
    red.max_mana = red.mana = 10
    red.deck = [card("Wisp"), card("Chillwind Yeti"), card("Boulderfist Ogre"), card("Wisp")]
    red.hand = [card("Tracking")]
    play(g, red, card("Tracking"))
    assert red.hand == [card("Boulderfist Ogre")] and red.deck == [card("Wisp")]
    names = set()
    for seed in range(12):
        g = make_game(cls0="hunter", seed=seed)
        red = g.players[0]
        red.mana = 10
        red.hand = [card("Animal Companion")]
        play(g, red, card("Animal Companion"))
        names.add(red.board[0].card.name)
    assert names == {"Huffer", "Leokk", "Misha"}


def test_battlecries_on_tribes_shields_heroes_and_copies():
    g = make_game(["Murloc Raider", "Wisp"], ["Murloc Raider", "Argent Squire"])
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Coldlight Seer"), card("Blood Knight"), card("Mind Control Tech")]
    play(g, red, card("Coldlight Seer"))  # all other murlocs, on both sides
    assert [m.hp for m in red.board] == [3, 1, 3] and blue.board[0].hp == 3
    play(g, red, card("Blood Knight"))
    assert (red.board[-1].atk, red.board[-1].hp) == (6, 6) and not blue.board[1].shield
    play(g, red, card("Mind Control Tech"))  # only 2 enemy minions: nothing
    assert len(blue.board) == 2
    g = make_game(["Lorewalker Cho"], ["Boulderfist Ogre"])
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Fireball"), card("Faceless Manipulator")]
    play(g, red, card("Fireball"), blue)
    assert blue.hand == [card("Fireball")] and red.hand == [card("Faceless Manipulator")]
    play(g, red, card("Faceless Manipulator"), blue.board[0])
    assert [m.card.name for m in red.board] == ["Lorewalker Cho", "Boulderfist Ogre"]
    g = make_game(cls0="warrior")
    red = g.players[0]
    red.mana = 10
    red.hand = [card("Upgrade!"), card("Upgrade!")]
    play(g, red, card("Upgrade!"))
    assert (red.weapon_atk, red.weapon_dur) == (1, 3)
    play(g, red, card("Upgrade!"))
    assert (red.weapon_atk, red.weapon_dur) == (2, 4)


def test_given_deathrattles_devouring_betrayal_and_a_weapon_condition():
    g = make_game(["Chillwind Yeti", "Wisp"], [], cls0="druid")
    red = g.players[0]
    red.mana = 10
    red.hand = [card("Soul of the Forest"), card("Ancestral Spirit")]
    play(g, red, card("Soul of the Forest"))
    play(g, red, card("Ancestral Spirit"), red.board[0])
    red.board[0].dead = True
    resolve_deaths(g)  # the yeti comes back, and a treant with it
    assert sorted(m.card.name for m in red.board) == ["2/2 token", "Chillwind Yeti", "Wisp"]
    g = make_game(["Wisp", "River Crocolisk"], ["Wisp", "Boulderfist Ogre", "Wisp"])
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Void Terror"), card("Betrayal")]
    play(g, red, card("Void Terror"))  # at the right end: it devours the crocolisk only
    assert (red.board[-1].atk, red.board[-1].hp) == (3 + 2, 3 + 3)
    assert [m.card.name for m in red.board] == ["Wisp", "Void Terror"]
    play(g, red, card("Betrayal"), blue.board[1])  # the ogre hits both wisps
    assert [m.card.name for m in blue.board] == ["Boulderfist Ogre"]
    g = make_game(cls0="rogue")
    red = g.players[0]
    red.mana = 10
    red.hand = [card("Southsea Deckhand")]
    play(g, red, card("Southsea Deckhand"))
    assert not red.board[0].can_attack()
    use_power(g, red)  # a dagger: the deckhand has Charge now
    assert red.board[0].can_attack()


def test_shadowform_eye_for_an_eye_corruption_and_demonfire():
    g = make_game(cls0="priest")
    red = g.players[0]
    red.mana = 10
    red.hand = [card("Shadowform"), card("Shadowform")]
    play(g, red, card("Shadowform"))
    assert red.power.name == "Mind Spike" and red.power.target
    play(g, red, card("Shadowform"))
    assert red.power.name == "Mind Shatter"
    use_power(g, red, g.players[1])
    assert g.players[1].hp == 27
    g = make_game(["Chillwind Yeti"], [], cls1="paladin")
    red, blue = g.players
    _secret(g, blue, "Eye for an Eye")
    attack(g, red, red.board[0], blue)
    assert blue.hp == 26 and red.hp == 26 and blue.secrets == []
    g = make_game(["Boulderfist Ogre"], [], cls1="warlock")
    red, blue = g.players
    g.current = blue
    blue.mana = 10
    blue.hand = [card("Corruption")]
    TradeAgent().play_cards(g, blue)
    assert red.board[0].doomed
    end_turn(g, blue)
    start_turn(g, red)
    assert len(red.board) == 1  # it lives through its owner's turn
    end_turn(g, red)
    start_turn(g, blue)
    assert red.board == []
    g = make_game(["Voidwalker"], ["Voidwalker"], cls0="warlock")
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Demonfire"), card("Demonfire")]
    play(g, red, card("Demonfire"), red.board[0])
    play(g, red, card("Demonfire"), blue.board[0])
    assert (red.board[0].atk, red.board[0].hp) == (3, 5) and blue.board[0].hp == 1


def test_conceal_lightspawn_commanding_shout_and_gorehowl():
    g = make_game(["Wisp"], [], cls0="rogue")
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Conceal")]
    play(g, red, card("Conceal"))
    assert red.board[0].flags & 16  # Stealth
    end_turn(g, red)
    start_turn(g, blue)
    assert red.board[0].flags & 16
    end_turn(g, blue)
    start_turn(g, red)
    assert not red.board[0].flags & 16  # gone at the start of its owner's next turn
    g = make_game(["Lightspawn"])
    spawn = g.players[0].board[0]
    hit(spawn, 2)
    resolve_deaths(g)
    assert (spawn.atk, spawn.hp) == (3, 3)
    g = make_game(["Wisp"], ["Chillwind Yeti"], cls0="warrior")
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Commanding Shout"), card("Gorehowl")]
    play(g, red, card("Commanding Shout"))
    attack(g, red, red.board[0], blue.board[0])
    assert red.board[0].hp == 1
    play(g, red, card("Gorehowl"))
    red.hero_attacks = 1
    attack(g, red, red, blue.board[0])
    assert (red.weapon_atk, red.weapon_dur) == (6, 1)


def test_effects_until_the_end_of_the_turn_and_next_turn():
    g = make_game([], ["Chillwind Yeti"], cls0="priest")
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Shadow Madness")]
    madness = card("Shadow Madness")
    assert targets(red, madness.target, madness.cond, True) == []  # attack 4: too strong
    blue.board[0].atk = 3
    assert targets(red, madness.target, madness.cond, True) == blue.board
    play(g, red, card("Shadow Madness"), blue.board[0])
    assert red.board[0].can_attack() and blue.board == []
    end_turn(g, red)
    assert red.board == [] and blue.board[0].owner is blue
    g = make_game(["Wisp"], [], cls0="warlock")
    red = g.players[0]
    red.mana = 10
    red.hand = [card("Power Overwhelming")]
    TradeAgent().play_cards(g, red)
    assert (red.board[0].atk, red.board[0].hp) == (5, 5)
    end_turn(g, red)
    assert red.board == []
    g = make_game(cls0="rogue")
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Wisp"), card("Headcrack")]
    play(g, red, card("Wisp"))
    play(g, red, card("Headcrack"))  # combo: back next turn
    assert blue.hp == 28 and card("Headcrack") not in red.hand
    end_turn(g, red)
    start_turn(g, blue)
    end_turn(g, blue)
    start_turn(g, red)
    assert card("Headcrack") in red.hand
    g = make_game(["Chillwind Yeti"], [], cls0="paladin")
    red = g.players[0]
    red.mana = 10
    red.hand = [card("Blessing of Wisdom")]
    play(g, red, card("Blessing of Wisdom"), red.board[0])
    attack(g, red, red.board[0], g.players[1])
    assert len(red.hand) == 1  # one card drawn by the attack


def test_shadowflame_auchenai_soulpriest_and_a_weapon_combo():
    g = make_game(["Boulderfist Ogre"], ["Chillwind Yeti", "Wisp"], cls0="warlock")
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Shadowflame")]
    TradeAgent().play_cards(g, red)  # the ogre (value 13) would kill 9 + 2 of value: no
    assert len(red.board) == 1 and len(blue.board) == 2
    g = make_game(["Boulderfist Ogre"], ["Chillwind Yeti", "Wisp", "River Crocolisk"],
                  cls0="warlock")
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Shadowflame")]
    TradeAgent().play_cards(g, red)  # 9 + 2 + 5 of value: yes
    assert red.board == [] and blue.board == []
    g = make_game(["Auchenai Soulpriest"], ["Wisp"], cls0="priest")
    red, blue = g.players
    red.mana = 10
    TradeAgent().hero_power(g, red)  # Lesser Heal hurts: it kills the wisp
    assert blue.board == []
    g = make_game(cls0="rogue")
    red, blue = g.players
    red.mana = 10
    red.hand = [card("Perdition's Blade"), card("Perdition's Blade")]
    play(g, red, card("Perdition's Blade"), blue)
    play(g, red, card("Perdition's Blade"), blue)  # combo: 2 instead of 1
    assert blue.hp == 27 and (red.weapon_atk, red.weapon_dur) == (2, 2)


def test_a_card_costs_what_it_cost_in_the_hand():
    g = make_game()
    red = g.players[0]
    red.mana = 10
    red.hand = [card("Mountain Giant")] + [card("Wisp")] * 4  # 12 - 4 other cards
    assert can_play(red, card("Mountain Giant"))
    play(g, red, card("Mountain Giant"))
    assert red.mana == 2
