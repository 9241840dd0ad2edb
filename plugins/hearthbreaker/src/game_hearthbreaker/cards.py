"""The card pool: card records, and the card text parsed into a small declarative effect vocabulary.

Every card of ``data/cards.json`` (the 382 launch Basic and Classic cards, see
:mod:`.data_gen`) is parsed once, at import (~10 ms), into a :class:`Card`: a slots record
of numbers and tuples that the engine reads without any lookup. A card is *supported* when
all of its text is understood; the others are listed, with the first phrase the parser did
not understand, by ``game hearthbreaker cards`` (and in ``CARDS.md``) and are never drawn
into a deck.

The vocabulary. Keywords: Taunt, Charge, Divine Shield, Windfury, Stealth, Spell Damage +N,
Overload: (N), "Can't attack", Freeze on damage (Water Elemental), Poisonous ("destroy any
minion damaged by this minion"), a weapon's "immune while attacking" and Gorehowl's "attacking
a minion costs 1 attack". Effects, each a tuple ``(op, selector, a, b, c)``: damage, heal,
draw (self, opponent, both), summon (for you or for your opponent), buff (attack, health, keywords),
attack this turn (minions, hero), armour, destroy (with an attack or damage condition),
freeze, silence, immune this turn, equip a weapon, buff or destroy a weapon, mana crystals
(empty, this turn only, for the opponent), transform, set attack or health, double attack or
health, discard, add a named or generated card to the hand (yours or the opponent's), look
at the top cards of the deck and keep one, summon one of several minions, give minions a
deathrattle or a "whenever" trigger, give Stealth until your next turn, control a minion or
buff one until the end of the turn, destroy one at the start of your next turn, replace the
hero power, and "X. if COND, deal $N damage (or buff) instead" (you control a beast, you have
12 or less health, the target was already frozen, it is a friendly demon). They run as
a battlecry, a spell, a combo (instead of the base effects when a card was played earlier in
the turn), a deathrattle, or a trigger at the start or end of its owner's turn (or at the end
of its owner's turn while they have a secret). A chosen target (``Card.target``) is shared by
all the effects of a card that name it.

Triggered text (``triggered``) chooses no target: "it" is the event's subject, which the
engine passes as the chosen target when the effects run.

- **Secrets** (``Card.secret = (trigger, effects)``): a trigger of a small vocabulary
  (``SECRET_TRIGGERS``: your hero is attacked, a minion attacks your hero, an enemy minion
  attacks, one of your minions is attacked, an enemy attacks, your opponent plays a minion,
  casts a spell, casts a spell on a minion, a friendly minion dies, your hero takes fatal
  damage) and effects, among them counter the spell, redirect the attack to another random
  character, summon a minion as the new target, copy the minion, return the dead minion to
  life, return the attacker to its owner's hand costing (2) more, become immune.
- **"Whenever" and "after" triggers** (``Card.whenever``, ``EVENTS``): (event, whose,
  condition, effects); events: a spell is cast (before it resolves, or after), a card is
  played, a minion is summoned, dies, takes damage, a character is healed, a secret is
  played or revealed, a turn ends, the hero or the minion attacks; whose: its owner's
  (``OWN``), anyone's (``ANY``), its own (``ITSELF``); conditions: a race, attack N or less, a
  minion, a card with Overload. A weapon may carry them too (Eaglehorn Bow, Truesilver
  Champion, Sword of Justice).
- **Auras** (``Card.aura = (scope, race, atk, hp, flags)``): adjacent minions, your other
  minions, your minions, all other minions (of a race or any), +N attack for each other
  minion of a race (Old Murk-Eye), Charge while you have a weapon (Southsea Deckhand),
  attack equal to health (Lightspawn).
- **Cost changes**: cost auras (``Card.cost_aura = (whose, kind, delta, floor, first)``: your
  or all minions or spells cost (N) more or less, not below a floor, or only the first minion
  of a turn), a card's own count-down (``Card.self_cost``: (1) less per other minion, other
  card in hand, damage taken, attack of your weapon), one-turn cost changes (the next spell
  or secret this turn, the opponent's spells next turn), and cheaper or dearer copies of a
  card drawn or returned to the hand.

Also: healing that deals damage instead (Auchenai Soulpriest's flag), a friendly minion's
attack as damage to a group (Shadowflame), a weapon's battlecry and combo (Perdition's Blade).

Not in the vocabulary (``CARDS.md`` names each card and phrase): generated cards with text
of their own (Ysera's Dream cards, Gelbin's inventions, the Power Chord cards), doubled
damage and healing (Prophet Velen), an enraged weapon bonus (Spiteful Smith), a hero
replaced (Lord Jaraxxus), a turn timer (Nozdormu).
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
(TAUNT, CHARGE, SHIELD, WINDFURY, STEALTH, CANT_ATTACK, FREEZER, ELUSIVE, IMMUNE_ATTACKING,
 POISON, BLUNTS, HEAL_HURTS) = (1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048)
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
 OPP_WEAPON_DUR, COUNTER, REDIRECT, NEW_TARGET, COPY_MINION, RESURRECT, BOUNCE_COST, ADD_CARD,
 DESTROY_SECRETS, INSTEAD, IF_SECRET, COST_MOD, DRAW_CHEAPER, IMMUNE, TRACK, SUMMON_ONE_OF,
 RACE_BUFF, GAIN_WEAPON_ATK, IF_ENEMY_MINIONS, SET_HERO_HP, DRAW_CHANCE, LOSE_SHIELDS,
 PER_SHIELD, ADD_CARD_OPP, COPY_SPELL_OTHER, BECOME_COPY, TRANSFORM_RANDOM, SPELL_DAMAGE_BUFF,
 UPGRADE, SWAP_HAND, BETRAY, DEVOUR_ADJACENT, GIVE_DEATHRATTLE, GIVE_REBIRTH, SUMMON_CARD,
 SHADOWFORM, SUMMON_DEMON_IF_DEAD, DOOM, DAMAGE_COUNT, CONCEAL, SHOUT, BORROW, DIES_AT_END,
 RETURN_NEXT_TURN, GIVE_WHENEVER, SACRIFICE) = range(101)
#: ops whose chosen target should be an enemy (the agents pick by this)
HOSTILE = frozenset({DAMAGE, DESTROY, FREEZE, SILENCE, TRANSFORM, SET_ATK, SET_HP, STEAL,
                     SPLIT, DAMAGE_HERO_ATK, DAMAGE_ARMOR, DAMAGE_DRAWN_COST, INSTEAD, BETRAY,
                     DOOM, BORROW})
# conditions of "if ..., deal $N damage instead"
IF_BEAST, IF_LOW_HEALTH, IF_FROZEN, IF_FRIENDLY_DEMON = 1, 2, 3, 4
INSTEAD_IF = {"you control a beast": IF_BEAST, "you have 12 or less health": IF_LOW_HEALTH,
              "it was already frozen": IF_FROZEN, "it's a friendly demon": IF_FRIENDLY_DEMON}

# selectors: who an effect touches
(CHOSEN, ENEMY_HERO, OWN_HERO, SELF, ENEMY_MINIONS, ENEMIES, MINIONS, CHARACTERS,
 OTHER_CHARACTERS, FRIENDLY_MINIONS, FRIENDLY_CHARACTERS, OTHER_FRIENDLY_MINIONS, ADJACENT,
 RANDOM_ENEMY_MINION, RANDOM_ENEMY, OTHER_MINIONS, BOTH, RANDOM_OTHER_FRIEND,
 CHOSEN_ADJACENT, OTHER_ENEMIES, RANDOM_HURT_FRIEND) = range(1, 22)

# secret triggers: what of the opponent's sets a secret off (the subject becomes CHOSEN)
(HERO_ATTACKED, MINION_ATTACKS_HERO, ENEMY_MINION_ATTACKS, MINION_ATTACKED, ENEMY_ATTACKS,
 MINION_PLAYED, SPELL_CAST, SPELL_ON_MINION, FRIEND_DIES, FATAL, HERO_DAMAGED) = range(1, 12)
SECRET_TRIGGERS = {
    "when your hero is attacked": HERO_ATTACKED, "as soon as your hero is attacked": HERO_ATTACKED,
    "when an enemy attacks your hero": HERO_ATTACKED, "when a minion attacks your hero":
    MINION_ATTACKS_HERO, "when an enemy minion attacks": ENEMY_MINION_ATTACKS,
    "when one of your minions is attacked": MINION_ATTACKED, "when an enemy attacks":
    ENEMY_ATTACKS, "after your opponent plays a minion": MINION_PLAYED,
    "when your opponent plays a minion": MINION_PLAYED, "when your opponent casts a spell":
    SPELL_CAST, "when an enemy casts a spell on a minion": SPELL_ON_MINION,
    "when a friendly minion dies": FRIEND_DIES, "when your hero takes fatal damage": FATAL,
    "when your hero takes damage": HERO_DAMAGED,
}

# "whenever" events: (event, whose, condition) -> effects, the subject of the event CHOSEN
(EV_SPELL, EV_SPELL_AFTER, EV_PLAY, EV_SUMMON, EV_DIES, EV_DAMAGED, EV_HEALED, EV_SECRET,
 EV_TURN_END, EV_HERO_ATTACKS, EV_REVEALED, EV_MINION_ATTACKS) = range(1, 13)
OWN, ANY, ITSELF = 0, 1, 2  # whose events: its owner's, anyone's, its own

# aura scopes: which minions an aura reaches
(AURA_ADJACENT, AURA_OTHER_FRIENDS, AURA_FRIENDS, AURA_OTHERS, AURA_PER_OTHER,
 AURA_IF_WEAPON, AURA_ATK_IS_HP) = range(1, 8)

# what a card's own cost counts down by: each other minion, each other card in hand, each
# damage of its hero, each attack of its weapon
PER_MINION, PER_HAND_CARD, PER_HERO_DAMAGE, PER_WEAPON_ATK = range(1, 5)
# what a cost change reaches (besides minions and spells by kind): secrets
SECRETS = 3

# chosen-target kinds: which characters may be chosen
ANY_CHAR, ANY_MINION, ENEMY_CHAR, ENEMY_MINION, FRIENDLY_MINION, HERO = 1, 2, 3, 4, 5, 6
# conditions on a chosen or random target: (kind, value)
ATK_LE, ATK_GE, DAMAGED, UNDAMAGED, RACE, TAUNTED, IS_MINION, OVERLOADS = 1, 2, 3, 4, 5, 6, 7, 8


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
                 "basic", "enrage", "choices", "secret", "whenever", "aura", "cost_aura",
                 "self_cost")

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
        self.secret: tuple | None = None  # (trigger, effects)
        self.whenever: tuple = ()  # ((event, whose, cond, effects), ...)
        self.aura: tuple | None = None  # (scope, race, atk, hp, flags)
        self.cost_aura: tuple | None = None  # (whose, kind, delta, floor, first of the turn)
        self.self_cost = 0  # PER_MINION, ...: its cost is (1) less per each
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
    if m := re.fullmatch(r"the next (secret|spell) you (?:play|cast) this turn costs "
                         r"\((\d+)\)( less)?", s):
        what = SECRETS if m[1] == "secret" else SPELL
        # (COST_MOD, 0, delta, (what, to zero, once), for the opponent's next turn)
        return [(COST_MOD, 0, -int(m[2]) if m[3] else 0, (what, not m[3], True), 0)]
    if s == "enemy spells cost (0) next turn":
        return [(COST_MOD, 0, 0, (SPELL, True, False), 1)]
    if m := re.fullmatch(r"give a beast \+(\d+) attack and immune this turn", s):
        sel = st.choose(FRIENDLY_MINION, (RACE, "beast"))
        return [(TEMP_ATK, sel, int(m[1]), 0, 0), (IMMUNE, sel, 0, 0, 0)]
    if s == "look at the top 3 cards of your deck":
        return [(TRACK, 0, 3, 0, 0)]
    if s == "draw one and discard the others":  # done by TRACK
        return []
    if s == "summon a random beast companion":
        return [(SUMMON_ONE_OF, 0, 0, 0, companions())]
    if m := re.fullmatch(r"gain \+(\d+) durability", s):
        return [(WEAPON_BUFF, 0, 0, int(m[1]), 0)]
    if m := re.fullmatch(r"give (all other murlocs|your totems) \+(\d+) (attack|health)", s):
        n = int(m[2])
        atk, hp = (n, 0) if m[3] == "attack" else (0, n)
        mine, race = (0, "murloc") if m[1] == "all other murlocs" else (1, "totem")
        return [(RACE_BUFF, mine, atk, hp, race)]
    if s == "destroy a murloc and gain +2/+2":
        return [(DESTROY, st.choose(ANY_MINION, (RACE, "murloc")), 0, 0, 0),
                (BUFF, SELF, 2, 2, 0)]
    if s == "gain attack equal to the attack of your weapon":
        return [(GAIN_WEAPON_ATK, SELF, 0, 0, 0)]
    if m := re.fullmatch(r"if your opponent has (\d+) or more minions, take control of one at "
                         r"random", s):
        return [(IF_ENEMY_MINIONS, 0, int(m[1]), 0,
                 ((STEAL, RANDOM_ENEMY_MINION, 0, None, 1),))]
    if m := re.fullmatch(r"set a hero's remaining health to (\d+)", s):
        return [(SET_HERO_HP, st.choose(HERO), int(m[1]), 0, 0)]
    if m := re.fullmatch(r"you have a (\d+)% chance to draw an extra card", s):
        return [(DRAW_CHANCE, 0, int(m[1]), 0, 0)]
    if s == "all minions lose divine shield":
        return [(LOSE_SHIELDS, 0, 0, 0, 0)]
    if m := re.fullmatch(r"gain \+(\d+)/\+(\d+) for each shield lost", s):
        return [(PER_SHIELD, SELF, int(m[1]), int(m[2]), 0)]
    if m := re.fullmatch(r"give your opponent (\d+) bananas", s):
        return [(ADD_CARD_OPP, 0, int(m[1]), 0, bananas())]
    if s == "put a copy into the other player's hand":
        return [(COPY_SPELL_OTHER, CHOSEN, 0, 0, 0)]
    if s == "choose a minion and become a copy of it":
        return [(BECOME_COPY, st.choose(ANY_MINION), 0, 0, 0)]
    if m := re.fullmatch(r"transform another random minion into a (\d+/\d+) [a-z]+ or a "
                         r"(\d+/\d+) [a-z]+", s):
        return [(TRANSFORM_RANDOM, 0, 0, 0, (_stats(m[1]), _stats(m[2])))]
    if m := re.fullmatch(r"give adjacent minions spell damage \+(\d+)", s):
        return [(SPELL_DAMAGE_BUFF, ADJACENT, int(m[1]), 0, 0)]
    if s == "if you have a weapon, give it +1/+1":
        return [(UPGRADE, 0, 1, 1, 0)]
    if m := re.fullmatch(r"otherwise equip a (\d+/\d+) weapon", s):
        return [(EQUIP, 0, *_stats(m[1]), 0)]  # run by UPGRADE when there is no weapon
    if s == "swap this minion with a random one in your hand":
        return [(SWAP_HAND, SELF, 0, 0, 0)]
    if m := re.fullmatch(r"restore ([#\d]+) health to a damaged friendly character", s):
        return [(HEAL, RANDOM_HURT_FRIEND, _n(m[1]), 0, 0)]
    if s == "force an enemy minion to deal its damage to the minions next to it":
        return [(BETRAY, st.choose(ENEMY_MINION), 0, 0, 0)]
    if s == "destroy both adjacent minions and gain their attack and health":
        return [(DEVOUR_ADJACENT, SELF, 0, 0, 0)]
    if m := re.fullmatch(r"give your minions the deathrattle to (.+)", s):
        inner = triggered(m[1], st.card)
        if any(e[1] in (CHOSEN, SELF, ADJACENT) for e in inner):
            raise Unsupported(f"'{s}'")
        return [(GIVE_DEATHRATTLE, FRIENDLY_MINIONS, 0, 0, inner)]
    if s == "choose a minion":  # the next sentence says what happens to it
        st.choose(ANY_MINION)
        return []
    if s == "when that minion is destroyed, return it to the battlefield":
        if not st.target:
            raise Unsupported(f"'{s}'")
        return [(GIVE_REBIRTH, CHOSEN, 0, 0, 0)]
    if m := re.fullmatch(r"your hero power becomes 'deal (\d+) damage' if already in "
                         r"shadowform: (\d+) damage", s):
        return [(SHADOWFORM, 0, int(m[1]), int(m[2]), 0)]
    if s == "if it dies, summon a random demon":
        return [(SUMMON_DEMON_IF_DEAD, 0, 0, 0, 0)]
    if s == "choose an enemy minion":  # the next sentence says what happens to it
        st.choose(ENEMY_MINION)
        return []
    if s == "at the start of your turn, destroy it":
        if not st.target:
            raise Unsupported(f"'{s}'")
        return [(DOOM, CHOSEN, 0, 0, 0)]
    if s == "give your minions stealth until your next turn":
        return [(CONCEAL, FRIENDLY_MINIONS, 0, 0, 0)]
    if s == "your minions can't be reduced below 1 health this turn":
        return [(SHOUT, 0, 0, 0, 0)]
    if m := re.fullmatch(r"gain control of an enemy minion with (\d+) or less attack until end "
                         r"of turn", s):
        return [(BORROW, st.choose(ENEMY_MINION, (ATK_LE, int(m[1]))), 0, 0, 0)]
    if m := re.fullmatch(r"give a friendly minion \+(\d+)/\+(\d+) until end of turn", s):
        sel = st.choose(FRIENDLY_MINION)
        return [(BUFF, sel, int(m[1]), int(m[2]), 0), (DIES_AT_END, sel, 0, 0, 0)]
    if s == "return this to your hand next turn":
        return [(RETURN_NEXT_TURN, 0, 0, 0, st.card)]
    if s == "whenever it attacks, draw a card":
        if not st.target:
            raise Unsupported(f"'{s}'")
        return [(GIVE_WHENEVER, CHOSEN, 0, 0,
                 ((EV_MINION_ATTACKS, ITSELF, None, ((DRAW, 0, 1, 0, 0),)),))]
    if s == "destroy a friendly minion and deal its attack damage to all enemy minions":
        return [(SACRIFICE, st.choose(FRIENDLY_MINION), 0, True, ENEMY_MINIONS)]
    if s == "destroy all enemy secrets":
        return [(DESTROY_SECRETS, 0, 0, 0, 0)]
    if m := re.fullmatch(r"gain \+(\d+)/\+(\d+)", s):
        return [(BUFF, SELF, int(m[1]), int(m[2]), 0)]
    if m := re.fullmatch(r"gain \+(\d+) attack( this turn)?", s):
        return [(TEMP_ATK if m[2] else BUFF, SELF, int(m[1]), 0, 0)]
    if m := re.fullmatch(r"add an? '([a-z ]+)' spell to your hand", s):
        return [(ADD_CARD, 0, 1, 0, m[1])]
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
    if s == "return a friendly minion to your hand":
        s = "return a friendly minion from the battlefield to your hand"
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
        s = s.strip()
        if not s:
            continue
        if m := re.fullmatch(r"if ([a-z0-9' ]+), deal (\$\d+)(?: damage)? instead", s):
            # the sentence before, or this damage when the condition holds (on its target)
            if m[1] not in INSTEAD_IF or not out or any(e[1] != CHOSEN for e in out):
                raise Unsupported(f"'{s}'")
            out = [(INSTEAD, CHOSEN, _n(m[2]), INSTEAD_IF[m[1]], tuple(out))]
            continue
        if m := re.fullmatch(r"if (it's a friendly demon), give it \+(\d+)/\+(\d+) instead", s):
            if not out or any(e[1] != CHOSEN for e in out):
                raise Unsupported(f"'{s}'")
            buff = ((BUFF, CHOSEN, int(m[2]), int(m[3]), 0),)
            out = [(INSTEAD, CHOSEN, buff, INSTEAD_IF[m[1]], tuple(out))]
            continue
        if m := re.fullmatch(r"(?:that card|it) costs \((\d+)\) less", s):
            # the card just drawn, or the minion just returned to the hand
            if out == [(DRAW, 0, 1, 0, 0)]:
                out = [(DRAW_CHEAPER, 0, int(m[1]), 0, 0)]
            elif len(out) == 1 and out[0][0] == BOUNCE and out[0][1] == CHOSEN:
                out = [(BOUNCE_COST, CHOSEN, -int(m[1]), 0, 0)]
            else:
                raise Unsupported(f"'{s}'")
            continue
        if s in ("then, it dies", "horribly") and out and out[-1][0] == DIES_AT_END:
            continue  # said by DIES_AT_END (Power Overwhelming)
        out.extend(sentence(s, st))
        if len(out) >= 2 and out[-2][0] == UPGRADE and out[-1][0] == EQUIP:
            # "if you have a weapon, give it +1/+1. otherwise equip a 1/3 weapon"
            out[-2:] = [(UPGRADE, 0, out[-2][2], out[-2][3], out[-1][2:4])]
    return tuple(out)


SECTION = re.compile(r"\b(battlecry|deathrattle|combo|overload|secret|enrage|choose one)\s*[:-]"
                     r"\s*")
TRIGGER = re.compile(r"at the (start|end) of your turn, (.+)")
COST_AURA = re.compile(r"(all|your) (minions|spells) cost \((\d+)\) (more|less)"
                       r"(?:, but not less than \((\d+)\))?")
SELF_COST = {
    "costs (1) less for each other minion on the battlefield": PER_MINION,
    "costs (1) less for each other card in your hand": PER_HAND_CARD,
    "costs (1) less for each damage your hero has taken": PER_HERO_DAMAGE,
}
IF_SECRET_AT_END = re.compile(r"if you control a secret at the end of your turn, (.+)")
WHENEVER = re.compile(r"((?:whenever|after|at the end of) [^,]+), (.+)")
#: "whenever" and "after" phrases: (event, whose, condition on the event's subject)
EVENTS = {
    "whenever you cast a spell": (EV_SPELL, OWN, None),
    "whenever a player casts a spell": (EV_SPELL, ANY, None),
    "after you cast a spell": (EV_SPELL_AFTER, OWN, None),
    "whenever you play a card": (EV_PLAY, OWN, None),
    "whenever you play a card with overload": (EV_PLAY, OWN, (OVERLOADS, 0)),
    "whenever you summon a beast": (EV_SUMMON, OWN, (RACE, "beast")),
    "after you summon a minion": (EV_SUMMON, OWN, None),
    "whenever a murloc is summoned": (EV_SUMMON, ANY, (RACE, "murloc")),
    "whenever you summon a minion with 3 or less attack": (EV_SUMMON, OWN, (ATK_LE, 3)),
    "whenever a friendly beast dies": (EV_DIES, OWN, (RACE, "beast")),
    "after a friendly minion dies": (EV_DIES, OWN, None),
    "whenever a minion dies": (EV_DIES, ANY, None),
    "whenever this minion takes damage": (EV_DAMAGED, ITSELF, None),
    "whenever a friendly minion takes damage": (EV_DAMAGED, OWN, None),
    "whenever a minion takes damage": (EV_DAMAGED, ANY, None),
    "whenever a character is healed": (EV_HEALED, ANY, None),
    "whenever a minion is healed": (EV_HEALED, ANY, (IS_MINION, 0)),
    "whenever a secret is played": (EV_SECRET, ANY, None),
    "at the end of each turn": (EV_TURN_END, ANY, None),
    "whenever your hero attacks": (EV_HERO_ATTACKS, OWN, None),
    "whenever a secret is revealed": (EV_REVEALED, OWN, None),
}
AURA = re.compile(r"(your other|your|all other|adjacent) (minions|beasts|murlocs|pirates) have "
                  r"(.+)")
AURA_SCOPES = {"your other": AURA_OTHER_FRIENDS, "your": AURA_FRIENDS, "all other": AURA_OTHERS,
               "adjacent": AURA_ADJACENT}
#: sentences of a triggered text about the event's subject ("it"), which becomes CHOSEN
IT = {
    "give it charge": ((BUFF, CHOSEN, 0, 0, CHARGE),),
    "destroy it": ((DESTROY, CHOSEN, 0, 0, 0),),
    "summon a copy of it": ((COPY_MINION, CHOSEN, 0, 0, 0),),
    "counter it": ((COUNTER, 0, 0, 0, 0),),
    "reduce its health to 1": ((SET_HP, CHOSEN, 1, 0, 0),),
    "return it to its owner's hand. it costs (2) more": ((BOUNCE_COST, CHOSEN, 2, 0, 0),),
    "instead it attacks another random character": ((REDIRECT, CHOSEN, 0, 0, 0),),
    "return it to life with 1 health": ((RESURRECT, CHOSEN, 1, 0, 0),),
    "prevent it and become immune this turn": ((IMMUNE, OWN_HERO, 0, 0, 0),),
    "deal that much damage to the enemy hero": ((DAMAGE_COUNT, ENEMY_HERO, 0, 0, 0),),
    "restore #2 health to it": ((HEAL, CHOSEN, 2, 0, 0),),
    "put a copy into the other player's hand": ((COPY_SPELL_OTHER, CHOSEN, 0, 0, 0),),
    "give it +1/+1 and this loses 1 durability": ((BUFF, CHOSEN, 1, 1, 0),
                                                   (WEAPON_BUFF, 0, 0, -1, 0)),
}


def triggered(body: str, card: Card) -> tuple:
    """The effects of a secret's or a "whenever" trigger's text: no target is chosen; "it" is
    the event's subject (CHOSEN when the effects run)."""
    body = body.strip().rstrip(".").strip()
    if body in IT:
        return IT[body]
    if m := re.fullmatch(r"deal (\$\d+) damage to it", body):
        return ((DAMAGE, CHOSEN, _n(m[1]), True, 1),)
    if m := re.fullmatch(r"summon an? (\d+/\d+)(?: [a-z]+)? as the new target", body):
        atk, hp = _stats(m[1])
        return ((NEW_TARGET, 0, atk, hp, 0),)
    st = _Parse(card)
    found = effects(body, st)
    if st.target or any(e[1] == CHOSEN for e in found):
        raise Unsupported(f"'{body}'")
    return found


