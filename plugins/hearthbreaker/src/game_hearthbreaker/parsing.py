"""Card text to effects: the phrase rules, tried in order.

A card's text is normalised (:func:`normalise`), cut into its head and its sections
("battlecry:", "deathrattle:", "combo:", "secret:", ...), and each sentence is matched against
a list of :class:`Rule`: a name, a compiled regex that must match the whole sentence, and a
builder that turns the match into what the sentence means. The first rule that matches wins,
so a narrow phrase must come before a wider one that would also match it ("deal $4 damage to
a minion and give it +2 attack" before "deal N damage ..."). Four lists:

- :data:`SENTENCES`: a sentence of effects (a battlecry, a spell, a deathrattle, ...) ->
  effect tuples (``(op, selector, a, b, c)``, :mod:`.vocabulary`);
- :data:`FOLLOW_UPS`: a sentence that changes the effects of the sentences before it ("if you
  control a beast, deal $5 damage instead", "that card costs (2) less");
- :data:`ABOUT_IT`: a secret's or a trigger's text about the event's subject ("destroy it");
- :data:`STATIC`: a sentence of a minion's or weapon's own text outside any section
  (keywords, auras, cost changes, "whenever" triggers, start and end of turn triggers).

A sentence no rule matches makes the card unsupported (:class:`Unsupported`, with the
sentence, which ``CARDS.md`` lists). To teach the parser a phrase, add a rule where it cannot
be shadowed by a wider one; ``tests/hearthbreaker/test_parsing.py`` pins what every card of the
pool compiles to.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import attrs

from . import cards as _cards  # a module, not its names: cards calls parse() of this one
from .vocabulary import (
    BLUNTS,
    CANT_ATTACK,
    CHARGE,
    FREEZER,
    HEAL_HURTS,
    IMMUNE_ATTACKING,
    KEYWORDS,
    POISON,
    SECRETS,
    TAUNT,
    AuraScope,
    Cond,
    Event,
    InsteadIf,
    Kind,
    Op,
    Sel,
    SelfCost,
    Target,
    Trigger,
    Unsupported,
    Whose,
    numbers,
)

if TYPE_CHECKING:
    from .cards import Card


@attrs.frozen
class Rule:
    """One phrase: its name, the regex a whole sentence must match, and what it builds.

    ``build`` takes the match and the parse state (``SENTENCES``: returns effects; the other
    lists say what they take and return); ``kinds``: the card kinds the phrase applies to
    (None: all).
    """

    name: str
    pattern: re.Pattern[str]
    build: Callable[..., Any]
    kinds: frozenset[int] | None = None


def rules(into: list[Rule]) -> Callable:
    """A decorator that appends ``build`` to ``into`` as the rule ``build.__name__``: its
    ``pattern`` a regex, or ``exact`` a phrase matched as it is."""

    def phrase(pattern: str | None = None, *, exact: str | None = None,
               kinds: tuple[int, ...] | None = None) -> Callable:
        regex = re.escape(exact) if exact is not None else pattern
        assert regex is not None

        def add(build: Callable) -> Callable:
            into.append(Rule(build.__name__, re.compile(regex), build,
                             None if kinds is None else frozenset(kinds)))
            return build

        return add

    return phrase


def fixed(into: list[Rule]) -> Callable:
    """A function that appends to ``into`` the rule of a phrase, matched as it is, that always
    means the same effects (the rule is named by its phrase)."""

    def phrase(text: str, *effects: tuple) -> None:
        into.append(Rule(text, re.compile(re.escape(text)), lambda m, st: list(effects)))

    return phrase


# -- normalising, numbers, the parse state ------------------------------------------------------

NUMBERS = {"a": 1, "an": 1, "one": 1, "two": 2, "three": 3, "four": 4}
NUM = r"(\$?\d+|a|an|two|three)"


def normalise(text: str) -> str:
    """Lower case, no markup, no italics, plain spaces and quotes."""
    text = re.sub(r"<i>.*?</i>", "", text, flags=re.S)
    text = re.sub(r"</?b>|\[x\]", "", text)
    text = text.replace("_", " ").replace("\u2019", "'").replace("\u00a0", " ")
    return re.sub(r"\s+", " ", text).strip().lower()


def _n(word: str) -> int:
    return NUMBERS[word] if word in NUMBERS else int(word.lstrip("$#"))


class _Parse:
    """The state of one card's parse: its chosen target kind and condition."""

    def __init__(self, card: Card):
        self.card = card
        self.target = 0
        self.cond: tuple[int, int] | None = None

    def choose(self, kind: int, cond: tuple[int, int] | None = None) -> int:
        if self.target and (self.target, self.cond) != (kind, cond):
            raise Unsupported("two different chosen targets")
        self.target, self.cond = kind, cond
        return Sel.CHOSEN


DAMAGE_TO = {
    "": Target.ANY_CHAR, " to a character": Target.ANY_CHAR, " to a minion": Target.ANY_MINION,
    " to an enemy character": Target.ENEMY_CHAR, " to an enemy": Target.ENEMY_CHAR,
    " to an enemy minion": Target.ENEMY_MINION,
}
GROUPS = {
    "the enemy hero": Sel.ENEMY_HERO, "your hero": Sel.OWN_HERO, "himself": Sel.SELF,
    "this minion": Sel.SELF,
    "all enemy minions": Sel.ENEMY_MINIONS, "all enemies": Sel.ENEMIES, "all minions": Sel.MINIONS,
    "all characters": Sel.CHARACTERS, "all other characters": Sel.OTHER_CHARACTERS,
    "all friendly characters": Sel.FRIENDLY_CHARACTERS, "your minions": Sel.FRIENDLY_MINIONS,
    "your other minions": Sel.OTHER_FRIENDLY_MINIONS, "adjacent minions": Sel.ADJACENT,
    "a random enemy minion": Sel.RANDOM_ENEMY_MINION, "a random enemy": Sel.RANDOM_ENEMY,
    "all other minions": Sel.OTHER_MINIONS, "all other enemies": Sel.OTHER_ENEMIES,
}
A_MINION = {"a minion": Target.ANY_MINION, "a friendly minion": Target.FRIENDLY_MINION,
            "an enemy minion": Target.ENEMY_MINION}
INSTEAD_IF = {"you control a beast": InsteadIf.BEAST,
              "you have 12 or less health": InsteadIf.LOW_HEALTH,
              "it was already frozen": InsteadIf.FROZEN,
              "it's a friendly demon": InsteadIf.FRIENDLY_DEMON}


def _keywords(words: str) -> int:
    flags = 0
    rest = re.sub("|".join(KEYWORDS), "", words)
    if rest.strip(" ,.") and set(rest) - set(" ,.") - set("and"):
        raise Unsupported(f"'{words.strip()}'")
    for word, flag in KEYWORDS.items():
        if word in words:
            flags |= flag
    return flags


def _stats(p: str) -> tuple[int, int]:
    a, h = p.split("/")
    return int(a), int(h)


