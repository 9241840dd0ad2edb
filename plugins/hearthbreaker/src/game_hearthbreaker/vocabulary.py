"""The words card text compiles to: card kinds, keywords, effect ops, selectors, events,
secret triggers, conditions, aura scopes, each an :class:`enum.IntEnum`.

An effect is a tuple ``(op, selector, a, b, c)``: an :class:`Op`, a :class:`Sel` (who it
touches; 0 when the op names no character, or says whom in its arguments) and three arguments
whose meaning is the op's (each handler's docstring in :mod:`.effects` says it). Card records
(:class:`~.cards.Card`) hold tuples of effects; the engine runs them (:func:`.actions.run`).

Compiled card data holds plain ``int`` numbers, the same numbers as before these enums existed
(the old ``range(101)``): a member equals its number (``Op.DAMAGE == 0``), and :func:`named`
gives the members back to print a card's effects by name. The phrase rules write members;
:func:`numbers` turns them into plain numbers when a card is parsed. Why not keep the members:
CPython 3.11 compares two exact ``int`` in one specialised instruction and an ``IntEnum``
through the generic path (~7 ns more a comparison), and the agents and the engine compare card
data thousands of times a duel (measured: 1.5 % of the duel time). For the same reason the
bare names at the end of this module (``DAMAGE``, ``CHOSEN``, ``EV_SPELL``,
``AURA_ADJACENT``...) are the members' numbers, which the hot paths read (a member looked up on
its class, ``Op.DAMAGE``, costs ~75 ns on Python 3.11, a module global ~6 ns).

Keyword flags are plain ``int`` bits, not an ``IntFlag``: ``flags |= TAUNT`` on an
``IntFlag`` runs Python code and returns an ``IntFlag``, on every buff of every duel.

The vocabulary, by where it is used. Keywords: Taunt, Charge, Divine Shield, Windfury, Stealth,
Spell Damage +N, Overload: (N), "Can't attack", Freeze on damage (Water Elemental), Poisonous
("destroy any minion damaged by this minion"), a weapon's "immune while attacking" and
Gorehowl's "attacking a minion costs 1 attack". Effects (:class:`Op`): damage, heal, draw
(self, opponent, both), summon (for you or for your opponent), buff (attack, health,
keywords), attack this turn (minions, hero), armour, destroy (with an attack or damage
condition), freeze, silence, immune this turn, equip a weapon, buff or destroy a weapon, mana
crystals (empty, this turn only, for the opponent), transform, set attack or health, double
attack or health, discard, add a named or generated card to the hand (yours or the
opponent's), look at the top cards of the deck and keep one, summon one of several minions,
give minions a deathrattle or a "whenever" trigger, give Stealth until your next turn,
control a minion or buff one until the end of the turn, destroy one at the start of your next
turn, replace the hero power, and "X. if COND, deal $N damage (or buff) instead"
(:class:`InsteadIf`). They run as a battlecry, a spell, a combo, a deathrattle, or a trigger
at the start or end of its owner's turn. A chosen target (:class:`Target`, with a
:class:`Cond`) is shared by all the effects of a card that name it (:data:`CHOSEN`).

- **Secrets** (``Card.secret = (trigger, effects)``): a :class:`Trigger` on the opponent's
  turn; the trigger's subject becomes CHOSEN.
- **"Whenever" and "after" triggers** (``Card.whenever``): (:class:`Event`,
  :class:`Whose`, condition, effects), the event's subject CHOSEN.
- **Auras** (``Card.aura = (scope, race, atk, hp, flags)``, :class:`AuraScope`).
- **Cost changes**: cost auras (``Card.cost_aura = (whose, kind, delta, floor, first)``), a
  card's own count-down (``Card.self_cost``, :class:`SelfCost`), one-turn cost changes
  (:data:`Op.COST_MOD`).
"""

from __future__ import annotations

from enum import IntEnum


class Unsupported(ValueError):
    """A phrase of a card's text outside the vocabulary (the card is left out of the pool)."""


class UnknownWord(LookupError):
    """A number the vocabulary has no meaning for (an op without a handler, a selector without
    a rule): a defect of the engine or of hand-made card data, never of a user's input."""


class Kind(IntEnum):
    """What a card is."""

    MINION = 0
    SPELL = 1
    WEAPON = 2


