"""The op handlers and the selector rules: one per member, nothing silent, each doing its own."""

import hashlib
import inspect
import json

import numpy as np
import pytest
from game_hearthbreaker import cards
from game_hearthbreaker.cards import CLASSES, pool
from game_hearthbreaker.decks import random_deck
from game_hearthbreaker.duel import play_duel
from game_hearthbreaker.effects import HANDLERS
from game_hearthbreaker.engine import play, run, use_power
from game_hearthbreaker.targeting import SELECTORS
from game_hearthbreaker.vocabulary import Op, Sel, UnknownWord

from .conftest import card, make_game


def test_every_op_has_exactly_one_handler_and_the_table_holds_nothing_else():
    assert set(HANDLERS) == set(Op) and len(HANDLERS) == len(Op) == 101
    for op, handler in HANDLERS.items():
        assert callable(handler), op
        doc = inspect.getdoc(handler)
        assert doc and doc.strip(), f"{op!r}: its handler says in one line what a, b, c are"
    # one function per op (an op is never a branch of another's handler)
    assert len({id(h) for h in HANDLERS.values()}) == len(Op)


def test_every_selector_has_exactly_one_rule():
    assert set(SELECTORS) == set(Sel) and len(SELECTORS) == len(Sel) == 21


def _walk(effects, out):
    for e in effects:
        out.append(e)
        for x in e[2:]:
            if isinstance(x, tuple) and x and isinstance(x[0], tuple):
                if len(x[0]) == 5:  # effects (INSTEAD, IF_SECRET, GIVE_DEATHRATTLE, ...)
                    _walk(x, out)
                elif len(x[0]) == 4:  # "whenever" triggers (GIVE_WHENEVER)
                    for trigger in x:
                        _walk(trigger[3], out)


def test_every_effect_of_the_card_data_names_an_op_and_a_selector_the_engine_knows():
    p = pool()
    everything = [*p.cards, p.coin, *(cards.hero_power(c) for c in CLASSES), *cards.totems(),
                  *cards.companions(), cards.bananas()]
    found: list = []
    for c in everything:
        for effects in (c.effects, c.combo or (), c.deathrattle, c.start_turn, c.end_turn,
                        c.secret[1] if c.secret else (),
                        *(o.effects for o in c.choices or ()), *(w[3] for w in c.whenever)):
            _walk(effects, found)
    assert len(found) > 300
    for op, sel, *_ in found:
        assert op in HANDLERS
        # 0: the op names no character (RACE_BUFF's 0 or 1 says whose minions, not whom)
        assert sel == 0 or sel in SELECTORS or op == Op.RACE_BUFF, (op, sel)


def test_an_op_without_a_handler_fails_loudly_never_does_nothing(monkeypatch):
    g = make_game()
    red = g.players[0]
    use_power(g, red)  # Armor Up!
    assert red.armor == 2
    monkeypatch.delitem(HANDLERS, Op.ARMOR)
    red.mana = 2
    with pytest.raises(UnknownWord, match=r"op <Op.ARMOR: 9> has no handler"):
        use_power(g, red)
    with pytest.raises(UnknownWord, match="op 999 has no handler"):
        run(g, red, ((999, 0, 0, 0, 0),), None, None)


def test_a_selector_without_a_rule_fails_loudly():
    g = make_game(["Wisp"], ["Wisp"])
    red = g.players[0]
    with pytest.raises(UnknownWord, match="selector 99 has no rule"):
        run(g, red, ((Op.DAMAGE, 99, 1, False, 1),), None, None)


def _cast(name, red_board=(), blue_board=(), target=None, setup=None):
    """Red plays ``name`` on ``target`` (an index into Blue's board) from an empty hand."""
    g = make_game(red_board, blue_board)
    red, blue = g.players
    if setup:
        setup(g, red, blue)
    c = card(name)
    red.hand.append(c)
    red.mana = 10
    play(g, red, c, blue.board[target] if target is not None else None)
    return g, red, blue