def _buff(text: str) -> tuple[int, int, int]:
    """``+2/+2``, ``+3 attack``, ``+2 health``, ``taunt``, ``taunt and +2/+2``, ..."""
    atk = hp = flags = 0
    for part in re.split(r"\s+and\s+", text):
        if m := re.fullmatch(r"\+(\d+)/\+(\d+)", part):
            atk, hp = int(m[1]), int(m[2])
        elif m := re.fullmatch(r"\+(\d+) attack", part):
            atk = int(m[1])
        elif m := re.fullmatch(r"\+(\d+) health", part):
            hp = int(m[1])
        elif part in KEYWORDS:
            flags |= KEYWORDS[part]
        else:
            raise Unsupported(f"'give ... {text}'")
    return atk, hp, flags


# -- SENTENCES: a sentence of effects -> effect tuples ------------------------------------------

#: the sentence rules, in the order tried: ``build(match, state) -> [effect, ...]``
SENTENCES: list[Rule] = []
sentence_rule = rules(SENTENCES)
fixed_sentence = fixed(SENTENCES)


@sentence_rule(r"deal (\$?\d+) damage to a minion and give it \+(\d+) attack")
def damage_and_attack(m, st):
    sel = st.choose(Target.ANY_MINION)
    return [(Op.DAMAGE, sel, _n(m[1]), m[1].startswith("$"), 1), (Op.BUFF, sel, int(m[2]), 0, 0)]


@sentence_rule(r"deal (\d+) damage to this minion and summon a (\d+/\d+) [a-z]+")
def damage_self_and_summon(m, st):
    return [(Op.DAMAGE, Sel.SELF, int(m[1]), False, 1), (Op.SUMMON, 0, 1, _stats(m[2]), 0)]


@sentence_rule(r"deal \$(\d+)-\$(\d+) damage to all enemy minions")
def damage_range(m, st):
    return [(Op.DAMAGE_RANGE, Sel.ENEMY_MINIONS, int(m[1]), True, int(m[2]))]


@sentence_rule(r"freeze a minion and the minions next to it, and deal \$(\d+) damage to them")
def freeze_and_damage_three(m, st):
    sel, n = st.choose(Target.ANY_MINION), int(m[1])
    return [(Op.FREEZE, Sel.CHOSEN_ADJACENT, 0, 0, 0), (Op.DAMAGE, Sel.CHOSEN_ADJACENT, n, True, 1),
            (Op.FREEZE, sel, 0, 0, 0), (Op.DAMAGE, sel, n, True, 1)]


@sentence_rule(r"deal \$(\d+) damage to an enemy and \$(\d+) damage to all other enemies")
def damage_one_and_the_others(m, st):
    sel = st.choose(Target.ENEMY_CHAR)
    return [(Op.DAMAGE, Sel.OTHER_ENEMIES, int(m[2]), True, 1),
            (Op.DAMAGE, sel, int(m[1]), True, 1)]


fixed_sentence("all minions lose stealth", (Op.LOSE_STEALTH, 0, 0, 0, 0))


@sentence_rule(r"the next (secret|spell) you (?:play|cast) this turn costs \((\d+)\)( less)?")
def next_costs(m, st):
    what = SECRETS if m[1] == "secret" else Kind.SPELL
    # (COST_MOD, 0, delta, (what, to zero, once), for the opponent's next turn)
    return [(Op.COST_MOD, 0, -int(m[2]) if m[3] else 0, (what, not m[3], True), 0)]


fixed_sentence("enemy spells cost (0) next turn", (Op.COST_MOD, 0, 0, (Kind.SPELL, True, False), 1))


@sentence_rule(r"give a beast \+(\d+) attack and immune this turn")
def beast_attack_and_immune(m, st):
    sel = st.choose(Target.FRIENDLY_MINION, (Cond.RACE, "beast"))
    return [(Op.TEMP_ATK, sel, int(m[1]), 0, 0), (Op.IMMUNE, sel, 0, 0, 0)]


fixed_sentence("look at the top 3 cards of your deck", (Op.TRACK, 0, 3, 0, 0))


@sentence_rule(exact="draw one and discard the others")
def track_keep_one(m, st):
    return []  # done by TRACK


@sentence_rule(exact="summon a random beast companion")
def beast_companion(m, st):
    return [(Op.SUMMON_ONE_OF, 0, 0, 0, _cards.companions())]


@sentence_rule(r"gain \+(\d+) durability")
def durability(m, st):
    return [(Op.WEAPON_BUFF, 0, 0, int(m[1]), 0)]


@sentence_rule(r"give (all other murlocs|your totems) \+(\d+) (attack|health)")
def race_buff(m, st):
    n = int(m[2])
    atk, hp = (n, 0) if m[3] == "attack" else (0, n)
    mine, race = (0, "murloc") if m[1] == "all other murlocs" else (1, "totem")
    return [(Op.RACE_BUFF, mine, atk, hp, race)]


@sentence_rule(exact="destroy a murloc and gain +2/+2")
def eat_a_murloc(m, st):
    return [(Op.DESTROY, st.choose(Target.ANY_MINION, (Cond.RACE, "murloc")), 0, 0, 0),
            (Op.BUFF, Sel.SELF, 2, 2, 0)]


fixed_sentence("gain attack equal to the attack of your weapon",
               (Op.GAIN_WEAPON_ATK, Sel.SELF, 0, 0, 0))


@sentence_rule(r"if your opponent has (\d+) or more minions, take control of one at random")
def steal_if_many(m, st):
    steal = ((Op.STEAL, Sel.RANDOM_ENEMY_MINION, 0, None, 1),)
    return [(Op.IF_ENEMY_MINIONS, 0, int(m[1]), 0, steal)]


@sentence_rule(r"set a hero's remaining health to (\d+)")
def set_hero_health(m, st):
    return [(Op.SET_HERO_HP, st.choose(Target.HERO), int(m[1]), 0, 0)]


@sentence_rule(r"you have a (\d+)% chance to draw an extra card")
def draw_chance(m, st):
    return [(Op.DRAW_CHANCE, 0, int(m[1]), 0, 0)]


fixed_sentence("all minions lose divine shield", (Op.LOSE_SHIELDS, 0, 0, 0, 0))


@sentence_rule(r"gain \+(\d+)/\+(\d+) for each shield lost")
def per_shield(m, st):
    return [(Op.PER_SHIELD, Sel.SELF, int(m[1]), int(m[2]), 0)]


@sentence_rule(r"give your opponent (\d+) bananas")
def bananas(m, st):
    return [(Op.ADD_CARD_OPP, 0, int(m[1]), 0, _cards.bananas())]


@sentence_rule(exact="choose a minion and become a copy of it")
def become_copy(m, st):
    return [(Op.BECOME_COPY, st.choose(Target.ANY_MINION), 0, 0, 0)]


@sentence_rule(r"transform another random minion into a (\d+/\d+) [a-z]+ or a (\d+/\d+) [a-z]+")
def transform_random(m, st):
    return [(Op.TRANSFORM_RANDOM, 0, 0, 0, (_stats(m[1]), _stats(m[2])))]


