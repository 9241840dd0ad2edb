"""The card pool: card records, and the card text parsed into a small declarative effect vocabulary.

Every card of ``data/cards.json`` (the 382 launch Basic and Classic cards, see
:mod:`.data_gen`) is parsed once, at import (~10 ms), into a :class:`Card`: a slots record
of numbers and tuples that the engine reads without any lookup. A card is *supported* when
all of its text is understood; the others are listed, with the first phrase the parser did
not understand, by ``game hearthbreaker cards`` (and in ``CARDS.md``) and are never drawn
into a deck.

The vocabulary. Keywords: Taunt, Charge, Divine Shield, Windfury, Stealth, Spell Damage +N,
Overload: (N), "Can't attack", Freeze on damage (Water Elemental). Effects, each a tuple
``(op, selector, a, b, c)``: damage, heal, draw (self, opponent, both), summon (for you or
for your opponent), buff (attack, health, keywords), attack this turn (minions, hero), armour,
destroy (with an attack or damage condition), freeze, silence, equip a weapon, buff or destroy
a weapon, mana crystals (empty, this turn only, for the opponent), transform, set attack or
health, double attack or health, discard. They run as a battlecry, a spell, a combo (instead
of the base effects when a card was played earlier in the turn), a deathrattle, or a trigger
at the start or end of its owner's turn. A chosen target (``Card.target``) is shared by all
the effects of a card that name it. Secrets, Choose One, Enrage, auras, "whenever" triggers,
cost changes and the like are not in the vocabulary.
"""

from __future__ import annotations

import json
import re
from functools import cache
from pathlib import Path

DATA = Path(__file__).with_name("data") / "cards.json"
CLASSES = ("druid", "hunter", "mage", "paladin", "priest", "rogue", "shaman", "warlock",
           "warrior")

# card kinds
MINION, SPELL, WEAPON = 0, 1, 2
KINDS = {"minion": MINION, "spell": SPELL, "weapon": WEAPON}

# keyword flags
TAUNT, CHARGE, SHIELD, WINDFURY, STEALTH, CANT_ATTACK, FREEZER, ELUSIVE = (
    1, 2, 4, 8, 16, 32, 64, 128)
KEYWORDS = {"taunt": TAUNT, "charge": CHARGE, "divine shield": SHIELD, "windfury": WINDFURY,
            "stealth": STEALTH, "elusive": ELUSIVE}

# effect ops
(DAMAGE, HEAL, DRAW, DRAW_OPP, SUMMON, SUMMON_OPP, BUFF, TEMP_ATK, HERO_ATK, ARMOR, DESTROY,
 FREEZE, SILENCE, EQUIP, CRYSTAL, TEMP_MANA, OPP_CRYSTAL, WEAPON_DESTROY, WEAPON_BUFF,
 TRANSFORM, SET_ATK, SET_HP, DOUBLE_ATK, DOUBLE_HP, DISCARD, TOTEM, BOUNCE, DRAW_IF_DEAD,
 DRAW_IF_ALIVE, SPLIT, STEAL, PER_FRIEND, PER_CARD, COPY_HAND, COPY_DECK, DRAW_RACE, SWAP,
 ATK_TO_HP, FULL_HEAL, DESTROY_ALL_BUT_ONE, LOSE_CRYSTAL, HAND_UP_TO, SUMMON_PER_ENEMY,
 SUMMON_FILL, COPY_DECK_MINION, DESTROY_RACE, DAMAGE_RANGE, LOSE_STEALTH, DISCARD_HAND,
 DAMAGE_HERO_ATK, DAMAGE_ARMOR, BLADE_FLURRY, DAMAGE_DRAWN_COST, DRAW_PER_DAMAGED, PER_PLAYED,
 OPP_WEAPON_DUR) = range(56)
#: ops whose chosen target should be an enemy (the agents pick by this)
HOSTILE = frozenset({DAMAGE, DESTROY, FREEZE, SILENCE, TRANSFORM, SET_ATK, SET_HP, STEAL,
                     SPLIT, DAMAGE_HERO_ATK, DAMAGE_ARMOR, DAMAGE_DRAWN_COST})

# selectors: who an effect touches
(CHOSEN, ENEMY_HERO, OWN_HERO, SELF, ENEMY_MINIONS, ENEMIES, MINIONS, CHARACTERS,
 OTHER_CHARACTERS, FRIENDLY_MINIONS, FRIENDLY_CHARACTERS, OTHER_FRIENDLY_MINIONS, ADJACENT,
 RANDOM_ENEMY_MINION, RANDOM_ENEMY, OTHER_MINIONS, BOTH, RANDOM_OTHER_FRIEND,
 CHOSEN_ADJACENT, OTHER_ENEMIES) = range(1, 21)

