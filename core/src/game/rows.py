"""The rows that cross the run store's boundary (:class:`game.store.RunStore`), one frozen
``attrs`` class per table, named in the paper's words.

Every read of the store returns these and every write takes them; nothing outside the store
reads a row by position or key. JSON columns (genomes, parents, features, summaries, timings)
are held decoded and float32 blob columns (behaviours) as 1-D ``float32`` arrays: the store
encodes them on write and decodes them once on read. The SQL schema is the store's
(:data:`game.store.SCHEMA`); these classes change nothing in it.

A row holds its table's columns, so a row read from one generation still says which it is;
:class:`DuelRow` alone leaves out its key, since two tables hold duels under different keys
(``tournament``: generation and position; ``analysis_duels``: the tournament's tag).

This module is a leaf: it imports only numpy, attrs and :mod:`game.model`.
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np

from .model import Side

__all__ = ["DuelRow", "EliteRow", "EvaluationRow", "EventRow", "GenerationRow", "InsertRow",
           "SolutionRow"]

# behaviours compare by value (``==`` on two arrays would be an array, not a bool)
_ARRAY_EQ = attrs.cmp_using(eq=lambda a, b: a is b or (
    a is not None and b is not None and np.array_equal(a, b)))


@attrs.frozen
class SolutionRow:
    """A solution (table ``solutions``): a point of one side's search space that entered an
    archive or became a task, with its parents (the lineage).

    Attributes:
        id: int, unique within a run, assigned in creation order (deterministic).
        side: ``"red"`` or ``"blue"``, the side it belongs to.
        generation: int, the generation that created it (0: the initial random Blue tasks).
        genome: the genome's serialised form (JSON data: lists, numbers, strings, dicts), as
            the search space's ``to_json`` makes it and ``from_json`` reads it.
        parents: tuple of int, ids of the solutions it was varied from (empty for random
            ones and for opponents).
        size: float, the search space's size of the genome (solution size in the report).
        digest: str, 16 hex digits of the genome's canonical JSON (:func:`game.model.digest`):
            equal genomes have equal digests.
    """

    id: int
    side: Side
    generation: int
    genome: Any
    parents: tuple[int, ...]
    size: float
    digest: str


@attrs.frozen
class GenerationRow:
    """A generation's summary (table ``generations``).

    Attributes:
        generation: int, 0 for the initial random tasks, then 1, 2, ...
        side: ``"red"`` or ``"blue"``, the side it evolved (or made opponents of).
        phase: ``"search"`` (searching, or killed while searching), ``"tournament"`` (elites
            and tasks stored, tournament in progress) or ``"done"``.
        evaluations: int, duels played by the search (bootstrap excluded).
        invalid: int, how many of them were invalid.
        bootstrap: int, the previous tournament's duels inserted in the archives (step d).
        summary: dict, JSON data: ``num_elites``, ``coverage``, ``best_fitness``,
            ``mean_fitness``, ``invalid_reasons``, ``selection`` (empty until the search ends).
        timings: dict of str to float, seconds spent per step (``evaluate``, ``describe``,
            ``archive``, ..., ``tournament``).
    """

    generation: int
    side: Side
    phase: str
    evaluations: int
    invalid: int
    bootstrap: int
    summary: dict[str, Any]
    timings: dict[str, float]


@attrs.frozen
class EliteRow:
    """A final elite of one task's archive (table ``elites``).

    Attributes:
        generation: int, the generation whose search found it.
        task: int, the index of its task (the archive it lives in) in that generation's
            list of opponents.
        cell: int, its cell in that task's archive.
        solution_id: int, the elite (a :class:`SolutionRow`'s id).
        fitness: float, its fitness against its task.
        size: float, its solution size.
        behaviour: ``(dim,)`` float32, its behaviour (the descriptor's, both sides' halves
            where the archive keeps both).
    """

    generation: int
    task: int
    cell: int
    solution_id: int
    fitness: float
    size: float
    behaviour: np.ndarray = attrs.field(eq=_ARRAY_EQ)


@attrs.frozen
class InsertRow:
    """An archive insert the search accepted (table ``inserts``): the log of a generation in
    progress, replayed in ``seq`` order on resume and deleted when its search ends.

    Attributes:
        generation: int, the generation searching.
        seq: int, its place in the log (0, 1, ...; bootstrap inserts first).
        task: int, the task (archive) it went into.
        solution_id: int, the solution inserted.
        fitness: float, its fitness against that task.
        size: float, its solution size.
        behaviour: ``(dim,)`` float32, its behaviour as the archive saw it.
    """

    generation: int
    seq: int
    task: int
    solution_id: int
    fitness: float
    size: float
    behaviour: np.ndarray = attrs.field(eq=_ARRAY_EQ)


@attrs.frozen
class EvaluationRow:
    """One evaluation of the search (table ``evaluations``, written only with ``store_all``).

    Attributes:
        generation: int, the generation searching.
        solution_id: int, the candidate.
        task: int, the task it was evaluated against.
        fitness: float, its fitness (0 when invalid).
        valid: bool, False when the duel could not be played.
        reason: str, why it is invalid ("" when valid).
        status: int, the archive's answer (:mod:`game.archives`: 0 ``REJECTED``, 1
            ``IMPROVED``, 2 ``NEW_CELL``, 3 ``PENDING``).
    """

    generation: int
    solution_id: int
    task: int
    fitness: float
    valid: bool
    reason: str
    status: int


@attrs.frozen
class DuelRow:
    """A played duel (tables ``tournament`` and ``analysis_duels``). Its key is the store
    call's (the generation and place in ``tournament``, the tag in ``analysis_duels``).

    Attributes:
        red_id: int, Red's solution id.
        blue_id: int, Blue's solution id.
        fitness_red: float, Red's fitness.
        fitness_blue: float, Blue's fitness.
        valid: bool, False when the duel could not be played.
        reason: str, why it is invalid ("" when valid).
        features: dict, JSON data: the outcome's features of at most
            :data:`game.model.MAX_STORED_FEATURE` numbers each
            (:func:`game.evaluation.stored_features`).
        behaviour: ``(dim,)`` float32, the descriptor's behaviour of the duel (both sides);
            None for an invalid duel.
    """

    red_id: int
    blue_id: int
    fitness_red: float
    fitness_blue: float
    valid: bool
    reason: str
    features: dict[str, Any]
    behaviour: np.ndarray | None = attrs.field(eq=_ARRAY_EQ)


@attrs.frozen
class EventRow:
    """A log line (table ``events``), in the order written.

    Attributes:
        generation: int, or None for a line about the whole run.
        message: str, the line.
    """

    generation: int | None
    message: str