@sentence_rule(r"give adjacent minions spell damage \+(\d+)")
def adjacent_spell_damage(m, st):
    return [(Op.SPELL_DAMAGE_BUFF, Sel.ADJACENT, int(m[1]), 0, 0)]


fixed_sentence("if you have a weapon, give it +1/+1", (Op.UPGRADE, 0, 1, 1, 0))


@sentence_rule(r"otherwise equip a (\d+/\d+) weapon")
def otherwise_equip(m, st):
    return [(Op.EQUIP, 0, *_stats(m[1]), 0)]  # folded into Op.UPGRADE by effects()


fixed_sentence("swap this minion with a random one in your hand", (Op.SWAP_HAND, Sel.SELF, 0, 0, 0))


@sentence_rule(r"restore ([#\d]+) health to a damaged friendly character")
def heal_hurt_friend(m, st):
    return [(Op.HEAL, Sel.RANDOM_HURT_FRIEND, _n(m[1]), 0, 0)]


@sentence_rule(exact="force an enemy minion to deal its damage to the minions next to it")
def betray(m, st):
    return [(Op.BETRAY, st.choose(Target.ENEMY_MINION), 0, 0, 0)]


fixed_sentence("destroy both adjacent minions and gain their attack and health",
               (Op.DEVOUR_ADJACENT, Sel.SELF, 0, 0, 0))


@sentence_rule(r"give your minions the deathrattle to (.+)")
def give_deathrattle(m, st):
    inner = triggered(m[1], st.card)
    if any(e[1] in (Sel.CHOSEN, Sel.SELF, Sel.ADJACENT) for e in inner):
        raise Unsupported(f"'{m[0]}'")
    return [(Op.GIVE_DEATHRATTLE, Sel.FRIENDLY_MINIONS, 0, 0, inner)]


@sentence_rule(exact="choose a minion")
def choose_a_minion(m, st):
    st.choose(Target.ANY_MINION)  # the next sentence says what happens to it
    return []


@sentence_rule(exact="when that minion is destroyed, return it to the battlefield")
def rebirth(m, st):
    if not st.target:
        raise Unsupported(f"'{m[0]}'")
    return [(Op.GIVE_REBIRTH, Sel.CHOSEN, 0, 0, 0)]


@sentence_rule(r"your hero power becomes 'deal (\d+) damage' if already in shadowform: "
               r"(\d+) damage")
def shadowform(m, st):
    return [(Op.SHADOWFORM, 0, int(m[1]), int(m[2]), 0)]


fixed_sentence("if it dies, summon a random demon", (Op.SUMMON_DEMON_IF_DEAD, 0, 0, 0, 0))


@sentence_rule(exact="choose an enemy minion")
def choose_an_enemy_minion(m, st):
    st.choose(Target.ENEMY_MINION)  # the next sentence says what happens to it
    return []


@sentence_rule(exact="at the start of your turn, destroy it")
def doom(m, st):
    if not st.target:
        raise Unsupported(f"'{m[0]}'")
    return [(Op.DOOM, Sel.CHOSEN, 0, 0, 0)]


fixed_sentence("give your minions stealth until your next turn",
               (Op.CONCEAL, Sel.FRIENDLY_MINIONS, 0, 0, 0))
fixed_sentence("your minions can't be reduced below 1 health this turn", (Op.SHOUT, 0, 0, 0, 0))


@sentence_rule(r"gain control of an enemy minion with (\d+) or less attack until end of turn")
def borrow(m, st):
    return [(Op.BORROW, st.choose(Target.ENEMY_MINION, (Cond.ATK_LE, int(m[1]))), 0, 0, 0)]


@sentence_rule(r"give a friendly minion \+(\d+)/\+(\d+) until end of turn")
def buff_then_die(m, st):
    sel = st.choose(Target.FRIENDLY_MINION)
    return [(Op.BUFF, sel, int(m[1]), int(m[2]), 0), (Op.DIES_AT_END, sel, 0, 0, 0)]


@sentence_rule(exact="return this to your hand next turn")
def return_next_turn(m, st):
    return [(Op.RETURN_NEXT_TURN, 0, 0, 0, st.card)]


@sentence_rule(exact="whenever it attacks, draw a card")
def give_draw_on_attack(m, st):
    if not st.target:
        raise Unsupported(f"'{m[0]}'")
    return [(Op.GIVE_WHENEVER, Sel.CHOSEN, 0, 0,
             ((Event.MINION_ATTACKS, Whose.ITSELF, None, ((Op.DRAW, 0, 1, 0, 0),)),))]


@sentence_rule(exact="destroy a friendly minion and deal its attack damage to all enemy minions")
def sacrifice(m, st):
    return [(Op.SACRIFICE, st.choose(Target.FRIENDLY_MINION), 0, True, Sel.ENEMY_MINIONS)]


fixed_sentence("destroy all enemy secrets", (Op.DESTROY_SECRETS, 0, 0, 0, 0))


@sentence_rule(r"gain \+(\d+)/\+(\d+)")
def gain_stats(m, st):
    return [(Op.BUFF, Sel.SELF, int(m[1]), int(m[2]), 0)]


@sentence_rule(r"gain \+(\d+) attack( this turn)?")
def gain_attack(m, st):
    return [(Op.TEMP_ATK if m[2] else Op.BUFF, Sel.SELF, int(m[1]), 0, 0)]


@sentence_rule(r"add an? '([a-z ]+)' spell to your hand")
def add_named_card(m, st):
    return [(Op.ADD_CARD, 0, 1, 0, m[1])]


fixed_sentence("destroy all other minions and discard your hand",
               (Op.DESTROY, Sel.OTHER_MINIONS, 0, 0, 0), (Op.DISCARD_HAND, 0, 0, 0, 0))
fixed_sentence("destroy your opponent's weapon and draw cards equal to its durability",
               (Op.WEAPON_DESTROY, 0, 1, 0, 0))
fixed_sentence("remove 1 durability from your opponent's weapon", (Op.OPP_WEAPON_DUR, 0, 1, 0, 0))


@sentence_rule(exact="deal damage equal to your hero's attack to a minion")
def damage_hero_attack(m, st):
    return [(Op.DAMAGE_HERO_ATK, st.choose(Target.ANY_MINION), 0, 0, 0)]


@sentence_rule(exact="deal 1 damage to a minion for each armor you have")
def damage_armor(m, st):
    return [(Op.DAMAGE_ARMOR, st.choose(Target.ANY_MINION), 0, 0, 0)]


fixed_sentence("destroy your weapon and deal its damage to all enemies",
               (Op.BLADE_FLURRY, 0, 0, 0, 0))


@sentence_rule(exact="draw a card and deal damage equal to its cost")
def damage_drawn_cost(m, st):
    return [(Op.DAMAGE_DRAWN_COST, st.choose(Target.ANY_CHAR), 0, 0, 0)]


fixed_sentence("draw a card for each damaged friendly character", (Op.DRAW_PER_DAMAGED, 0, 0, 0, 0))


@sentence_rule(r"gain \+(\d+)/\+(\d+) for each card played earlier this turn")
def per_played(m, st):
    return [(Op.PER_PLAYED, Sel.SELF, int(m[1]), int(m[2]), 0)]