# chosen-target kinds: which characters may be chosen
ANY_CHAR, ANY_MINION, ENEMY_CHAR, ENEMY_MINION, FRIENDLY_MINION = 1, 2, 3, 4, 5
# conditions on a chosen or random target: (kind, value)
ATK_LE, ATK_GE, DAMAGED, UNDAMAGED, RACE, TAUNTED = 1, 2, 3, 4, 5, 6


class Unsupported(ValueError):
    """A phrase of a card's text outside the effect vocabulary."""


def _hostile(effects: tuple, target: int) -> bool:
    """Whether the chosen target of these effects should be an enemy."""
    first = next((e[0] for e in effects if e[1] == CHOSEN), None)
    return first in HOSTILE or (first == BOUNCE and target == ENEMY_MINION)


class Option:
    """One option of a Choose One card: what the agents and the engine read of it."""

    __slots__ = ("effects", "target", "cond", "hostile", "needs_target")

    def __init__(self, effects: tuple, target: int, cond, kind: int):
        self.effects = effects
        self.target, self.cond = target, cond
        self.hostile = _hostile(effects, target)
        self.needs_target = kind == SPELL and target != 0


class Card:
    """One card, as the engine reads it (shared, never copied or changed)."""

    __slots__ = ("id", "dbf", "wild_dbf", "name", "cls", "kind", "rarity", "cost", "atk",
                 "health", "race", "text", "flags", "spell_damage", "overload", "target",
                 "cond", "effects", "combo", "deathrattle", "start_turn", "end_turn",
                 "supported", "reason", "index", "hostile", "needs_target", "legendary",
                 "basic", "enrage", "choices")

    def __init__(self, record: dict, index: int):
        self.id: str = record["id"]
        self.dbf: int = record["dbf"]
        self.wild_dbf: int | None = record.get("wild_dbf")
        self.name: str = record["name"]
        self.cls: str = record["class"]
        self.kind: int = KINDS[record["type"]]
        self.rarity: str = record["rarity"]
        self.legendary = self.rarity == "legendary"
        self.basic = self.rarity == "free"
        self.cost: int = record["cost"] or 0
        self.atk: int = record["atk"] or 0
        self.health: int = record["health"] or 0
        self.race: str = record.get("race", "")
        self.text: str = record.get("text", "")
        self.index = index
        self.flags = self.spell_damage = self.overload = self.target = 0
        self.cond: tuple[int, int] | None = None
        self.effects: tuple = ()
        self.combo: tuple | None = None
        self.deathrattle: tuple = ()
        self.start_turn: tuple = ()
        self.end_turn: tuple = ()
        self.enrage: tuple[int, int] | None = None
        self.choices: tuple | None = None
        try:
            parse(self)
        except Unsupported as exc:
            self.supported, self.reason = False, str(exc)
        else:
            self.supported, self.reason = True, ""
        self.hostile = _hostile((*self.effects, *(self.combo or ())), self.target)
        # a spell with a chosen target cannot be cast without one
        self.needs_target = self.kind == SPELL and self.target != 0

    def __repr__(self) -> str:
        return f"Card({self.id!r}, {self.name!r})"


# -- text parsing ---------------------------------------------------------------------------

NUMBERS = {"a": 1, "an": 1, "one": 1, "two": 2, "three": 3, "four": 4}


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
        return CHOSEN


DAMAGE_TO = {
    "": ANY_CHAR, " to a character": ANY_CHAR, " to a minion": ANY_MINION,
    " to an enemy character": ENEMY_CHAR, " to an enemy": ENEMY_CHAR,
    " to an enemy minion": ENEMY_MINION,
}
GROUPS = {
    "the enemy hero": ENEMY_HERO, "your hero": OWN_HERO, "himself": SELF, "this minion": SELF,
    "all enemy minions": ENEMY_MINIONS, "all enemies": ENEMIES, "all minions": MINIONS,
    "all characters": CHARACTERS, "all other characters": OTHER_CHARACTERS,
    "all friendly characters": FRIENDLY_CHARACTERS, "your minions": FRIENDLY_MINIONS,
    "your other minions": OTHER_FRIENDLY_MINIONS, "adjacent minions": ADJACENT,
    "a random enemy minion": RANDOM_ENEMY_MINION, "a random enemy": RANDOM_ENEMY,
    "all other minions": OTHER_MINIONS, "all other enemies": OTHER_ENEMIES,
}
A_MINION = {"a minion": ANY_MINION, "a friendly minion": FRIENDLY_MINION,
            "an enemy minion": ENEMY_MINION}
NUM = r"(\$?\d+|a|an|two|three)"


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


