"""The phrase rules: what card text compiles to, rule by rule and for the whole pool."""

import hashlib
import json
from collections import Counter

import attrs
import pytest
from game_hearthbreaker import cards, parsing
from game_hearthbreaker.cards import Card, pool
from game_hearthbreaker.parsing import _Parse, sentence
from game_hearthbreaker.vocabulary import (
    IMMUNE_ATTACKING,
    AuraScope,
    Event,
    InsteadIf,
    Kind,
    Op,
    Sel,
    Target,
    Trigger,
    Unsupported,
    Whose,
)

RULE_LISTS = ("SENTENCES", "FOLLOW_UPS", "ABOUT_IT", "STATIC")


def plain(x):
    """A parsed value as plain JSON (members as numbers, cards by id)."""
    if isinstance(x, bool) or x is None or isinstance(x, (str, float)):
        return x
    if isinstance(x, int):
        return int(x)
    if isinstance(x, (tuple, list)):
        return [plain(v) for v in x]
    if type(x).__name__ == "Card":
        return x.id
    if type(x).__name__ == "Option":
        return [plain(x.effects), plain(x.target), plain(x.cond), x.hostile, x.needs_target]
    raise TypeError(type(x))


FIELDS = ("kind", "flags", "spell_damage", "overload", "target", "cond", "effects", "combo",
          "deathrattle", "start_turn", "end_turn", "enrage", "choices", "secret", "whenever",
          "aura", "cost_aura", "self_cost", "supported", "reason", "hostile", "needs_target")


def pool_digest(p) -> str:
    """A digest of everything the parser gives every card of pool ``p``."""
    rows = {c.id: [plain(getattr(c, f)) for f in FIELDS] for c in p.cards}
    return hashlib.sha256(json.dumps(rows, sort_keys=True).encode()).hexdigest()[:16]


def make(text, kind="spell", **extra):
    """A fresh card of this text (not in the pool)."""
    record = {"id": "test", "dbf": 0, "name": "Test", "class": "neutral", "type": kind,
              "rarity": "common", "cost": 1, "atk": 1, "health": 1, "text": text, **extra}
    return Card(record, -1)


def test_every_card_of_the_pool_compiles_to_what_it_did_before_the_phrase_table():
    # recorded from the regex chain the rules replaced (commit 7c4cb43); a change to any rule
    # that changes any card changes this. After a deliberate change, check the cards that
    # changed (CARDS.md, test_cards.py) and record the new digest.
    assert pool_digest(pool()) == "df6ee4eea264558b"
    assert len(pool().supported) == 375


def test_hand_checked_cards_compile_to_the_effects_their_text_says():
    by = {c.name: c for c in pool().cards}
    # a follow-up sentence rewrites the one before it
    assert by["Kill Command"].effects == (
        (Op.INSTEAD, Sel.CHOSEN, 5, InsteadIf.BEAST, ((Op.DAMAGE, Sel.CHOSEN, 3, True, 1),)),)
    assert by["Shadowstep"].effects == ((Op.BOUNCE_COST, Sel.CHOSEN, -2, 0, 0),)
    assert by["Power Overwhelming"].effects == (
        (Op.BUFF, Sel.CHOSEN, 4, 4, 0), (Op.DIES_AT_END, Sel.CHOSEN, 0, 0, 0))
    # two sentences folded into one effect
    assert by["Upgrade!"].effects == ((Op.UPGRADE, 0, 1, 1, (1, 3)),)
    # a battlecry without "$": no Spell Damage; one chosen target for both effects
    taskmaster = by["Cruel Taskmaster"]
    assert taskmaster.effects == ((Op.DAMAGE, Sel.CHOSEN, 1, False, 1),
                                  (Op.BUFF, Sel.CHOSEN, 2, 0, 0))
    assert taskmaster.target == Target.ANY_MINION
    # a combo replaces ("instead") the battlecry
    assert by["Perdition's Blade"].combo == ((Op.DAMAGE, Sel.CHOSEN, 2, False, 1),)
    # a secret and a trigger about "it"
    assert by["Snipe"].secret == (Trigger.MINION_PLAYED, ((Op.DAMAGE, Sel.CHOSEN, 4, True, 1),))
    assert by["Knife Juggler"].whenever == (
        (Event.SUMMON, Whose.OWN, None, ((Op.DAMAGE, Sel.RANDOM_ENEMY, 1, False, 1),)),)
    # static text: an aura, a cost aura, a count-down
    assert by["Flametongue Totem"].aura == (AuraScope.ADJACENT, "", 2, 0, 0)
    assert by["Sorcerer's Apprentice"].cost_aura == (Whose.OWN, Kind.SPELL, -1, 0, False)
    assert by["Mountain Giant"].self_cost == 2  # PER_HAND_CARD