@sentence_rule(rf"deal {NUM} damage( to .+?)?( and freeze (?:it|them))?")
def damage(m, st):
    amount, to, freeze = m[1], m[2] or "", m[3]
    spell = amount.startswith("$")
    n = _n(amount)
    if to in DAMAGE_TO:
        sel = st.choose(DAMAGE_TO[to])
    elif re.fullmatch(r" to (two|2) random enemy minions", to):
        return [(Op.DAMAGE, Sel.RANDOM_ENEMY_MINION, n, spell, 2)]
    elif to[4:] in GROUPS:
        sel = GROUPS[to[4:]]
    elif to == " to an undamaged minion":
        sel = st.choose(Target.ANY_MINION, (Cond.UNDAMAGED, 0))
    elif rm := re.fullmatch(r" to a minion and \$(\d+) damage to adjacent ones", to):
        sel = st.choose(Target.ANY_MINION)
        return [(Op.DAMAGE, Sel.CHOSEN_ADJACENT, int(rm[1]), True, 1),
                (Op.DAMAGE, sel, n, spell, 1)]
    else:
        raise Unsupported(f"'deal ... damage{to}'")
    out = [(Op.DAMAGE, sel, n, spell, 1)]
    if freeze:
        out.insert(0, (Op.FREEZE, sel, 0, 0, 0))  # freeze first: a dead target needs none
    return out


@sentence_rule(r"deal (\$?\d+) damage randomly split (?:among|between) "
               r"(all enemy characters|all other characters)")
def split_damage(m, st):
    sel = Sel.ENEMIES if m[2] == "all enemy characters" else Sel.OTHER_CHARACTERS
    return [(Op.SPLIT, sel, _n(m[1]), m[1].startswith("$"), 0)]


@sentence_rule(r"restore ([#\d]+) health( to .+)?")
def heal(m, st):
    n, to = _n(m[1]), m[2] or ""
    if to in ("", " to a character"):
        return [(Op.HEAL, st.choose(Target.ANY_CHAR), n, 0, 0)]
    if to[4:] in GROUPS:
        return [(Op.HEAL, GROUPS[to[4:]], n, 0, 0)]
    if to == " to all minions":
        return [(Op.HEAL, Sel.MINIONS, n, 0, 0)]
    raise Unsupported(f"'restore ... health{to}'")


@sentence_rule(exact="restore a minion to full health and give it taunt")
def full_heal_and_taunt(m, st):
    sel = st.choose(Target.ANY_MINION)
    return [(Op.FULL_HEAL, sel, 0, 0, 0), (Op.BUFF, sel, 0, 0, TAUNT)]


@sentence_rule(r"draw (a card|(\d+|two|three|four) cards)")
def draw(m, st):
    return [(Op.DRAW, 0, 1 if m[1] == "a card" else _n(m[2]), 0, 0)]


@sentence_rule(r"(each player|your opponent) draws (\d+) cards")
def others_draw(m, st):
    n = int(m[2])
    return [(Op.DRAW_OPP, 0, n, 0, 0)] + ([(Op.DRAW, 0, n, 0, 0)] if m[1] == "each player" else [])


@sentence_rule(r"draw (a|2) (pirate|demon)s? from your deck")
def draw_race(m, st):
    return [(Op.DRAW_RACE, 0, _n(m[1]), 0, m[2])]


@sentence_rule(r"if it (dies|survives), draw a card")
def draw_if(m, st):
    return [(Op.DRAW_IF_DEAD if m[1] == "dies" else Op.DRAW_IF_ALIVE, 0, 0, 0, 0)]


fixed_sentence("draw cards until you have as many in hand as your opponent",
               (Op.HAND_UP_TO, 0, 0, 0, 0))


@sentence_rule(rf"summon {NUM} (\d+/\d+) [a-z' ]+?( with (taunt|charge))?( for your opponent)?")
def summon(m, st):
    atk, hp = _stats(m[2])
    flags = KEYWORDS[m[4]] if m[4] else 0
    return [(Op.SUMMON_OPP if m[5] else Op.SUMMON, 0, _n(m[1]), (atk, hp), flags)]


@sentence_rule(r"for each enemy minion, summon a (\d+/\d+) [a-z]+ with charge")
def summon_per_enemy(m, st):
    return [(Op.SUMMON_PER_ENEMY, 0, 0, _stats(m[1]), CHARGE)]


@sentence_rule(r"summon (\d+/\d+) [a-z]+ until your side of the battlefield is full")
def summon_fill(m, st):
    return [(Op.SUMMON_FILL, 0, 0, _stats(m[1]), 0)]


@sentence_rule(r"give your hero \+(\d+) attack this turn")
def hero_attack(m, st):
    return [(Op.HERO_ATK, 0, int(m[1]), 0, 0)]


@sentence_rule(r"give your characters \+(\d+) attack this turn")
def characters_attack(m, st):
    return [(Op.TEMP_ATK, Sel.FRIENDLY_MINIONS, int(m[1]), 0, 0), (Op.HERO_ATK, 0, int(m[1]), 0, 0)]


@sentence_rule(r"give (a minion|a friendly minion|a friendly character|your minions) "
               r"\+(\d+) attack this turn")
def attack_this_turn(m, st):
    if m[1] == "your minions":
        sel = Sel.FRIENDLY_MINIONS
    else:  # "a friendly character": a friendly minion (the hero option is not taken)
        sel = st.choose(A_MINION.get(m[1], Target.FRIENDLY_MINION))
    return [(Op.TEMP_ATK, sel, int(m[2]), 0, 0)]


@sentence_rule(r"give (another random friendly minion|a damaged minion) (.+)")
def buff_random_or_damaged(m, st):
    atk, hp, flags = _buff(m[2])
    if m[1] == "a damaged minion":
        return [(Op.BUFF, st.choose(Target.ANY_MINION, (Cond.DAMAGED, 0)), atk, hp, flags)]
    return [(Op.BUFF, Sel.RANDOM_OTHER_FRIEND, atk, hp, flags)]


@sentence_rule(r"give your (totems|other minions|minions) (.+)")
def buff_group(m, st):
    atk, hp, flags = _buff(m[2])
    if m[1] == "totems":
        raise Unsupported(f"'{m[0]}'")
    return [(Op.BUFF, GROUPS["your " + m[1]], atk, hp, flags)]


@sentence_rule(r"give (a minion|a friendly minion|a friendly beast|adjacent minions) (.+)")
def buff(m, st):
    atk, hp, flags = _buff(m[2])
    if m[1] in A_MINION:
        sel = st.choose(A_MINION[m[1]])
    elif m[1] == "a friendly beast":
        sel = st.choose(Target.FRIENDLY_MINION, (Cond.RACE, "beast"))
    else:
        sel = GROUPS[m[1]]
    return [(Op.BUFF, sel, atk, hp, flags)]


@sentence_rule(r"gain \+(\d+)/\+(\d+) for each other friendly minion on the battlefield")
def per_friend(m, st):
    return [(Op.PER_FRIEND, Sel.SELF, int(m[1]), int(m[2]), 0)]