def sentence(s: str, st: _Parse) -> list[tuple]:
    """The effects of one sentence (no final full stop)."""
    if m := re.fullmatch(r"deal (\$?\d+) damage to a minion and give it \+(\d+) attack", s):
        sel = st.choose(ANY_MINION)
        return [(DAMAGE, sel, _n(m[1]), m[1].startswith("$"), 1), (BUFF, sel, int(m[2]), 0, 0)]
    if m := re.fullmatch(r"deal (\d+) damage to this minion and summon a (\d+/\d+) [a-z]+", s):
        return [(DAMAGE, SELF, int(m[1]), False, 1), (SUMMON, 0, 1, _stats(m[2]), 0)]
    if m := re.fullmatch(r"deal \$(\d+)-\$(\d+) damage to all enemy minions", s):
        return [(DAMAGE_RANGE, ENEMY_MINIONS, int(m[1]), True, int(m[2]))]
    if m := re.fullmatch(r"freeze a minion and the minions next to it, and deal \$(\d+) damage "
                         r"to them", s):
        sel, n = st.choose(ANY_MINION), int(m[1])
        return [(FREEZE, CHOSEN_ADJACENT, 0, 0, 0), (DAMAGE, CHOSEN_ADJACENT, n, True, 1),
                (FREEZE, sel, 0, 0, 0), (DAMAGE, sel, n, True, 1)]
    if m := re.fullmatch(r"deal \$(\d+) damage to an enemy and \$(\d+) damage to all other "
                         r"enemies", s):
        sel = st.choose(ENEMY_CHAR)
        return [(DAMAGE, OTHER_ENEMIES, int(m[2]), True, 1), (DAMAGE, sel, int(m[1]), True, 1)]
    if s == "all minions lose stealth":
        return [(LOSE_STEALTH, 0, 0, 0, 0)]
    if s == "destroy all enemy secrets":  # there are no secrets in this engine
        return []
    if s == "destroy all other minions and discard your hand":
        return [(DESTROY, OTHER_MINIONS, 0, 0, 0), (DISCARD_HAND, 0, 0, 0, 0)]
    if s == "destroy your opponent's weapon and draw cards equal to its durability":
        return [(WEAPON_DESTROY, 0, 1, 0, 0)]
    if s == "remove 1 durability from your opponent's weapon":
        return [(OPP_WEAPON_DUR, 0, 1, 0, 0)]
    if s == "deal damage equal to your hero's attack to a minion":
        return [(DAMAGE_HERO_ATK, st.choose(ANY_MINION), 0, 0, 0)]
    if s == "deal 1 damage to a minion for each armor you have":
        return [(DAMAGE_ARMOR, st.choose(ANY_MINION), 0, 0, 0)]
    if s == "destroy your weapon and deal its damage to all enemies":
        return [(BLADE_FLURRY, 0, 0, 0, 0)]
    if s == "draw a card and deal damage equal to its cost":
        return [(DAMAGE_DRAWN_COST, st.choose(ANY_CHAR), 0, 0, 0)]
    if s == "draw a card for each damaged friendly character":
        return [(DRAW_PER_DAMAGED, 0, 0, 0, 0)]
    if m := re.fullmatch(r"gain \+(\d+)/\+(\d+) for each card played earlier this turn", s):
        return [(PER_PLAYED, SELF, int(m[1]), int(m[2]), 0)]
    if m := re.fullmatch(rf"deal {NUM} damage( to .+?)?( and freeze (?:it|them))?", s):
        amount, to, freeze = m[1], m[2] or "", m[3]
        spell = amount.startswith("$")
        n = _n(amount)
        if to in DAMAGE_TO:
            sel = st.choose(DAMAGE_TO[to])
        elif rm := re.fullmatch(r" to (two|2) random enemy minions", to):
            return [(DAMAGE, RANDOM_ENEMY_MINION, n, spell, 2)]
        elif to[4:] in GROUPS:
            sel = GROUPS[to[4:]]
        elif to == " to an undamaged minion":
            sel = st.choose(ANY_MINION, (UNDAMAGED, 0))
        elif rm := re.fullmatch(r" to a minion and \$(\d+) damage to adjacent ones", to):
            sel = st.choose(ANY_MINION)
            return [(DAMAGE, CHOSEN_ADJACENT, int(rm[1]), True, 1), (DAMAGE, sel, n, spell, 1)]
        else:
            raise Unsupported(f"'deal ... damage{to}'")
        out = [(DAMAGE, sel, n, spell, 1)]
        if freeze:
            out.insert(0, (FREEZE, sel, 0, 0, 0))  # freeze first: a dead target needs none
        return out
    if m := re.fullmatch(r"deal (\$?\d+) damage randomly split (?:among|between) "
                         r"(all enemy characters|all other characters)", s):
        sel = ENEMIES if m[2] == "all enemy characters" else OTHER_CHARACTERS
        return [(SPLIT, sel, _n(m[1]), m[1].startswith("$"), 0)]
    if m := re.fullmatch(r"restore ([#\d]+) health( to .+)?", s):
        n, to = _n(m[1]), m[2] or ""
        if to in ("", " to a character"):
            return [(HEAL, st.choose(ANY_CHAR), n, 0, 0)]
        if to[4:] in GROUPS:
            return [(HEAL, GROUPS[to[4:]], n, 0, 0)]
        if to == " to all minions":
            return [(HEAL, MINIONS, n, 0, 0)]
        raise Unsupported(f"'restore ... health{to}'")
    if s == "restore a minion to full health and give it taunt":
        sel = st.choose(ANY_MINION)
        return [(FULL_HEAL, sel, 0, 0, 0), (BUFF, sel, 0, 0, TAUNT)]
    if m := re.fullmatch(r"draw (a card|(\d+|two|three|four) cards)", s):
        return [(DRAW, 0, 1 if m[1] == "a card" else _n(m[2]), 0, 0)]
    if m := re.fullmatch(r"(each player|your opponent) draws (\d+) cards", s):
        n = int(m[2])
        return [(DRAW_OPP, 0, n, 0, 0)] + ([(DRAW, 0, n, 0, 0)] if m[1] == "each player" else [])
    if m := re.fullmatch(r"draw (a|2) (pirate|demon)s? from your deck", s):
        return [(DRAW_RACE, 0, _n(m[1]), 0, m[2])]
    if m := re.fullmatch(r"if it (dies|survives), draw a card", s):
        return [(DRAW_IF_DEAD if m[1] == "dies" else DRAW_IF_ALIVE, 0, 0, 0, 0)]
    if s == "draw cards until you have as many in hand as your opponent":
        return [(HAND_UP_TO, 0, 0, 0, 0)]
    if m := re.fullmatch(rf"summon {NUM} (\d+/\d+) [a-z' ]+?( with (taunt|charge))?"
                         r"( for your opponent)?", s):
        atk, hp = _stats(m[2])
        flags = KEYWORDS[m[4]] if m[4] else 0
        return [(SUMMON_OPP if m[5] else SUMMON, 0, _n(m[1]), (atk, hp), flags)]
    if m := re.fullmatch(r"for each enemy minion, summon a (\d+/\d+) [a-z]+ with charge", s):
        return [(SUMMON_PER_ENEMY, 0, 0, _stats(m[1]), CHARGE)]
    if m := re.fullmatch(r"summon (\d+/\d+) [a-z]+ until your side of the battlefield is full",
                         s):
        return [(SUMMON_FILL, 0, 0, _stats(m[1]), 0)]
    if m := re.fullmatch(r"give your hero \+(\d+) attack this turn", s):
        return [(HERO_ATK, 0, int(m[1]), 0, 0)]
    if m := re.fullmatch(r"give your characters \+(\d+) attack this turn", s):
        return [(TEMP_ATK, FRIENDLY_MINIONS, int(m[1]), 0, 0), (HERO_ATK, 0, int(m[1]), 0, 0)]
    if m := re.fullmatch(r"give (a minion|a friendly minion|a friendly character|your minions) "
                         r"\+(\d+) attack this turn", s):
        if m[1] == "your minions":
            sel = FRIENDLY_MINIONS
        else:  # "a friendly character": a friendly minion (the hero option is not taken)
            sel = st.choose(A_MINION.get(m[1], FRIENDLY_MINION))
        return [(TEMP_ATK, sel, int(m[2]), 0, 0)]
    if m := re.fullmatch(r"give (another random friendly minion|a damaged minion) (.+)", s):
        atk, hp, flags = _buff(m[2])
        if m[1] == "a damaged minion":
            return [(BUFF, st.choose(ANY_MINION, (DAMAGED, 0)), atk, hp, flags)]
        return [(BUFF, RANDOM_OTHER_FRIEND, atk, hp, flags)]
    if m := re.fullmatch(r"give your (totems|other minions|minions) (.+)", s):
        atk, hp, flags = _buff(m[2])
        if m[1] == "totems":
            raise Unsupported(f"'{s}'")
        return [(BUFF, GROUPS["your " + m[1]], atk, hp, flags)]
    if m := re.fullmatch(r"give (a minion|a friendly minion|a friendly beast|adjacent minions) "
                         r"(.+)", s):
        atk, hp, flags = _buff(m[2])
        if m[1] in A_MINION:
            sel = st.choose(A_MINION[m[1]])
        elif m[1] == "a friendly beast":
            sel = st.choose(FRIENDLY_MINION, (RACE, "beast"))
        else:
            sel = GROUPS[m[1]]
        return [(BUFF, sel, atk, hp, flags)]
    if m := re.fullmatch(r"deal (\$?\d+) damage to a minion and give it \+(\d+) attack", s):
        sel = st.choose(ANY_MINION)
        return [(DAMAGE, sel, _n(m[1]), m[1].startswith("$"), 1), (BUFF, sel, int(m[2]), 0, 0)]
    if m := re.fullmatch(r"gain \+(\d+)/\+(\d+) for each other friendly minion on the "
                         r"battlefield", s):
        return [(PER_FRIEND, SELF, int(m[1]), int(m[2]), 0)]
    if m := re.fullmatch(r"gain \+(\d+) health for each card in your hand", s):
        return [(PER_CARD, SELF, 0, int(m[1]), 0)]
    if m := re.fullmatch(r"gain (\d+) armor", s):
        return [(ARMOR, 0, int(m[1]), 0, 0)]
    if m := re.fullmatch(r"destroy (a minion|an enemy minion|a random enemy minion|"
                         r"all minions|a damaged enemy minion|an enemy minion with taunt|"
                         r"a minion with (\d+) or (less|more) attack|"
                         r"a random enemy minion with (\d+) or less attack|"
                         r"all minions except one|a demon)", s):
        what = m[1]
        if what == "all minions":
            return [(DESTROY, MINIONS, 0, 0, 0)]
        if what == "all minions except one":
            return [(DESTROY_ALL_BUT_ONE, 0, 0, 0, 0)]
        if what == "a random enemy minion":
            return [(DESTROY, RANDOM_ENEMY_MINION, 0, 0, 1)]
        if what == "a demon":
            return [(DESTROY_RACE, st.choose(FRIENDLY_MINION, (RACE, "demon")), 0, 0, 0)]
        if m[4]:
            return [(DESTROY, RANDOM_ENEMY_MINION, 0, (ATK_LE, int(m[4])), 1)]
        if m[2]:
            cond = (ATK_LE if m[3] == "less" else ATK_GE, int(m[2]))
            return [(DESTROY, st.choose(ANY_MINION, cond), 0, 0, 0)]
        kind, cond = {"a minion": (ANY_MINION, None), "an enemy minion": (ENEMY_MINION, None),
                      "a damaged enemy minion": (ENEMY_MINION, (DAMAGED, 0)),
                      "an enemy minion with taunt": (ENEMY_MINION, (TAUNTED, 0))}[what]
        return [(DESTROY, st.choose(kind, cond), 0, 0, 0)]
    if s == "destroy one of your mana crystals":
        return [(LOSE_CRYSTAL, 0, 1, 0, 0)]
    if m := re.fullmatch(r"freeze (a character|a minion|an enemy|all enemy minions)", s):
        if m[1] == "all enemy minions":
            return [(FREEZE, ENEMY_MINIONS, 0, 0, 0)]
        kind = {"a character": ANY_CHAR, "a minion": ANY_MINION, "an enemy": ENEMY_CHAR}[m[1]]
        return [(FREEZE, st.choose(kind), 0, 0, 0)]
    if m := re.fullmatch(r"silence (a minion|all enemy minions)(, then deal (\$\d+) damage "
                         r"to it)?", s):
        if m[1] == "all enemy minions":
            return [(SILENCE, ENEMY_MINIONS, 0, 0, 0)]
        sel = st.choose(ANY_MINION)
        out = [(SILENCE, sel, 0, 0, 0)]
        return out + ([(DAMAGE, sel, _n(m[3]), True, 1)] if m[2] else [])
    if m := re.fullmatch(r"(take|gain) control of (an enemy minion|a random enemy minion)"
                         r"( that has (\d+) or less attack)?", s):
        cond = (ATK_LE, int(m[4])) if m[3] else None
        if m[2] == "a random enemy minion":
            return [(STEAL, RANDOM_ENEMY_MINION, 0, cond, 1)]
        return [(STEAL, st.choose(ENEMY_MINION, cond), 0, 0, 0)]
    if m := re.fullmatch(r"return (a friendly minion from the battlefield to your hand|"
                         r"an enemy minion to your opponent's hand|"
                         r"a minion to its owner's hand|all minions to their owner's hand)", s):
        if m[1].startswith("all"):
            return [(BOUNCE, MINIONS, 0, 0, 0)]
        kind = {"a": ANY_MINION, "an": ENEMY_MINION}[m[1].split()[0]]
        if "friendly" in m[1]:
            kind = FRIENDLY_MINION
        return [(BOUNCE, st.choose(kind), 0, 0, 0)]
    if m := re.fullmatch(r"equip an? (\d+/\d+)(?: weapon| [a-z' ]+)", s):
        atk, dur = _stats(m[1])
        return [(EQUIP, 0, atk, dur, 0)]
    if s == "gain an empty mana crystal":
        return [(CRYSTAL, 0, 1, 0, 0)]
    if m := re.fullmatch(r"gain (\d+) mana crystals this turn only", s):
        return [(TEMP_MANA, 0, int(m[1]), 0, 0)]
    if m := re.fullmatch(r"gain (\d+) mana crystals", s):
        return [(CRYSTAL, 0, int(m[1]), 0, 1)]
    if s == "give your opponent a mana crystal":
        return [(OPP_CRYSTAL, 0, 1, 0, 0)]
    if s == "destroy your opponent's weapon":
        return [(WEAPON_DESTROY, 0, 0, 0, 0)]
    if m := re.fullmatch(r"give your weapon \+(\d+)(?: attack|/\+(\d+))", s):
        return [(WEAPON_BUFF, 0, int(m[1]), int(m[2] or 0), 0)]
    if m := re.fullmatch(r"transform a minion into a (\d+/\d+) [a-z ]+?( with taunt)?", s):
        atk, hp = _stats(m[1])
        return [(TRANSFORM, st.choose(ANY_MINION), atk, hp, TAUNT if m[2] else 0)]
    if m := re.fullmatch(r"change (a|an enemy) minion's (attack|health) to (\d+)", s):
        sel = st.choose(ANY_MINION if m[1] == "a" else ENEMY_MINION)
        return [(SET_ATK if m[2] == "attack" else SET_HP, sel, int(m[3]), 0, 0)]
    if s == "change the health of all minions to 1":
        return [(SET_HP, MINIONS, 1, 0, 0)]
    if s == "change a minion's attack to be equal to its health":
        return [(ATK_TO_HP, st.choose(ANY_MINION), 0, 0, 0)]
    if s == "swap the attack and health of a minion":
        return [(SWAP, st.choose(ANY_MINION), 0, 0, 0)]
    if m := re.fullmatch(r"double a minion's (attack|health)", s):
        return [(DOUBLE_ATK if m[1] == "attack" else DOUBLE_HP, st.choose(ANY_MINION), 0, 0, 0)]
    if m := re.fullmatch(r"discard (a|two) random cards?", s):
        return [(DISCARD, 0, _n(m[1]), 0, 0)]
    if s == "put a copy of a random card in your opponent's hand into your hand":
        return [(COPY_HAND, 0, 1, 0, 0)]
    if s == "copy 2 cards in your opponent's deck and add them to your hand":
        return [(COPY_DECK, 0, 2, 0, 0)]
    if s == "put a copy of a random minion from your opponent's deck into the battlefield":
        return [(COPY_DECK_MINION, 0, 0, 0, 0)]
    raise Unsupported(f"'{s}'")