#: a cost change's reach besides minions and spells (by :class:`Kind`): secrets
SECRETS = 3

# keyword flags (bits of ``Card.flags`` and ``Minion.flags``)
(TAUNT, CHARGE, SHIELD, WINDFURY, STEALTH, CANT_ATTACK, FREEZER, ELUSIVE, IMMUNE_ATTACKING,
 POISON, BLUNTS, HEAL_HURTS) = (1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048)
KEYWORDS = {"taunt": TAUNT, "charge": CHARGE, "divine shield": SHIELD, "windfury": WINDFURY,
            "stealth": STEALTH, "elusive": ELUSIVE}


class Op(IntEnum):
    """What an effect does: one handler each in :mod:`.effects` (``HANDLERS``)."""

    DAMAGE = 0
    HEAL = 1
    DRAW = 2
    DRAW_OPP = 3
    SUMMON = 4
    SUMMON_OPP = 5
    BUFF = 6
    TEMP_ATK = 7
    HERO_ATK = 8
    ARMOR = 9
    DESTROY = 10
    FREEZE = 11
    SILENCE = 12
    EQUIP = 13
    CRYSTAL = 14
    TEMP_MANA = 15
    OPP_CRYSTAL = 16
    WEAPON_DESTROY = 17
    WEAPON_BUFF = 18
    TRANSFORM = 19
    SET_ATK = 20
    SET_HP = 21
    DOUBLE_ATK = 22
    DOUBLE_HP = 23
    DISCARD = 24
    TOTEM = 25
    BOUNCE = 26
    DRAW_IF_DEAD = 27
    DRAW_IF_ALIVE = 28
    SPLIT = 29
    STEAL = 30
    PER_FRIEND = 31
    PER_CARD = 32
    COPY_HAND = 33
    COPY_DECK = 34
    DRAW_RACE = 35
    SWAP = 36
    ATK_TO_HP = 37
    FULL_HEAL = 38
    DESTROY_ALL_BUT_ONE = 39
    LOSE_CRYSTAL = 40
    HAND_UP_TO = 41
    SUMMON_PER_ENEMY = 42
    SUMMON_FILL = 43
    COPY_DECK_MINION = 44
    DESTROY_RACE = 45
    DAMAGE_RANGE = 46
    LOSE_STEALTH = 47
    DISCARD_HAND = 48
    DAMAGE_HERO_ATK = 49
    DAMAGE_ARMOR = 50
    BLADE_FLURRY = 51
    DAMAGE_DRAWN_COST = 52
    DRAW_PER_DAMAGED = 53
    PER_PLAYED = 54
    OPP_WEAPON_DUR = 55
    COUNTER = 56
    REDIRECT = 57
    NEW_TARGET = 58
    COPY_MINION = 59
    RESURRECT = 60
    BOUNCE_COST = 61
    ADD_CARD = 62
    DESTROY_SECRETS = 63
    INSTEAD = 64
    IF_SECRET = 65
    COST_MOD = 66
    DRAW_CHEAPER = 67
    IMMUNE = 68
    TRACK = 69
    SUMMON_ONE_OF = 70
    RACE_BUFF = 71
    GAIN_WEAPON_ATK = 72
    IF_ENEMY_MINIONS = 73
    SET_HERO_HP = 74
    DRAW_CHANCE = 75
    LOSE_SHIELDS = 76
    PER_SHIELD = 77
    ADD_CARD_OPP = 78
    COPY_SPELL_OTHER = 79
    BECOME_COPY = 80
    TRANSFORM_RANDOM = 81
    SPELL_DAMAGE_BUFF = 82
    UPGRADE = 83
    SWAP_HAND = 84
    BETRAY = 85
    DEVOUR_ADJACENT = 86
    GIVE_DEATHRATTLE = 87
    GIVE_REBIRTH = 88
    SUMMON_CARD = 89
    SHADOWFORM = 90
    SUMMON_DEMON_IF_DEAD = 91
    DOOM = 92
    DAMAGE_COUNT = 93
    CONCEAL = 94
    SHOUT = 95
    BORROW = 96
    DIES_AT_END = 97
    RETURN_NEXT_TURN = 98
    GIVE_WHENEVER = 99
    SACRIFICE = 100