@sentence_rule(r"gain \+(\d+) health for each card in your hand")
def per_card_in_hand(m, st):
    return [(Op.PER_CARD, Sel.SELF, 0, int(m[1]), 0)]


@sentence_rule(r"gain (\d+) armor")
def armor(m, st):
    return [(Op.ARMOR, 0, int(m[1]), 0, 0)]


@sentence_rule(r"destroy (a minion|an enemy minion|a random enemy minion|all minions|"
               r"a damaged enemy minion|an enemy minion with taunt|"
               r"a minion with (\d+) or (less|more) attack|"
               r"a random enemy minion with (\d+) or less attack|all minions except one|a demon)")
def destroy(m, st):
    what = m[1]
    if what == "all minions":
        return [(Op.DESTROY, Sel.MINIONS, 0, 0, 0)]
    if what == "all minions except one":
        return [(Op.DESTROY_ALL_BUT_ONE, 0, 0, 0, 0)]
    if what == "a random enemy minion":
        return [(Op.DESTROY, Sel.RANDOM_ENEMY_MINION, 0, 0, 1)]
    if what == "a demon":
        return [(Op.DESTROY_RACE, st.choose(Target.FRIENDLY_MINION, (Cond.RACE, "demon")), 0, 0, 0)]
    if m[4]:
        return [(Op.DESTROY, Sel.RANDOM_ENEMY_MINION, 0, (Cond.ATK_LE, int(m[4])), 1)]
    if m[2]:
        cond = (Cond.ATK_LE if m[3] == "less" else Cond.ATK_GE, int(m[2]))
        return [(Op.DESTROY, st.choose(Target.ANY_MINION, cond), 0, 0, 0)]
    kind, cond = {"a minion": (Target.ANY_MINION, None),
                  "an enemy minion": (Target.ENEMY_MINION, None),
                  "a damaged enemy minion": (Target.ENEMY_MINION, (Cond.DAMAGED, 0)),
                  "an enemy minion with taunt": (Target.ENEMY_MINION, (Cond.TAUNTED, 0))}[what]
    return [(Op.DESTROY, st.choose(kind, cond), 0, 0, 0)]


fixed_sentence("destroy one of your mana crystals", (Op.LOSE_CRYSTAL, 0, 1, 0, 0))


@sentence_rule(r"freeze (a character|a minion|an enemy|all enemy minions)")
def freeze(m, st):
    if m[1] == "all enemy minions":
        return [(Op.FREEZE, Sel.ENEMY_MINIONS, 0, 0, 0)]
    kind = {"a character": Target.ANY_CHAR, "a minion": Target.ANY_MINION,
            "an enemy": Target.ENEMY_CHAR}[m[1]]
    return [(Op.FREEZE, st.choose(kind), 0, 0, 0)]


@sentence_rule(r"silence (a minion|all enemy minions)(, then deal (\$\d+) damage to it)?")
def silence(m, st):
    if m[1] == "all enemy minions":
        return [(Op.SILENCE, Sel.ENEMY_MINIONS, 0, 0, 0)]
    sel = st.choose(Target.ANY_MINION)
    out = [(Op.SILENCE, sel, 0, 0, 0)]
    return out + ([(Op.DAMAGE, sel, _n(m[3]), True, 1)] if m[2] else [])


@sentence_rule(r"(take|gain) control of (an enemy minion|a random enemy minion)"
               r"( that has (\d+) or less attack)?")
def steal(m, st):
    cond = (Cond.ATK_LE, int(m[4])) if m[3] else None
    if m[2] == "a random enemy minion":
        return [(Op.STEAL, Sel.RANDOM_ENEMY_MINION, 0, cond, 1)]
    return [(Op.STEAL, st.choose(Target.ENEMY_MINION, cond), 0, 0, 0)]


@sentence_rule(r"return (a friendly minion(?: from the battlefield)? to your hand|"
               r"an enemy minion to your opponent's hand|"
               r"a minion to its owner's hand|all minions to their owner's hand)")
def bounce(m, st):
    if m[1].startswith("all"):
        return [(Op.BOUNCE, Sel.MINIONS, 0, 0, 0)]
    kind = {"a": Target.ANY_MINION, "an": Target.ENEMY_MINION}[m[1].split()[0]]
    if "friendly" in m[1]:
        kind = Target.FRIENDLY_MINION
    return [(Op.BOUNCE, st.choose(kind), 0, 0, 0)]


@sentence_rule(r"equip an? (\d+/\d+)(?: weapon| [a-z' ]+)")
def equip(m, st):
    atk, dur = _stats(m[1])
    return [(Op.EQUIP, 0, atk, dur, 0)]


fixed_sentence("gain an empty mana crystal", (Op.CRYSTAL, 0, 1, 0, 0))


@sentence_rule(r"gain (\d+) mana crystals this turn only")
def temporary_mana(m, st):
    return [(Op.TEMP_MANA, 0, int(m[1]), 0, 0)]


@sentence_rule(r"gain (\d+) mana crystals")
def full_crystals(m, st):
    return [(Op.CRYSTAL, 0, int(m[1]), 0, 1)]


fixed_sentence("give your opponent a mana crystal", (Op.OPP_CRYSTAL, 0, 1, 0, 0))
fixed_sentence("destroy your opponent's weapon", (Op.WEAPON_DESTROY, 0, 0, 0, 0))


@sentence_rule(r"give your weapon \+(\d+)(?: attack|/\+(\d+))")
def weapon_buff(m, st):
    return [(Op.WEAPON_BUFF, 0, int(m[1]), int(m[2] or 0), 0)]


@sentence_rule(r"transform a minion into a (\d+/\d+) [a-z ]+?( with taunt)?")
def transform(m, st):
    atk, hp = _stats(m[1])
    return [(Op.TRANSFORM, st.choose(Target.ANY_MINION), atk, hp, TAUNT if m[2] else 0)]


@sentence_rule(r"change (a|an enemy) minion's (attack|health) to (\d+)")
def set_stat(m, st):
    sel = st.choose(Target.ANY_MINION if m[1] == "a" else Target.ENEMY_MINION)
    return [(Op.SET_ATK if m[2] == "attack" else Op.SET_HP, sel, int(m[3]), 0, 0)]


fixed_sentence("change the health of all minions to 1", (Op.SET_HP, Sel.MINIONS, 1, 0, 0))


@sentence_rule(exact="change a minion's attack to be equal to its health")
def attack_to_health(m, st):
    return [(Op.ATK_TO_HP, st.choose(Target.ANY_MINION), 0, 0, 0)]


@sentence_rule(exact="swap the attack and health of a minion")
def swap_stats(m, st):
    return [(Op.SWAP, st.choose(Target.ANY_MINION), 0, 0, 0)]


@sentence_rule(r"double a minion's (attack|health)")
def double(m, st):
    op = Op.DOUBLE_ATK if m[1] == "attack" else Op.DOUBLE_HP
    return [(op, st.choose(Target.ANY_MINION), 0, 0, 0)]


@sentence_rule(r"discard (a|two) random cards?")
def discard(m, st):
    return [(Op.DISCARD, 0, _n(m[1]), 0, 0)]