def parse(card: Card) -> None:
    """Fill ``card``'s keywords and effects from its text; raise Unsupported on the rest."""
    text = normalise(card.text).replace(".' ", "' ")  # a full stop in quotes ends nothing
    if m := re.fullmatch(r'give your minions "deathrattle: (.+?)\.?"\.?', text):
        text = f"give your minions the deathrattle to {m[1]}"  # not the card's own
    parts = SECTION.split(text)
    head, sections = parts[0].strip(" ."), list(zip(parts[1::2], parts[2::2], strict=True))
    st = _Parse(card)
    if card.kind == SPELL:
        card.effects = effects(head, st) if head else ()
        if not card.effects and not any(k in ("choose one", "secret") for k, _ in sections):
            raise Unsupported("a spell with no effect")
    elif head:
        for s in re.split(r"\.\s*", head):
            s = s.strip(" ,")
            if not s:
                continue
            if m := re.fullmatch(r"spell damage \+(\d+)", s):
                card.spell_damage = int(m[1])
            elif s == "can't attack":
                card.flags |= CANT_ATTACK
            elif s == "your hero is immune while attacking" and card.kind == WEAPON:
                card.flags |= IMMUNE_ATTACKING
            elif s == "destroy any minion damaged by this minion":
                card.flags |= POISON
            elif s == "freeze any character damaged by this minion":
                card.flags |= FREEZER
            elif (m := WHENEVER.fullmatch(s)) and m[1] in EVENTS:
                card.whenever += ((*EVENTS[m[1]], triggered(m[2], card)),)
            elif m := AURA.fullmatch(s):
                atk, hp, flags = _buff(m[3])
                card.aura = (AURA_SCOPES[m[1]], "" if m[2] == "minions" else m[2][:-1], atk, hp,
                             flags)
            elif s == "this minion's attack is always equal to its health":
                card.aura = (AURA_ATK_IS_HP, "", 0, 0, 0)
            elif s == "attacking a minion costs 1 attack instead of 1 durability" \
                    and card.kind == WEAPON:
                card.flags |= BLUNTS
            elif s == "your cards and powers that restore health now deal damage instead":
                card.flags |= HEAL_HURTS
            elif s == "has charge while you have a weapon equipped":
                card.aura = (AURA_IF_WEAPON, "", 0, 0, CHARGE)
            elif m := re.fullmatch(r"has \+(\d+) attack for each other (murloc) on the "
                                   r"battlefield", s):
                card.aura = (AURA_PER_OTHER, m[2], int(m[1]), 0, 0)
            elif m := COST_AURA.fullmatch(s):
                whose = ANY if m[1] == "all" else OWN
                kind = MINION if m[2] == "minions" else SPELL
                delta = _n(m[3]) * (1 if m[4] == "more" else -1)
                card.cost_aura = (whose, kind, delta, int(m[5] or 0), False)
            elif m := re.fullmatch(r"the first minion you play each turn costs \((\d+)\) less", s):
                card.cost_aura = (OWN, MINION, -int(m[1]), 0, True)
            elif s in SELF_COST:
                card.self_cost = SELF_COST[s]
            elif s == "taunt costs (1) less per attack of your weapon":
                card.flags |= TAUNT
                card.self_cost = PER_WEAPON_ATK
            elif m := IF_SECRET_AT_END.fullmatch(s):
                card.end_turn = ((IF_SECRET, 0, 0, 0, triggered(m[1], card)),)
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
            instead = " instead" in body  # the combo replaces the base effects, else adds
            body = body.replace(" instead", "")
            if body.startswith("+"):  # "give a minion +2 attack. combo: +4 attack instead."
                body = "give a minion " + body
            if re.fullmatch(r"deal \$?\d+\.?", body):  # "combo: deal 2 instead"
                body = body.rstrip(".") + " damage"
            combo = effects(body, st)
            card.combo = combo if instead else card.effects + combo
        elif key == "secret" and card.kind == SPELL and not head:
            m = re.fullmatch(r"([^,]+), (.+)", body)
            if not m or m[1] not in SECRET_TRIGGERS:
                raise Unsupported(f"'secret: {body}'")
            card.secret = (SECRET_TRIGGERS[m[1]], triggered(m[2], card))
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
    if card.kind == SPELL and card.whenever:
        raise Unsupported("a spell with a 'whenever' trigger")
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