class Sel(IntEnum):
    """Who an effect touches: one rule each in :mod:`.targeting` (``SELECTORS``)."""

    CHOSEN = 1  # the card's chosen target, or the subject of the event that set it off
    ENEMY_HERO = 2
    OWN_HERO = 3
    SELF = 4  # the minion whose text it is
    ENEMY_MINIONS = 5
    ENEMIES = 6
    MINIONS = 7
    CHARACTERS = 8
    OTHER_CHARACTERS = 9
    FRIENDLY_MINIONS = 10
    FRIENDLY_CHARACTERS = 11
    OTHER_FRIENDLY_MINIONS = 12
    ADJACENT = 13  # next to the minion whose text it is
    RANDOM_ENEMY_MINION = 14
    RANDOM_ENEMY = 15
    OTHER_MINIONS = 16
    BOTH = 17  # both heroes
    RANDOM_OTHER_FRIEND = 18
    CHOSEN_ADJACENT = 19  # next to the chosen target
    OTHER_ENEMIES = 20  # enemies but the chosen one
    RANDOM_HURT_FRIEND = 21


class Target(IntEnum):
    """Which characters a card's chosen target may be."""

    ANY_CHAR = 1
    ANY_MINION = 2
    ENEMY_CHAR = 3
    ENEMY_MINION = 4
    FRIENDLY_MINION = 5
    HERO = 6


class Cond(IntEnum):
    """A condition on a chosen, random or event target: ``(cond, value)``."""

    ATK_LE = 1
    ATK_GE = 2
    DAMAGED = 3
    UNDAMAGED = 4
    RACE = 5  # value: the race
    TAUNTED = 6
    IS_MINION = 7
    OVERLOADS = 8  # a card with Overload (events about cards)


class InsteadIf(IntEnum):
    """The condition of "X. if COND, deal $N damage (or buff) instead" (:data:`Op.INSTEAD`)."""

    BEAST = 1  # you control a beast
    LOW_HEALTH = 2  # you have 12 or less health
    FROZEN = 3  # the target was already frozen
    FRIENDLY_DEMON = 4  # the target is a friendly demon


class Trigger(IntEnum):
    """What of the opponent's sets a secret off (the subject becomes CHOSEN)."""

    HERO_ATTACKED = 1
    MINION_ATTACKS_HERO = 2
    ENEMY_MINION_ATTACKS = 3
    MINION_ATTACKED = 4
    ENEMY_ATTACKS = 5
    MINION_PLAYED = 6
    SPELL_CAST = 7
    SPELL_ON_MINION = 8
    FRIEND_DIES = 9
    FATAL = 10  # a blow that would kill the hero
    HERO_DAMAGED = 11


class Event(IntEnum):
    """What a "whenever" or "after" trigger listens to (the subject becomes CHOSEN)."""

    SPELL = 1  # before it resolves
    SPELL_AFTER = 2
    PLAY = 3
    SUMMON = 4
    DIES = 5
    DAMAGED = 6
    HEALED = 7
    SECRET = 8  # a secret is played
    TURN_END = 9
    HERO_ATTACKS = 10
    REVEALED = 11  # a secret is revealed
    MINION_ATTACKS = 12


class Whose(IntEnum):
    """Whose events a trigger hears."""

    OWN = 0  # its owner's
    ANY = 1  # anyone's
    ITSELF = 2  # its own (the minion is the subject)


class AuraScope(IntEnum):
    """Which minions an aura reaches."""

    ADJACENT = 1
    OTHER_FRIENDS = 2
    FRIENDS = 3
    OTHERS = 4  # all other minions
    PER_OTHER = 5  # itself: +N attack for each other minion of a race (Old Murk-Eye)
    IF_WEAPON = 6  # itself: Charge while its owner has a weapon (Southsea Deckhand)
    ATK_IS_HP = 7  # itself: attack equal to health (Lightspawn)


class SelfCost(IntEnum):
    """What a card's own cost counts down by: (1) less per each."""

    PER_MINION = 1  # other minion on the battlefield
    PER_HAND_CARD = 2  # other card in hand
    PER_HERO_DAMAGE = 3  # damage its hero has taken
    PER_WEAPON_ATK = 4  # attack of its hero's weapon


#: every vocabulary, and the prefix of its members' bare names below
VOCABULARIES = ((Kind, ""), (Op, ""), (Sel, ""), (Target, ""), (Cond, ""), (InsteadIf, "IF_"),
                (Trigger, ""), (Event, "EV_"), (Whose, ""), (AuraScope, "AURA_"),
                (SelfCost, ""))

