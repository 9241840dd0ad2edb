"""The vocabulary: IntEnums whose numbers are those the card data compiled to before them."""

import pytest
from game_hearthbreaker import vocabulary as v
from game_hearthbreaker.cards import pool
from game_hearthbreaker.vocabulary import Event, Kind, Op, Sel, Target, Trigger


@pytest.mark.parametrize(("enum", "prefix"), v.VOCABULARIES,
                         ids=[enum.__name__ for enum, _ in v.VOCABULARIES])
def test_every_member_has_its_bare_name(enum, prefix):
    # the engine's hot paths and the agents read the bare names: a misordered unpacking would
    # make DAMAGE mean HEAL without any error
    for member in enum:
        bare = getattr(v, prefix + member.name)
        assert bare == member and type(bare) is int


def test_the_numbers_are_those_compiled_card_data_used():
    # hand-checked against the old cards.py: ops were range(101) in this order, selectors and
    # the other vocabularies range(1, n + 1)
    assert [int(op) for op in Op] == list(range(101))
    assert (Op.DAMAGE, Op.HEAL, Op.DRAW, Op.BUFF, Op.ARMOR, Op.TOTEM) == (0, 1, 2, 6, 9, 25)
    assert (Op.INSTEAD, Op.SUMMON_CARD, Op.SACRIFICE) == (64, 89, 100)
    assert [int(s) for s in Sel] == list(range(1, 22))
    assert (Sel.CHOSEN, Sel.ADJACENT, Sel.RANDOM_HURT_FRIEND) == (1, 13, 21)
    assert (Target.ANY_CHAR, Target.HERO) == (1, 6)
    assert (Trigger.HERO_ATTACKED, Trigger.FATAL, Trigger.HERO_DAMAGED) == (1, 10, 11)
    assert (Event.SPELL, Event.DAMAGED, Event.MINION_ATTACKS) == (1, 6, 12)
    assert (Kind.MINION, Kind.SPELL, Kind.WEAPON) == (0, 1, 2)


def test_compiled_cards_hold_the_plain_numbers_and_named_gives_the_members_back():
    by_name = {c.name: c for c in pool().cards}
    (fireball,) = by_name["Fireball"].effects
    assert fireball == (0, 1, 6, True, 1)  # DAMAGE, CHOSEN, $6
    assert type(fireball[0]) is int and type(by_name["Wisp"].kind) is int
    named = repr(v.named(by_name["Fireball"].effects))
    assert named == "((<Op.DAMAGE: 0>, <Sel.CHOSEN: 1>, 6, True, 1),)"
    # effects inside effects are named too; RACE_BUFF's 1 ("your totems") is not a selector
    (kill,) = v.named(by_name["Kill Command"].effects)
    assert kill[0] is Op.INSTEAD and kill[4][0][0] is Op.DAMAGE
    (totems,) = v.named(by_name["Totemic Might"].effects)
    assert totems[0] is Op.RACE_BUFF and type(totems[1]) is int
    assert v.numbers((Op.DAMAGE, (Sel.CHOSEN, "x"), Kind.SPELL)) == (0, (1, "x"), 1)