def _option(text: str, st: _Parse, card: Card) -> tuple:
    """One option of a Choose One card: effects, or keywords and stats for the minion itself."""
    text = text.strip().rstrip(".")
    if card.kind == SPELL and text.startswith("$"):
        text = "deal " + text  # "deal $3 damage to a minion; or $1 damage and draw a card"
    if card.kind == SPELL and text.startswith("+"):
        text = "give a minion " + text
    text = text.replace(" damage and draw a card", " damage. draw a card")
    if card.kind == MINION and (text in KEYWORDS or text.startswith("+")):
        atk, hp, flags = _buff(text)
        return ((BUFF, SELF, atk, hp, flags),)
    return effects(text, st)


def effects(text: str, st: _Parse) -> tuple:
    """The effects of a run of sentences."""
    out: list[tuple] = []
    for s in re.split(r"\.\s*", text.strip().rstrip(".")):
        if s:
            out.extend(sentence(s.strip(), st))
    return tuple(out)


SECTION = re.compile(r"\b(battlecry|deathrattle|combo|overload|secret|enrage|choose one)\s*[:-]"
                     r"\s*")
TRIGGER = re.compile(r"at the (start|end) of your turn, (.+)")


def parse(card: Card) -> None:
    """Fill ``card``'s keywords and effects from its text; raise Unsupported on the rest."""
    text = normalise(card.text)
    parts = SECTION.split(text)
    head, sections = parts[0].strip(" ."), list(zip(parts[1::2], parts[2::2], strict=True))
    st = _Parse(card)
    if card.kind == SPELL:
        card.effects = effects(head, st) if head else ()
        if not card.effects and not any(k == "choose one" for k, _ in sections):
            raise Unsupported("a secret" if any(k == "secret" for k, _ in sections)
                              else "a spell with no effect")
    elif head:
        for s in re.split(r"\.\s*", head):
            s = s.strip(" ,")
            if not s:
                continue
            if m := re.fullmatch(r"spell damage \+(\d+)", s):
                card.spell_damage = int(m[1])
            elif s == "can't attack":
                card.flags |= CANT_ATTACK
            elif s == "freeze any character damaged by this minion":
                card.flags |= FREEZER
            elif m := TRIGGER.fullmatch(s):
                found = effects(m[2], st)
                if any(e[1] == CHOSEN for e in found):
                    raise Unsupported(f"'{s}'")
                if m[1] == "start":
                    card.start_turn = found
                else:
                    card.end_turn = found
            else:
                # keywords, possibly followed by spell damage ("spell damage +1 deathrattle")
                if m := re.fullmatch(r"(.*?)\s*spell damage \+(\d+)", s):
                    card.spell_damage, s = int(m[2]), m[1]
                if s:
                    card.flags |= _keywords(s)
    for key, body in sections:
        body = body.strip()
        if key == "overload":
            m = re.match(r"\((\d+)\)\.?\s*(.*)", body)
            if not m or m[2]:
                raise Unsupported(f"'overload: {body}'")
            card.overload = int(m[1])
        elif key == "battlecry" and card.kind != SPELL:
            card.effects = effects(body, st)
        elif key == "deathrattle" and card.kind == MINION:
            card.deathrattle = effects(body, st)
            if any(e[1] in (CHOSEN, SELF, ADJACENT) for e in card.deathrattle):
                raise Unsupported(f"'deathrattle: {body}'")
        elif key == "combo":
            if card.kind == WEAPON:
                raise Unsupported("a weapon combo")
            body = body.replace(" instead", "")
            if body.startswith("+"):  # "give a minion +2 attack. combo: +4 attack instead."
                body = "give a minion " + body
            combo = effects(body, st)
            card.combo = combo if card.kind == SPELL else card.effects + combo
        elif key == "enrage" and card.kind == MINION:
            atk, hp, flags = _buff(body.strip().rstrip("."))
            if hp:
                raise Unsupported(f"'enrage: {body}'")
            card.enrage = (atk, flags)
        elif key == "choose one":
            options = []
            for text in body.split("; or "):
                ost = _Parse(card)
                options.append(Option(_option(text, ost, card), ost.target, ost.cond, card.kind))
            if len(options) != 2:
                raise Unsupported("'choose one' without two options")
            card.choices = tuple(options)
        else:
            raise Unsupported(f"'{key}'")
    if card.kind == WEAPON and card.effects:
        raise Unsupported("a weapon battlecry")
    card.target, card.cond = st.target, st.cond