@cache
def shadow_power(n: int) -> Card:
    """Shadowform's hero power: a 2-mana spell, deal ``n`` damage."""
    card = Card({"id": f"power_shadow_{n}", "dbf": 0, "name": "Mind Spike" if n == 2 else
                 "Mind Shatter", "class": "priest", "type": "spell", "rarity": "free",
                 "cost": 2, "atk": 0, "health": 0, "text": f"Deal {n} damage."}, -1)
    assert card.supported, card.reason
    return card


@cache
def bananas() -> Card:
    """King Mukla's Bananas: a 1-mana spell, give a minion +1/+1."""
    card = Card({"id": "bananas", "dbf": 0, "name": "Bananas", "class": "neutral",
                 "type": "spell", "rarity": "free", "cost": 1, "atk": 0, "health": 0,
                 "text": "Give a minion +1/+1."}, -1)
    assert card.supported, card.reason
    return card


@cache
def companions() -> tuple[Card, ...]:
    """Animal Companion's three beasts: Huffer, Leokk, Misha."""
    out = []
    for name, atk, hp, text in (("Huffer", 4, 2, "<b>Charge</b>"),
                                ("Leokk", 2, 4, "Your other minions have +1 Attack."),
                                ("Misha", 4, 4, "<b>Taunt</b>")):
        card = Card({"id": f"companion_{name.lower()}", "dbf": 0, "name": name,
                     "class": "hunter", "type": "minion", "rarity": "free", "cost": 3,
                     "atk": atk, "health": hp, "race": "beast", "text": text}, -1)
        assert card.supported, (name, card.reason)
        out.append(card)
    return tuple(out)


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