fixed_sentence("put a copy of a random card in your opponent's hand into your hand",
               (Op.COPY_HAND, 0, 1, 0, 0))
fixed_sentence("copy 2 cards in your opponent's deck and add them to your hand",
               (Op.COPY_DECK, 0, 2, 0, 0))


@sentence_rule(exact="put a copy of a random minion from your opponent's deck into the "
                     "battlefield")
def copy_minion_from_deck(m, st):
    return [(Op.COPY_DECK_MINION, 0, 0, 0, 0)]


def sentence(s: str, st: _Parse) -> list[tuple]:
    """The effects of one sentence (no final full stop): the first of :data:`SENTENCES`
    that matches it."""
    for rule in SENTENCES:
        m = rule.pattern.fullmatch(s)
        if m is not None:
            return rule.build(m, st)
    raise Unsupported(f"'{s}'")


# -- FOLLOW_UPS: a sentence that changes the sentences before it --------------------------------

#: ``build(match, state, effects so far) -> the new effects so far``, tried before SENTENCES
FOLLOW_UPS: list[Rule] = []
follow_up = rules(FOLLOW_UPS)


def _all_chosen(out: list[tuple], s: str) -> None:
    if not out or any(e[1] != Sel.CHOSEN for e in out):
        raise Unsupported(f"'{s}'")


@follow_up(r"if ([a-z0-9' ]+), deal (\$\d+)(?: damage)? instead")
def damage_instead(m, st, out):
    # the sentence before, or this damage when the condition holds (on its target)
    if m[1] not in INSTEAD_IF:
        raise Unsupported(f"'{m[0]}'")
    _all_chosen(out, m[0])
    return [(Op.INSTEAD, Sel.CHOSEN, _n(m[2]), INSTEAD_IF[m[1]], tuple(out))]


@follow_up(r"if (it's a friendly demon), give it \+(\d+)/\+(\d+) instead")
def buff_instead(m, st, out):
    _all_chosen(out, m[0])
    buff = ((Op.BUFF, Sel.CHOSEN, int(m[2]), int(m[3]), 0),)
    return [(Op.INSTEAD, Sel.CHOSEN, buff, INSTEAD_IF[m[1]], tuple(out))]


@follow_up(r"(?:that card|it) costs \((\d+)\) less")
def cheaper(m, st, out):
    # the card just drawn, or the minion just returned to the hand
    if out == [(Op.DRAW, 0, 1, 0, 0)]:
        return [(Op.DRAW_CHEAPER, 0, int(m[1]), 0, 0)]
    if len(out) == 1 and out[0][0] == Op.BOUNCE and out[0][1] == Sel.CHOSEN:
        return [(Op.BOUNCE_COST, Sel.CHOSEN, -int(m[1]), 0, 0)]
    raise Unsupported(f"'{m[0]}'")


@follow_up(r"then, it dies|horribly")
def dies_at_end_said(m, st, out):
    if not (out and out[-1][0] == Op.DIES_AT_END):
        return None  # not after Power Overwhelming: an ordinary sentence
    return out  # said by Op.DIES_AT_END (Power Overwhelming)


def effects(text: str, st: _Parse) -> tuple:
    """The effects of a run of sentences."""
    out: list[tuple] = []
    for s in re.split(r"\.\s*", text.strip().rstrip(".")):
        s = s.strip()
        if not s:
            continue
        for rule in FOLLOW_UPS:
            m = rule.pattern.fullmatch(s)
            if m is not None:
                new = rule.build(m, st, out)
                if new is not None:
                    out = new
                    break
        else:
            out.extend(sentence(s, st))
            if len(out) >= 2 and out[-2][0] == Op.UPGRADE and out[-1][0] == Op.EQUIP:
                # "if you have a weapon, give it +1/+1. otherwise equip a 1/3 weapon"
                out[-2:] = [(Op.UPGRADE, 0, out[-2][2], out[-2][3], out[-1][2:4])]
    return tuple(out)


# -- ABOUT_IT: a secret's or a trigger's text about the event's subject -------------------------

#: phrases about "it", the event's subject (Sel.CHOSEN when the effects run)
IT = {
    "give it charge": ((Op.BUFF, Sel.CHOSEN, 0, 0, CHARGE),),
    "destroy it": ((Op.DESTROY, Sel.CHOSEN, 0, 0, 0),),
    "summon a copy of it": ((Op.COPY_MINION, Sel.CHOSEN, 0, 0, 0),),
    "counter it": ((Op.COUNTER, 0, 0, 0, 0),),
    "reduce its health to 1": ((Op.SET_HP, Sel.CHOSEN, 1, 0, 0),),
    "return it to its owner's hand. it costs (2) more": ((Op.BOUNCE_COST, Sel.CHOSEN, 2, 0, 0),),
    "instead it attacks another random character": ((Op.REDIRECT, Sel.CHOSEN, 0, 0, 0),),
    "return it to life with 1 health": ((Op.RESURRECT, Sel.CHOSEN, 1, 0, 0),),
    "prevent it and become immune this turn": ((Op.IMMUNE, Sel.OWN_HERO, 0, 0, 0),),
    "deal that much damage to the enemy hero": ((Op.DAMAGE_COUNT, Sel.ENEMY_HERO, 0, 0, 0),),
    "restore #2 health to it": ((Op.HEAL, Sel.CHOSEN, 2, 0, 0),),
    "put a copy into the other player's hand": ((Op.COPY_SPELL_OTHER, Sel.CHOSEN, 0, 0, 0),),
    "give it +1/+1 and this loses 1 durability": ((Op.BUFF, Sel.CHOSEN, 1, 1, 0),
                                                   (Op.WEAPON_BUFF, 0, 0, -1, 0)),
}

#: ``build(match) -> effects``, tried after the fixed phrases of :data:`IT`
ABOUT_IT: list[Rule] = []
about_it = rules(ABOUT_IT)


@about_it(r"deal (\$\d+) damage to it")
def damage_it(m):
    return ((Op.DAMAGE, Sel.CHOSEN, _n(m[1]), True, 1),)


@about_it(r"summon an? (\d+/\d+)(?: [a-z]+)? as the new target")
def new_target(m):
    atk, hp = _stats(m[1])
    return ((Op.NEW_TARGET, 0, atk, hp, 0),)


def triggered(body: str, card: Card) -> tuple:
    """The effects of a secret's or a "whenever" trigger's text: no target is chosen; "it" is
    the event's subject (Sel.CHOSEN when the effects run)."""
    body = body.strip().rstrip(".").strip()
    if body in IT:
        return IT[body]
    for rule in ABOUT_IT:
        m = rule.pattern.fullmatch(body)
        if m is not None:
            return rule.build(m)
    st = _Parse(card)
    found = effects(body, st)
    if st.target or any(e[1] == Sel.CHOSEN for e in found):
        raise Unsupported(f"'{body}'")
    return found


# -- STATIC: a minion's or weapon's own text ----------------------------------------------------