# -- the pool ---------------------------------------------------------------------------------

#: The Coin: given to the player who goes second; not in any deck
COIN = {"id": "GAME_005", "dbf": 1746, "name": "The Coin", "class": "neutral", "type": "spell",
        "rarity": "free", "cost": 0, "atk": 0, "health": 0,
        "text": "Gain 1 Mana Crystal this turn only."}


class Pool:
    """All cards of ``data/cards.json``, parsed; the supported ones are the deck-building pool.

    Attributes:
        cards: every card, in id order.
        by_id: card id -> :class:`Card` (supported or not).
        by_dbf: dbfId (launch or Wild version) -> :class:`Card`.
        heroes: class -> {"id", "dbf"} of its hero card.
        source: where the data came from (the hearthstone-data version).
        coin: The Coin.
    """

    def __init__(self, data: dict):
        self.source: str = data["source"]
        self.heroes: dict[str, dict] = data["heroes"]
        self.cards = [Card(r, i) for i, r in enumerate(data["cards"])]
        self.by_id = {c.id: c for c in self.cards}
        self.by_dbf: dict[int, Card] = {}
        for c in self.cards:
            self.by_dbf[c.dbf] = c
            if c.wild_dbf is not None:
                self.by_dbf.setdefault(c.wild_dbf, c)
        coin = Card(COIN, len(self.cards))
        coin.effects = ((TEMP_MANA, 0, 1, 0, 0),)
        self.coin = coin
        self._playable: dict[str, tuple[Card, ...]] = {}

    @property
    def supported(self) -> list[Card]:
        """The supported cards, in id order."""
        return [c for c in self.cards if c.supported]

    def playable(self, hero_class: str) -> tuple[Card, ...]:
        """The supported cards a deck of ``hero_class`` may hold (neutral and own class)."""
        if hero_class not in self._playable:
            self._playable[hero_class] = tuple(
                c for c in self.cards if c.supported and c.cls in ("neutral", hero_class))
        return self._playable[hero_class]


