"""The Hearthstone rules engine: a duel between two decks played by two agents.

Pure Python built for speed: slots classes, shared immutable card records
(:class:`~.cards.Card`), no copies of the game state, no exceptions in the normal flow,
one :class:`random.Random` per duel (so a duel is a function of its decks, agents and seed).

Rules: heroes have 30 health and armour; mana crystals grow by one a turn up to 10;
Overload locks crystals next turn; each turn starts with a draw; drawing from an empty deck
deals fatigue damage 1, 2, 3, ...; a card drawn into a full hand (10) is burnt; a board
holds 7 minions; minions cannot attack the turn they arrive unless they have Charge; the
first player starts with 3 cards, the second with 4 and The Coin; each class has its hero
power (2 mana, once a turn); weapons give the hero attack and lose durability as it attacks;
Taunt, Charge, Divine Shield, Windfury, Stealth, Spell Damage, Freeze, Enrage. The game ends
when a hero dies (both: a draw) or after ``max_turns`` turns in all (a draw).

Secrets: a secret spell goes up hidden (at most one copy of a secret, at most 5) and is set
off, once, by its trigger on the opponent's turn only, then removed (``reveal``): before an
attack (it may kill or return the attacker, which cancels the attack, or give it a new
target), when a spell is cast (before it resolves: it may be countered, or a spell on a
minion given a new target), after a minion is played (after its battlecry), when a friendly
minion dies, when a blow would kill the hero. Secrets of one event go off in the order
played.

"Whenever" triggers (``fire``): every event (a spell cast, a card played, a minion summoned,
dead, damaged or attacking, a character healed, a secret played or revealed, the hero
attacking, a turn's end) runs, in board order (the current player's minions first, each
player's weapon after its minions), the triggers that listen to it, each once per event;
a minion does not hear its own summoning; one dying of a blow still hears its own damage.
The scan only starts once a minion or weapon with such a trigger has come (``Game.hooks``).

Auras (``refresh_auras``): each minion holds what the auras on the board give it (attack,
health, Charge) and is brought up to date whenever deaths are resolved, so after each card,
attack, hero power and turn trigger: a bonus disappears with its source (lost health lowers
health only to the new maximum). Cost changes (``cost``): cost auras of both boards, a card's
own count-down, this turn's one-use discounts, and the opponent's "next turn" ones; never
below 0. Immune characters take no damage (this turn; a weapon's "immune while attacking").
Effects that last: Stealth until its owner's next turn (Conceal), control until the end of the
turn (Shadow Madness), death at the end of the turn (Power Overwhelming) or at the start of
the caster's next turn (Corruption), a card back to the hand next turn (Headcrack), minions
that cannot drop below 1 health this turn (Commanding Shout).

Simplifications, all deliberate: minions are always placed at the right end of the board;
a battlecry whose agent finds no target it wants does nothing (the real game forces a target
when one exists); deaths are resolved after each card, attack, hero power and turn trigger,
in board order, the current player's minions first; a weapon equipped in the middle of a
turn does not add a Windfury attack that turn; auras change only when deaths are resolved (not
in the middle of a card's effects), and a lost Charge aura does not put a minion back to
sleep; a secret's copy of a minion (Mirror Entity) or a minion returned to life (Redemption)
is a fresh copy of the card, without buffs, and so is Faceless Manipulator's; a "whenever it
attacks" trigger given to a minion (Blessing of Wisdom) draws for the minion's owner; Tracking
keeps the dearest of the three cards its owner could play next turn (else the cheapest);
a minion swapped in from the hand (Alarm-o-Bot) is not "summoned" for the triggers.

Where it lives: :mod:`.state` (the game, players, minions, the limits), :mod:`.actions`
(the basic actions, deaths, triggers, secrets, auras, and the interpreter ``run``),
:mod:`.effects` (one handler per op, the table ``HANDLERS``), :mod:`.targeting` (one rule per
selector, the table ``SELECTORS``, and the targets a player may choose), :mod:`.turns` (the
player's actions, costs, the turn loop). This module gathers their public names: what the
agents, the evaluator and the tests import.

Hot paths (profiled with cProfile): the agents' card choice and attack loops, and death
resolution, which reads a ``dead`` flag that every way of dying sets instead of scanning
health. Card records are shared and read-only; a duel allocates only its minions and lists.
"""

from __future__ import annotations

from . import effects  # noqa: F401  (fills actions.HANDLERS: one handler per op)
from .actions import (
    HANDLERS,
    destroy,
    draw,
    fire,
    freeze,
    heal,
    heal_hurts,
    hit,
    hit_hero,
    refresh_auras,
    resolve_deaths,
    reveal,
    run,
    silence,
    summon,
)
from .cards import by_name, costlier, demons
from .state import (
    BOARD_LIMIT,
    HAND_LIMIT,
    MAX_MANA,
    MAX_SECRETS,
    MAX_TURNS,
    START_HEALTH,
    Game,
    Minion,
    Player,
)
from .targeting import SELECTORS, matches, select, targets
from .turns import (
    attack,
    can_add_secret,
    can_play,
    cost,
    end_turn,
    play,
    play_game,
    start_turn,
    use_power,
)

__all__ = [
    "BOARD_LIMIT", "HANDLERS", "HAND_LIMIT", "MAX_MANA", "MAX_SECRETS", "MAX_TURNS",
    "SELECTORS", "START_HEALTH", "Game", "Minion", "Player", "attack", "by_name", "can_add_secret",
    "can_play", "cost", "costlier", "demons", "destroy", "draw", "end_turn", "fire", "freeze",
    "heal", "heal_hurts", "hit", "hit_hero", "matches", "play", "play_game", "refresh_auras",
    "resolve_deaths", "reveal", "run", "select", "silence", "start_turn", "summon", "targets",
    "use_power",
]