def test_a_narrow_phrase_is_tried_before_the_wider_one_that_would_refuse_it():
    s = "deal 1 damage to a minion and give it +2 attack"
    assert sentence(s, _Parse(make(""))) == [(Op.DAMAGE, Sel.CHOSEN, 1, False, 1),
                                             (Op.BUFF, Sel.CHOSEN, 2, 0, 0)]
    names = [r.name for r in parsing.SENTENCES]
    assert names.index("damage_and_attack") < names.index("damage")
    wide = next(r for r in parsing.SENTENCES if r.name == "damage")
    with pytest.raises(Unsupported, match="deal ... damage to a minion and give it"):
        wide.build(wide.pattern.fullmatch(s), _Parse(make("")))


def test_a_sentence_no_rule_knows_makes_the_card_unsupported_with_that_sentence():
    card = make("Deal 2 damage. Swap decks with your opponent.")
    assert not card.supported and card.reason == "'swap decks with your opponent'"
    by = {c.name: c for c in pool().cards}
    assert by["Nozdormu"].reason == "'players only have 15 seconds to take their turns'"


def test_a_weapon_phrase_on_a_minion_is_not_understood():
    weapon = make("Your hero is immune while attacking.", "weapon")
    assert weapon.supported and weapon.flags == IMMUNE_ATTACKING
    minion = make("Your hero is immune while attacking.", "minion")
    assert not minion.supported and minion.reason == "'your hero is immune while attacking'"


def test_rule_names_are_unique_and_every_rule_is_used_by_a_card(monkeypatch):
    # a rule no card reaches is dead (shadowed by an earlier one, or never needed)
    used: Counter = Counter()
    for name in RULE_LISTS:
        rules = getattr(parsing, name)
        assert len({r.name for r in rules}) == len(rules), name

        def counted(rule, where=name):
            def build(*args):
                used[where, rule.name] += 1
                return rule.build(*args)
            return attrs.evolve(rule, build=build)

        monkeypatch.setattr(parsing, name, [counted(r) for r in rules])
    with open(cards.DATA, encoding="utf-8") as fh:
        cards.Pool(json.load(fh))
    for cls, (power, text) in cards.HERO_POWERS.items():
        if text:
            assert make(text, name=power, **{"class": cls}).supported
    unused = [(where, r.name) for where in RULE_LISTS for r in getattr(parsing, where)
              if not used[where, r.name]]
    assert unused == []
    assert used["SENTENCES", "damage"] > 50  # and the counting itself works


def test_the_rule_lists_are_tried_in_order_first_match_wins(monkeypatch):
    # a rule put in front of all others takes the sentence from the one that had it
    early = parsing.Rule("everything", __import__("re").compile(".*"),
                         lambda m, st: [(Op.ARMOR, 0, 9, 0, 0)])
    monkeypatch.setattr(parsing, "SENTENCES", [early, *parsing.SENTENCES])
    assert make("Deal 6 damage.").effects == ((Op.ARMOR, 0, 9, 0, 0),)