@cache
def pool() -> Pool:
    """The card pool, loaded and parsed once per process."""
    with open(DATA, encoding="utf-8") as fh:
        return Pool(json.load(fh))


def support_table(p: Pool | None = None) -> str:
    """The card-support table as Markdown (what ``CARDS.md`` holds)."""
    p = p or pool()
    sup = p.supported
    lines = [
        "# Card support",
        "",
        f"Generated by `game hearthbreaker cards --markdown` from {p.source}: the launch "
        "Basic and Classic collectible cards.",
        f"Supported: {len(sup)} of {len(p.cards)} cards.",
        "",
        "| class | supported | of |",
        "|---|---|---|",
    ]
    for cls in ("neutral", *CLASSES):
        n = [c for c in p.cards if c.cls == cls]
        lines.append(f"| {cls} | {sum(c.supported for c in n)} | {len(n)} |")
    for title, cards in (("Supported", sup), ("Unsupported", [c for c in p.cards
                                                               if not c.supported])):
        lines += ["", f"## {title}", "", "| id | name | class | cost | type | text |"
                  + (" not understood |" if title == "Unsupported" else ""),
                  "|---|---|---|---|---|---|" + ("---|" if title == "Unsupported" else "")]
        for c in sorted(cards, key=lambda c: (c.cls, c.cost, c.name)):
            kind = ("minion", "spell", "weapon")[c.kind]
            row = (f"| {c.id} | {c.name} | {c.cls} | {c.cost} | {kind} | "
                   f"{normalise(c.text).replace('|', '/')} |")
            lines.append(row + (f" {c.reason} |" if title == "Unsupported" else ""))
    return "\n".join(lines) + "\n"