# -- bare names: each member's number, in each enum's order (a test checks them) ----------------

MINION, SPELL, WEAPON = map(int, Kind)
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
 RETURN_NEXT_TURN, GIVE_WHENEVER, SACRIFICE) = map(int, Op)
(CHOSEN, ENEMY_HERO, OWN_HERO, SELF, ENEMY_MINIONS, ENEMIES, MINIONS, CHARACTERS,
 OTHER_CHARACTERS, FRIENDLY_MINIONS, FRIENDLY_CHARACTERS, OTHER_FRIENDLY_MINIONS, ADJACENT,
 RANDOM_ENEMY_MINION, RANDOM_ENEMY, OTHER_MINIONS, BOTH, RANDOM_OTHER_FRIEND,
 CHOSEN_ADJACENT, OTHER_ENEMIES, RANDOM_HURT_FRIEND) = map(int, Sel)
ANY_CHAR, ANY_MINION, ENEMY_CHAR, ENEMY_MINION, FRIENDLY_MINION, HERO = map(int, Target)
ATK_LE, ATK_GE, DAMAGED, UNDAMAGED, RACE, TAUNTED, IS_MINION, OVERLOADS = map(int, Cond)
IF_BEAST, IF_LOW_HEALTH, IF_FROZEN, IF_FRIENDLY_DEMON = map(int, InsteadIf)
(HERO_ATTACKED, MINION_ATTACKS_HERO, ENEMY_MINION_ATTACKS, MINION_ATTACKED, ENEMY_ATTACKS,
 MINION_PLAYED, SPELL_CAST, SPELL_ON_MINION, FRIEND_DIES, FATAL, HERO_DAMAGED) = map(int, Trigger)
(EV_SPELL, EV_SPELL_AFTER, EV_PLAY, EV_SUMMON, EV_DIES, EV_DAMAGED, EV_HEALED, EV_SECRET,
 EV_TURN_END, EV_HERO_ATTACKS, EV_REVEALED, EV_MINION_ATTACKS) = map(int, Event)
OWN, ANY, ITSELF = map(int, Whose)
(AURA_ADJACENT, AURA_OTHER_FRIENDS, AURA_FRIENDS, AURA_OTHERS, AURA_PER_OTHER,
 AURA_IF_WEAPON, AURA_ATK_IS_HP) = map(int, AuraScope)
PER_MINION, PER_HAND_CARD, PER_HERO_DAMAGE, PER_WEAPON_ATK = map(int, SelfCost)

#: ops whose chosen target should be an enemy (the agents pick by this)
HOSTILE = frozenset({DAMAGE, DESTROY, FREEZE, SILENCE, TRANSFORM, SET_ATK, SET_HP, STEAL,
                     SPLIT, DAMAGE_HERO_ATK, DAMAGE_ARMOR, DAMAGE_DRAWN_COST, INSTEAD, BETRAY,
                     DOOM, BORROW})


def numbers(value):
    """``value`` with every member in it (inside tuples too) as its plain number."""
    if value.__class__ is tuple:
        return tuple(map(numbers, value))
    if isinstance(value, IntEnum):
        return int(value)
    return value


def spelled(enum: type[IntEnum], number) -> str:
    """``number`` as its member's repr when ``enum`` has one (for error messages)."""
    try:
        return repr(enum(number))
    except ValueError:
        return repr(number)


def _is_effects(value) -> bool:
    return (value.__class__ is tuple and bool(value)
            and all(e.__class__ is tuple and len(e) == 5 and e[0] in _OPS for e in value))


_OPS = frozenset(map(int, Op))
_SELS = frozenset(map(int, Sel))


def named(effects: tuple) -> tuple:
    """``effects`` with their ops and selectors as members, and the effects inside them too
    (to read a card's effects: ``named(card.effects)``)."""
    out = []
    for op, sel, a, b, c in effects:
        if sel in _SELS and op != RACE_BUFF:  # RACE_BUFF's 0 or 1 says whose, not whom
            sel = Sel(sel)
        out.append((Op(op), sel, named(a) if _is_effects(a) else a, b,
                    named(c) if _is_effects(c) else c))
    return tuple(out)