#: "whenever" and "after" phrases: (event, whose, condition on the event's subject)
EVENTS = {
    "whenever you cast a spell": (Event.SPELL, Whose.OWN, None),
    "whenever a player casts a spell": (Event.SPELL, Whose.ANY, None),
    "after you cast a spell": (Event.SPELL_AFTER, Whose.OWN, None),
    "whenever you play a card": (Event.PLAY, Whose.OWN, None),
    "whenever you play a card with overload": (Event.PLAY, Whose.OWN, (Cond.OVERLOADS, 0)),
    "whenever you summon a beast": (Event.SUMMON, Whose.OWN, (Cond.RACE, "beast")),
    "after you summon a minion": (Event.SUMMON, Whose.OWN, None),
    "whenever a murloc is summoned": (Event.SUMMON, Whose.ANY, (Cond.RACE, "murloc")),
    "whenever you summon a minion with 3 or less attack":
        (Event.SUMMON, Whose.OWN, (Cond.ATK_LE, 3)),
    "whenever a friendly beast dies": (Event.DIES, Whose.OWN, (Cond.RACE, "beast")),
    "after a friendly minion dies": (Event.DIES, Whose.OWN, None),
    "whenever a minion dies": (Event.DIES, Whose.ANY, None),
    "whenever this minion takes damage": (Event.DAMAGED, Whose.ITSELF, None),
    "whenever a friendly minion takes damage": (Event.DAMAGED, Whose.OWN, None),
    "whenever a minion takes damage": (Event.DAMAGED, Whose.ANY, None),
    "whenever a character is healed": (Event.HEALED, Whose.ANY, None),
    "whenever a minion is healed": (Event.HEALED, Whose.ANY, (Cond.IS_MINION, 0)),
    "whenever a secret is played": (Event.SECRET, Whose.ANY, None),
    "at the end of each turn": (Event.TURN_END, Whose.ANY, None),
    "whenever your hero attacks": (Event.HERO_ATTACKS, Whose.OWN, None),
    "whenever a secret is revealed": (Event.REVEALED, Whose.OWN, None),
}
AURA_SCOPES = {"your other": AuraScope.OTHER_FRIENDS, "your": AuraScope.FRIENDS,
               "all other": AuraScope.OTHERS,
               "adjacent": AuraScope.ADJACENT}
SELF_COST = {
    "costs (1) less for each other minion on the battlefield": SelfCost.PER_MINION,
    "costs (1) less for each other card in your hand": SelfCost.PER_HAND_CARD,
    "costs (1) less for each damage your hero has taken": SelfCost.PER_HERO_DAMAGE,
}

#: ``build(match, card, state) -> None``: sets what the sentence says on the card
STATIC: list[Rule] = []
static_rule = rules(STATIC)


@static_rule(r"spell damage \+(\d+)")
def spell_damage(m, card, st):
    card.spell_damage = int(m[1])


@static_rule(exact="can't attack")
def cant_attack(m, card, st):
    card.flags |= CANT_ATTACK


@static_rule(exact="your hero is immune while attacking", kinds=(Kind.WEAPON,))
def immune_while_attacking(m, card, st):
    card.flags |= IMMUNE_ATTACKING


@static_rule(exact="destroy any minion damaged by this minion")
def poisonous(m, card, st):
    card.flags |= POISON


@static_rule(exact="freeze any character damaged by this minion")
def freezes(m, card, st):
    card.flags |= FREEZER


@static_rule("(" + "|".join(map(re.escape, EVENTS)) + r"), (.+)")
def whenever(m, card, st):
    card.whenever += ((*EVENTS[m[1]], triggered(m[2], card)),)


@static_rule(r"(your other|your|all other|adjacent) (minions|beasts|murlocs|pirates) have (.+)")
def aura(m, card, st):
    atk, hp, flags = _buff(m[3])
    card.aura = (AURA_SCOPES[m[1]], "" if m[2] == "minions" else m[2][:-1], atk, hp, flags)


@static_rule(exact="this minion's attack is always equal to its health")
def attack_is_health(m, card, st):
    card.aura = (AuraScope.ATK_IS_HP, "", 0, 0, 0)


@static_rule(exact="attacking a minion costs 1 attack instead of 1 durability",
             kinds=(Kind.WEAPON,))
def blunts(m, card, st):
    card.flags |= BLUNTS


@static_rule(exact="your cards and powers that restore health now deal damage instead")
def heal_hurts(m, card, st):
    card.flags |= HEAL_HURTS


@static_rule(exact="has charge while you have a weapon equipped")
def charge_with_weapon(m, card, st):
    card.aura = (AuraScope.IF_WEAPON, "", 0, 0, CHARGE)


@static_rule(r"has \+(\d+) attack for each other (murloc) on the battlefield")
def attack_per_other(m, card, st):
    card.aura = (AuraScope.PER_OTHER, m[2], int(m[1]), 0, 0)


@static_rule(r"(all|your) (minions|spells) cost \((\d+)\) (more|less)"
             r"(?:, but not less than \((\d+)\))?")
def cost_aura(m, card, st):
    whose = Whose.ANY if m[1] == "all" else Whose.OWN
    kind = Kind.MINION if m[2] == "minions" else Kind.SPELL
    delta = _n(m[3]) * (1 if m[4] == "more" else -1)
    card.cost_aura = (whose, kind, delta, int(m[5] or 0), False)


@static_rule(r"the first minion you play each turn costs \((\d+)\) less")
def first_minion_cheaper(m, card, st):
    card.cost_aura = (Whose.OWN, Kind.MINION, -int(m[1]), 0, True)


@static_rule("|".join(map(re.escape, SELF_COST)))
def self_cost(m, card, st):
    card.self_cost = SELF_COST[m[0]]


@static_rule(exact="taunt costs (1) less per attack of your weapon")
def taunt_per_weapon_attack(m, card, st):
    card.flags |= TAUNT
    card.self_cost = SelfCost.PER_WEAPON_ATK


@static_rule(r"if you control a secret at the end of your turn, (.+)")
def if_secret_at_end(m, card, st):
    card.end_turn = ((Op.IF_SECRET, 0, 0, 0, triggered(m[1], card)),)


@static_rule(r"at the (start|end) of your turn, (.+)")
def turn_trigger(m, card, st):
    found = effects(m[2], st)
    if any(e[1] == Sel.CHOSEN for e in found):
        raise Unsupported(f"'{m[0]}'")
    if m[1] == "start":
        card.start_turn = found
    else:
        card.end_turn = found


def keywords(s: str, card: Card) -> None:
    """What no static rule matched: keywords, possibly followed by spell damage ("spell damage
    +1 deathrattle")."""
    if m := re.fullmatch(r"(.*?)\s*spell damage \+(\d+)", s):
        card.spell_damage, s = int(m[2]), m[1]
    if s:
        card.flags |= _keywords(s)


def static(s: str, card: Card, st: _Parse) -> None:
    """Set on ``card`` what one sentence of its own text says: the first of :data:`STATIC`
    that matches it and applies to its kind, else keywords."""
    for rule in STATIC:
        if rule.kinds is not None and card.kind not in rule.kinds:
            continue
        m = rule.pattern.fullmatch(s)
        if m is not None:
            rule.build(m, card, st)
            return
    keywords(s, card)