# -- tokens, hero powers, totems ----------------------------------------------------------------

_TOKENS: dict[tuple[int, int, int], Card] = {}


def token(atk: int, hp: int, flags: int = 0) -> Card:
    """A token minion card of these stats and keywords (shared, made once)."""
    key = (atk, hp, flags)
    card = _TOKENS.get(key)
    if card is None:
        card = Card({"id": f"token_{atk}_{hp}_{flags}", "dbf": 0, "name": f"{atk}/{hp} token",
                     "class": "neutral", "type": "minion", "rarity": "free",
                     "cost": (atk + hp) // 2, "atk": atk, "health": hp, "text": ""}, -1)
        card.flags = flags
        _TOKENS[key] = card
    return card


#: each class's basic hero power, as card text the parser reads (Shaman's is special)
HERO_POWERS = {
    "druid": ("Shapeshift", "Give your hero +1 Attack this turn. Gain 1 Armor."),
    "hunter": ("Steady Shot", "Deal 2 damage to the enemy hero."),
    "mage": ("Fireblast", "Deal 1 damage."),
    "paladin": ("Reinforce", "Summon a 1/1 Silver Hand Recruit."),
    "priest": ("Lesser Heal", "Restore 2 Health."),
    "rogue": ("Dagger Mastery", "Equip a 1/2 Dagger."),
    "shaman": ("Totemic Call", ""),
    "warlock": ("Life Tap", "Draw a card. Deal 2 damage to your hero."),
    "warrior": ("Armor Up!", "Gain 2 Armor."),
}


@cache
def hero_power(cls: str) -> Card:
    """``cls``'s hero power as a 2-mana spell card."""
    name, text = HERO_POWERS[cls]
    card = Card({"id": f"power_{cls}", "dbf": 0, "name": name, "class": cls, "type": "spell",
                 "rarity": "free", "cost": 2, "atk": 0, "health": 0, "text": text or "x"}, -1)
    if cls == "shaman":
        card.effects, card.supported, card.reason = ((TOTEM, 0, 0, 0, 0),), True, ""
    assert card.supported, (cls, card.reason)
    return card


@cache
def totems() -> tuple[Card, ...]:
    """The Shaman's basic totems: Healing, Searing, Stoneclaw, Wrath of Air."""
    records = [("healing", 0, 2, "At the end of your turn, restore 1 Health to your minions."),
               ("searing", 1, 1, ""), ("stoneclaw", 0, 2, "<b>Taunt</b>"),
               ("wrath_of_air", 0, 2, "<b>Spell Damage +1</b>")]
    out = []
    for name, atk, hp, text in records:
        card = Card({"id": f"totem_{name}", "dbf": 0, "name": f"{name} totem", "class": "shaman",
                     "type": "minion", "rarity": "free", "cost": 1, "atk": atk, "health": hp,
                     "race": "totem", "text": text}, -1)
        assert card.supported, (name, card.reason)
        out.append(card)
    return tuple(out)
