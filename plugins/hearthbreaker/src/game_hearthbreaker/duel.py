"""The evaluator (``n_duels`` duels per matchup) and the ``mana`` descriptor.

A matchup is played ``n_duels`` times (default 50, the paper's) with fixed seeds: duel ``i``
uses ``random.Random(seed * 1_000_003 + i)`` for the shuffles and every random effect, and
Red goes first in the even duels, Blue in the odd ones. Red's fitness is the mean life
difference, Red's hero health minus Blue's (a dead hero counts 0; armour does not count), in
[-30, 30]; Blue's is its negative (zero-sum). A duel that hits the turn limit is a draw and
scores its life difference like any other. A deck that breaks the deck rules, or a duel that
raises inside the engine, makes the outcome invalid with the reason (never a silent zero).

Features of a valid outcome: ``mana`` (mean and standard deviation of the mana cost of Red's
deck, then of Blue's), ``results`` (shares of duels Red won, drawn, Blue won), ``turns`` (the
mean number of turns, both players' together) and ``minions`` (the share of minion cards in
Red's deck, then Blue's).

The ``mana`` descriptor (Euclidean) is the ``mana`` feature divided by ten: the paper's
descriptor, a deck's mana cost mean and standard deviation. It describes a deck, not the duel,
so it is ``per_side`` (:attr:`game.components.Descriptor.per_side`): a duel's behaviour holds
Red's pair then Blue's (4 numbers, all kept for tournament duels in the run store), and each
side's archives, CVT centroids and K-means task selection see only the 2-D pair of their own
deck, as in the paper (the opponent's pair takes no part in any distance).
"""

from __future__ import annotations

import random
from collections.abc import Sequence

import numpy as np
from game import Descriptor, Evaluator, Matchup, Outcome

from .agents import AGENTS
from .cards import MINION, pool
from .decks import Deck, deck_problem
from .engine import MAX_TURNS, Game, play_game

SEED_STRIDE = 1_000_003


def deck_stats(deck: Deck) -> tuple[float, float, float]:
    """Mean and standard deviation of the deck's mana costs, and its share of minions."""
    by_id = pool().by_id
    costs = np.array([by_id[c].cost for c in deck.cards], dtype=np.float64)
    minions = sum(by_id[c].kind == MINION for c in deck.cards) / len(deck.cards)
    return float(costs.mean()), float(costs.std()), float(minions)


def play_duel(red: Deck, blue: Deck, seed: int, red_first: bool, agents=("trade", "trade"),
              max_turns: int = MAX_TURNS) -> Game:
    """One duel, played to its end; the finished :class:`Game` (``players[0]`` went first)."""
    by_id = pool().by_id
    rng = random.Random(seed)
    r = [by_id[c] for c in red.cards]
    b = [by_id[c] for c in blue.cards]
    agent_r, agent_b = AGENTS[agents[0]](rng), AGENTS[agents[1]](rng)
    if red_first:
        g = Game(r, red.hero, b, blue.hero, rng, max_turns)
        play_game(g, (agent_r, agent_b))
    else:
        g = Game(b, blue.hero, r, red.hero, rng, max_turns)
        play_game(g, (agent_b, agent_r))
    return g


class Duels(Evaluator):
    """``n_duels`` duels of two decks, half with each going first, by ``agent`` agents."""

    phenotype = "hearthstone-deck"
    features = {"mana": 4, "results": 3, "turns": 1, "minions": 2}

    def __init__(self, n_duels: int = 50, max_turns: int = MAX_TURNS, agent: str = "trade"):
        if n_duels < 1:
            raise ValueError(f"domain.n_duels must be at least 1, got {n_duels}")
        if max_turns < 2:
            raise ValueError(f"domain.max_turns must be at least 2, got {max_turns}")
        if agent not in AGENTS:
            raise ValueError(f"domain.agent must be one of {', '.join(AGENTS)}, got {agent!r}")
        self.n_duels, self.max_turns, self.agent = n_duels, max_turns, agent
        self.pool = pool()

    def evaluate(self, matchups: Sequence[Matchup]) -> list[Outcome]:
        """One outcome per matchup, in order."""
        return [self._one(m) for m in matchups]

    def _one(self, m: Matchup) -> Outcome:
        for side, deck in (("red", m.red), ("blue", m.blue)):
            problem = deck_problem(deck, None, self.pool)
            if problem:
                return Outcome.invalid(f"bad {side} deck: {problem}")
        diff = 0
        wins = [0, 0, 0]
        turns = 0
        agents = (self.agent, self.agent)
        for i in range(self.n_duels):
            seed = m.seed * SEED_STRIDE + i
            red_first = i % 2 == 0
            try:
                g = play_duel(m.red, m.blue, seed, red_first, agents, self.max_turns)
            except Exception as exc:  # an engine bug must not pass for a result
                return Outcome.invalid(f"engine error in duel {i} (seed {seed}): "
                                       f"{type(exc).__name__}: {exc}")
            red, blue = g.players if red_first else g.players[::-1]
            r_hp, b_hp = max(red.hp, 0), max(blue.hp, 0)
            diff += r_hp - b_hp
            wins[0 if b_hp == 0 < r_hp else 2 if r_hp == 0 < b_hp else 1] += 1
            turns += g.turn
        n = self.n_duels
        fitness = diff / n
        rs, bs = deck_stats(m.red), deck_stats(m.blue)
        return Outcome(
            fitness, -fitness,
            features={"mana": np.array([rs[0], rs[1], bs[0], bs[1]], dtype=np.float32),
                      "results": np.array(wins, dtype=np.float32) / n,
                      "turns": np.array([turns / n], dtype=np.float32),
                      "minions": np.array([rs[2], bs[2]], dtype=np.float32)},
        )


#: the descriptor's unit: ten mana (the crystal cap)
MANA_SCALE = np.float32(10.0)


class Mana(Descriptor):
    """Mana cost mean and standard deviation of each deck: the paper's 2-D descriptor per side.

    The duel's behaviour is Red's (mean, std) then Blue's; it is ``per_side``, so each side's
    archives hold only its own deck's pair (the run store keeps all four numbers of a
    tournament duel). Costs are counted in tens of mana (:data:`MANA_SCALE`, the crystal cap),
    so every real deck's pair lies in [0, 1]², the plane ``game analyze --bin-size`` bins
    (0.1 = one mana); the euclidean archive is indifferent to the common scale.

    Bounds [0, 1] in every dimension: the mean cost of the 30 costliest cards a deck of any
    class may hold is at most 8.9 mana (of a pool whose costs are 0 to 20), and the standard
    deviation of costs in [0, 20] at most 10; a deck that breaks the rules is an invalid
    outcome, never described.
    """

    metric = "euclidean"
    needs = frozenset({"mana"})
    dim = 4
    per_side = True
    bounds = ((0.0, 1.0),) * 4
    labels = ("mean mana cost / 10 (Red)", "std of mana cost / 10 (Red)",
              "mean mana cost / 10 (Blue)", "std of mana cost / 10 (Blue)")

    def describe(self, outcomes: Sequence[Outcome], frames: np.ndarray | None) -> np.ndarray:
        """``(batch, 4)`` float32: (mean, std) of Red's deck costs, then of Blue's, / 10."""
        if not outcomes:
            return np.zeros((0, 4), np.float32)
        return np.stack([np.asarray(o.features["mana"], dtype=np.float32) / MANA_SCALE
                         for o in outcomes])