# -- sections ("battlecry: ...") and the whole card -----------------------------------------------

SECTION = re.compile(r"\b(battlecry|deathrattle|combo|overload|secret|enrage|choose one)\s*[:-]"
                     r"\s*")


def _overload(body: str, card: Card, st: _Parse, head: str) -> None:
    m = re.match(r"\((\d+)\)\.?\s*(.*)", body)
    if not m or m[2]:
        raise Unsupported(f"'overload: {body}'")
    card.overload = int(m[1])


def _battlecry(body: str, card: Card, st: _Parse, head: str) -> None:
    card.effects = effects(body, st)


def _deathrattle(body: str, card: Card, st: _Parse, head: str) -> None:
    card.deathrattle = effects(body, st)
    if any(e[1] in (Sel.CHOSEN, Sel.SELF, Sel.ADJACENT) for e in card.deathrattle):
        raise Unsupported(f"'deathrattle: {body}'")


def _combo(body: str, card: Card, st: _Parse, head: str) -> None:
    instead = " instead" in body  # the combo replaces the base effects, else adds
    body = body.replace(" instead", "")
    if body.startswith("+"):  # "give a minion +2 attack. combo: +4 attack instead."
        body = "give a minion " + body
    if re.fullmatch(r"deal \$?\d+\.?", body):  # "combo: deal 2 instead"
        body = body.rstrip(".") + " damage"
    combo = effects(body, st)
    card.combo = combo if instead else card.effects + combo


SECRET_TRIGGERS = {
    "when your hero is attacked": Trigger.HERO_ATTACKED,
    "as soon as your hero is attacked": Trigger.HERO_ATTACKED,
    "when an enemy attacks your hero": Trigger.HERO_ATTACKED, "when a minion attacks your hero":
    Trigger.MINION_ATTACKS_HERO, "when an enemy minion attacks": Trigger.ENEMY_MINION_ATTACKS,
    "when one of your minions is attacked": Trigger.MINION_ATTACKED, "when an enemy attacks":
    Trigger.ENEMY_ATTACKS, "after your opponent plays a minion": Trigger.MINION_PLAYED,
    "when your opponent plays a minion": Trigger.MINION_PLAYED, "when your opponent casts a spell":
    Trigger.SPELL_CAST, "when an enemy casts a spell on a minion": Trigger.SPELL_ON_MINION,
    "when a friendly minion dies": Trigger.FRIEND_DIES,
    "when your hero takes fatal damage": Trigger.FATAL,
    "when your hero takes damage": Trigger.HERO_DAMAGED,
}


def _secret(body: str, card: Card, st: _Parse, head: str) -> None:
    if head:
        raise Unsupported("'secret'")
    m = re.fullmatch(r"([^,]+), (.+)", body)
    if not m or m[1] not in SECRET_TRIGGERS:
        raise Unsupported(f"'secret: {body}'")
    card.secret = (SECRET_TRIGGERS[m[1]], triggered(m[2], card))


def _enrage(body: str, card: Card, st: _Parse, head: str) -> None:
    atk, hp, flags = _buff(body.strip().rstrip("."))
    if hp:
        raise Unsupported(f"'enrage: {body}'")
    card.enrage = (atk, flags)


def _option(text: str, st: _Parse, card: Card) -> tuple:
    """One option of a Choose One card: effects, or keywords and stats for the minion itself."""
    text = text.strip().rstrip(".")
    if card.kind == Kind.SPELL and text.startswith("$"):
        text = "deal " + text  # "deal $3 damage to a minion; or $1 damage and draw a card"
    if card.kind == Kind.SPELL and text.startswith("+"):
        text = "give a minion " + text
    text = text.replace(" damage and draw a card", " damage. draw a card")
    if card.kind == Kind.MINION and (text in KEYWORDS or text.startswith("+")):
        atk, hp, flags = _buff(text)
        return ((Op.BUFF, Sel.SELF, atk, hp, flags),)
    return effects(text, st)


def _choose_one(body: str, card: Card, st: _Parse, head: str) -> None:
    options = []
    for text in body.split("; or "):
        ost = _Parse(card)
        effects = numbers(_option(text, ost, card))
        options.append(_cards.Option(effects, int(ost.target), numbers(ost.cond), card.kind))
    if len(options) != 2:
        raise Unsupported("'choose one' without two options")
    card.choices = tuple(options)


#: section keyword -> (the card kinds it may appear on, what it sets)
SECTIONS: dict[str, tuple[frozenset[int], Callable[[str, Card, _Parse, str], None]]] = {
    "overload": (frozenset({Kind.MINION, Kind.SPELL, Kind.WEAPON}), _overload),
    "battlecry": (frozenset({Kind.MINION, Kind.WEAPON}), _battlecry),
    "deathrattle": (frozenset({Kind.MINION}), _deathrattle),
    "combo": (frozenset({Kind.MINION, Kind.SPELL, Kind.WEAPON}), _combo),
    "secret": (frozenset({Kind.SPELL}), _secret),
    "enrage": (frozenset({Kind.MINION}), _enrage),
    "choose one": (frozenset({Kind.MINION, Kind.SPELL, Kind.WEAPON}), _choose_one),
}


#: the fields of a card the parse fills (with members: :func:`parse` makes them numbers)
FILLED = ("target", "cond", "effects", "combo", "deathrattle", "start_turn", "end_turn",
          "enrage", "secret", "whenever", "aura", "cost_aura", "self_cost")


def parse(card: Card) -> None:
    """Fill ``card``'s keywords and effects from its text; raise Unsupported on the rest.

    What it fills holds plain numbers, not members (:func:`~.vocabulary.numbers`; the
    :mod:`.vocabulary` docstring says why)."""
    try:
        _fill(card)
    finally:
        for field in FILLED:
            setattr(card, field, numbers(getattr(card, field)))


def _fill(card: Card) -> None:
    text = normalise(card.text).replace(".' ", "' ")  # a full stop in quotes ends nothing
    if m := re.fullmatch(r'give your minions "deathrattle: (.+?)\.?"\.?', text):
        text = f"give your minions the deathrattle to {m[1]}"  # not the card's own
    parts = SECTION.split(text)
    head, sections = parts[0].strip(" ."), list(zip(parts[1::2], parts[2::2], strict=True))
    st = _Parse(card)
    if card.kind == Kind.SPELL:
        card.effects = effects(head, st) if head else ()
        if not card.effects and not any(k in ("choose one", "secret") for k, _ in sections):
            raise Unsupported("a spell with no effect")
    elif head:
        for s in re.split(r"\.\s*", head):
            s = s.strip(" ,")
            if s:
                static(s, card, st)
    for key, body in sections:
        kinds, fill = SECTIONS[key]
        if card.kind not in kinds:
            raise Unsupported(f"'{key}'")
        fill(body.strip(), card, st, head)
    if card.kind == Kind.SPELL and card.whenever:
        raise Unsupported("a spell with a 'whenever' trigger")
    card.target, card.cond = st.target, st.cond
