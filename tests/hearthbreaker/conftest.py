"""Fixtures of the hearthbreaker tests: games in a chosen state, cards by name."""

import random

import pytest
from game_hearthbreaker.cards import pool
from game_hearthbreaker.engine import Game, summon


def card(name):
    """The pool's card called ``name``."""
    return next(c for c in pool().cards if c.name == name)


def filler(n=30):
    """A deck of ``n`` River Crocolisks (vanilla 2/3s): draws that change nothing else."""
    return [card("River Crocolisk")] * n


def make_game(board0=(), board1=(), cls0="warrior", cls1="warlock", seed=0, max_turns=60):
    """A game before its first turn: empty hands, the named minions on the boards (awake)."""
    g = Game(filler(), cls0, filler(), cls1, random.Random(seed), max_turns)
    for p, names in zip(g.players, (board0, board1), strict=True):
        p.hand.clear()
        for name in names:
            m = summon(p, card(name))
            m.sick = False
            m.attacks = 2 if m.flags & 8 else 1
    return g


@pytest.fixture
def hearthbreaker(game_plugins):
    """The registry with only the hearthbreaker plugin loaded."""
    return game_plugins("game-hearthbreaker")
