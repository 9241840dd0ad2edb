"""Fixtures of the Parabellum tests: small battles with hand-placed units, shared evaluators.

Compiling the battle takes seconds, once per (units, steps, batch size) in a process, so the
tests use a few fixed shapes: ``RULES`` (one unit of each type per side, hand-placed, 12
steps), ``SMALL`` (the conformance shape) and the full 320-unit, 100-step battle.
"""

import numpy as np
import pytest
from game_parabellum import Battle
from game_parabellum.battle import unit_table

#: the evaluator options of the conformance suite and the tiny runs
SMALL = {"units": 4, "steps": 30, "probes": 3, "batch": 8, "frame_size": 64}
TYPES = ("spearman", "archer", "cavalry", "healer", "grenadier")
FAR = 1000.0  # a "parking" distance: out of everyone's sight


def unit(side: str, type_: str) -> int:
    """The index of the single unit of ``type_`` of ``side`` when ``units=1``."""
    return (0 if side == "red" else 5) + TYPES.index(type_)


def parked() -> np.ndarray:
    """``(10, 2)`` positions of 1 unit per type per side, each far from every other one."""
    # a grid of 20 m spacing over the map: nobody sees anybody (sight 15 m)
    return np.array([[10.0 + 20 * (i % 5), 10.0 + 20 * (i // 5) * 4] for i in range(10)],
                    dtype=np.float32)


@pytest.fixture(scope="session")
def rules():
    """An evaluator of battles with one unit per type per side and 12 steps (``near``
    geometry: no noise, no pushes, so hand-placed units stay where the rules put them)."""
    return Battle(units=1, steps=12, batch=1, geometry="near")


@pytest.fixture(scope="session")
def full():
    """The real battle: 5 x 32 units per side, 100 steps, batches of up to 4."""
    return Battle(batch=4, geometry="near")


@pytest.fixture
def parabellum(game_plugins):
    """The registry with only the Parabellum plugin loaded."""
    return game_plugins("game-parabellum")


def play(ev, red, blue, positions=None, seed=0):
    """``(positions (steps, N, 2), health (steps, N), actions (2, 7))`` of one battle."""
    from game_parabellum import parse

    red = parse(red) if isinstance(red, str) else red
    blue = parse(blue) if isinstance(blue, str) else blue
    pos = None if positions is None else np.asarray(positions, np.float32)[None]
    ps, hs, acts, *_ = ev.play_raw([(red, blue)], [seed], pos)
    half = acts.shape[1] // 2
    return ps[0], hs[0], np.stack([acts[0, :half].sum(0), acts[0, half:].sum(0)])


MAX_HEALTH = unit_table(1)["health"]
