"""Value types shared by every part of GAME: sides, matchups, outcomes.

Everything here is an ``attrs`` class, frozen where it can be. Genomes are whatever a domain's
search space defines (any picklable value); phenotypes are what its evaluator plays. A stored
solution (id, side, generation, serialised genome, parents) is :class:`game.rows.SolutionRow`.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from typing import Any, Literal

import attrs
import numpy as np

#: a side of a duel: ``RED`` or ``BLUE``
Side = Literal["red", "blue"]
#: the red side
RED: Side = "red"
#: the blue side
BLUE: Side = "blue"
#: both sides, Red first
SIDES: tuple[Side, Side] = (RED, BLUE)

#: Features longer than this (numbers per feature) are not stored with tournament duels
#: (:func:`game.evaluation.stored_features`); the memory estimate counts them up to it.
MAX_STORED_FEATURE = 256


def other(side: Side) -> Side:
    """The opposing side."""
    return BLUE if side == RED else RED


@attrs.frozen
class Matchup:
    """One duel to play: Red's and Blue's phenotypes and the evaluation seed."""

    red: Any
    blue: Any
    seed: int


@attrs.frozen
class Outcome:
    """The result of one duel, shared by both sides.

    Attributes:
        fitness_red: Red's fitness (finite).
        fitness_blue: Blue's fitness (finite).
        valid: False when the duel could not be played (simulation blew up, engine error);
            an invalid outcome is counted and reported, never inserted in an archive.
        reason: why the outcome is invalid ("" when valid).
        features: named values the descriptors read (arrays, numbers), declared by the
            evaluator in ``Evaluator.features``.
        trajectory: a compact record of the duel that the domain's renderer reads.
        frames: ``(n_frames, H, W, 3)`` uint8, attached by the executor for descriptors that
            need frames; transient, never stored.
        behaviour: ``(dim,)`` float32, the duel's behaviour when the descriptor ran on the
            worker that played it (core key ``describe_where``, see
            :class:`game.executors.EvaluationJob`): the worker then drops the frames, so
            they never reach the main process. None otherwise; transient, never stored (the
            run stores the behaviour that :meth:`game.evaluation.Context.play` checked).
    """

    fitness_red: float
    fitness_blue: float
    valid: bool = True
    reason: str = ""
    features: Mapping[str, Any] = attrs.field(factory=dict)
    trajectory: Any = None
    frames: np.ndarray | None = attrs.field(default=None, eq=False, repr=False)
    behaviour: np.ndarray | None = attrs.field(default=None, eq=False, repr=False)

    def fitness(self, side: Side) -> float:
        """The fitness of ``side`` in this duel."""
        return self.fitness_red if side == RED else self.fitness_blue

    @classmethod
    def invalid(cls, reason: str, **kwargs: Any) -> Outcome:
        """An invalid outcome with zero fitness for both sides and its reason."""
        return cls(0.0, 0.0, valid=False, reason=reason, **kwargs)


def to_jsonable(value: Any) -> Any:
    """Turn numpy values (arrays, scalars) nested in dicts/lists into plain JSON data."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Mapping):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_jsonable(v) for v in value]
    return value


def canonical_json(data: Any) -> str:
    """JSON text with sorted keys and no spaces: equal data give equal text."""
    return json.dumps(to_jsonable(data), sort_keys=True, separators=(",", ":"))


def digest(data: Any) -> str:
    """A short, stable hex digest of JSON-compatible data (a genome's serialised form)."""
    return hashlib.sha256(canonical_json(data).encode()).hexdigest()[:16]