@pytest.mark.parametrize(("spell", "after"), [
    ("Humility", (1, 3, 5)),  # attack to 1
    ("Hunter's Mark", (4, 1, 1)),  # health (and maximum) to 1
    ("Blessed Champion", (8, 3, 5)),  # attack doubled
    ("Divine Spirit", (4, 6, 8)),  # health doubled: the maximum grows by the health
    ("Inner Fire", (3, 3, 5)),  # attack to health
    ("Crazed Alchemist", (3, 4, 4)),  # swapped: the new health is also the maximum
])
def test_each_stat_changer_changes_its_own_stat(spell, after):
    # a damaged Chillwind Yeti: 4 attack, 3 health of 5
    def hurt(g, red, blue):
        blue.board[0].hp = 3

    _, _, blue = _cast(spell, blue_board=["Chillwind Yeti"], target=0, setup=hurt)
    yeti = blue.board[0]
    assert (yeti.atk, yeti.hp, yeti.max_hp) == after


def test_shield_slam_counts_armour_and_savagery_counts_the_heros_attack():
    def both(g, red, blue):
        red.armor, red.hero_temp = 3, 2

    _, _, blue = _cast("Shield Slam", blue_board=["Chillwind Yeti"], target=0, setup=both)
    assert blue.board[0].hp == 5 - 3
    _, _, blue = _cast("Savagery", blue_board=["Chillwind Yeti"], target=0, setup=both)
    assert blue.board[0].hp == 5 - 2


@pytest.mark.parametrize(("spell", "target", "draws"), [
    ("Mortal Coil", 0, 1), ("Mortal Coil", 1, 0),  # 1 damage: the Wisp dies, the Yeti lives
    ("Slam", 0, 0), ("Slam", 1, 1),  # 2 damage, a card if it survives
])
def test_draw_if_it_dies_and_draw_if_it_survives_are_opposites(spell, target, draws):
    _, red, _ = _cast(spell, blue_board=["Wisp", "Chillwind Yeti"], target=target)
    assert len(red.hand) == draws


def test_leeroy_summons_his_whelps_for_the_opponent():
    _, red, blue = _cast("Leeroy Jenkins")
    assert [m.card.name for m in red.board] == ["Leeroy Jenkins"]
    assert [(m.atk, m.hp) for m in blue.board] == [(1, 1), (1, 1)]


def test_growth_per_friend_per_card_in_hand_and_per_card_played():
    _, red, _ = _cast("Frostwolf Warlord", red_board=["Wisp", "Wisp"])
    assert (red.board[-1].atk, red.board[-1].hp) == (4 + 2, 4 + 2)

    def three_in_hand(g, red, blue):
        red.hand.extend([card("Wisp")] * 3)

    _, red, _ = _cast("Twilight Drake", setup=three_in_hand)
    assert (red.board[-1].atk, red.board[-1].hp) == (4, 1 + 3)

    def two_played(g, red, blue):
        red.played = 2

    _, red, _ = _cast("Edwin VanCleef", setup=two_played)
    assert (red.board[-1].atk, red.board[-1].hp) == (2 + 4, 2 + 4)


def duel_digest(n=45):
    """A digest of how ``n`` seeded duels of random decks of every class end."""
    rng = np.random.default_rng(14)
    ends = []
    for i in range(n):
        red, blue = random_deck(rng, CLASSES[i % 9]), random_deck(rng, CLASSES[(i * 2 + 3) % 9])
        g = play_duel(red, blue, 1000 + i, i % 2 == 0)
        ends.append([g.turn] + [[q.hp, q.armor, len(q.board), len(q.hand), len(q.deck)]
                                for q in g.players])
    return hashlib.sha256(json.dumps(ends).encode()).hexdigest()[:16]


def test_seeded_duels_end_as_they_did_before_the_handler_table():
    # recorded from the elif chain the handlers replaced (commit 7c4cb43): the table must
    # play every duel alike. After a deliberate rule change, record the new digest.
    assert duel_digest() == "3f56f8063c4a47f2"
