"""The contracts of the components a plugin registers, and the check that they fit together.

A domain plugin subclasses these (or writes classes with the same attributes): a
:class:`SearchSpace`, a :class:`Variation`, an :class:`Evaluator`, optionally a
:class:`Renderer`, and one or more :class:`Descriptor`. Every factory is called with the
validated options of its namespace as keyword arguments (``domain.*`` for domain components,
``descriptor.*`` for the descriptor), so a factory is usually the class itself.

Compatibility is declared by tags and checked by :func:`check_compatible` before a run writes
anything:

- a variation works on an ``encoding`` (the search space's);
- an evaluator plays a ``phenotype`` (what the search space's ``express`` returns);
- a renderer reads a ``trajectory`` kind (what the evaluator's outcomes carry);
- a descriptor needs named ``features`` (declared by the evaluator with their lengths) and/or
  ``n_frames`` frames (which need a renderer).

Batch semantics: evaluators and descriptors always take and return batches.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, ClassVar

import numpy as np

from .errors import IncompatibleComponents  # noqa: F401 (re-exported)
from .model import Matchup, Outcome, Side


class SearchSpace:
    """A genome encoding for both sides of a domain.

    Attributes:
        encoding: tag of the genome kind; variations declare the encoding they work on.
        phenotype: tag of what :meth:`express` returns; evaluators declare the one they play.
    """

    encoding: ClassVar[str] = ""
    phenotype: ClassVar[str] = ""

    def sample(self, rng: np.random.Generator, side: Side) -> Any:
        """A random valid genome for ``side``."""
        raise NotImplementedError

    def validate(self, genome: Any, side: Side) -> str | None:
        """``None`` when ``genome`` is a valid genome of ``side``, else the reason it is not."""
        raise NotImplementedError

    def to_json(self, genome: Any) -> Any:
        """The genome as JSON-compatible data (lists, dicts, numbers, strings)."""
        raise NotImplementedError

    def from_json(self, data: Any) -> Any:
        """The genome back from :meth:`to_json`'s data."""
        raise NotImplementedError

    def size(self, genome: Any) -> float:
        """The solution size (GAME-MO prefers smaller solutions at equal fitness)."""
        raise NotImplementedError

    def express(self, genome: Any, side: Side) -> Any:
        """The phenotype the evaluator plays; the genome itself for direct encodings."""
        return genome

    def named_genomes(self, side: Side) -> Mapping[str, Sequence[Any]]:
        """Named lists of valid genomes of ``side`` (e.g. ``{"starting": [deck]}``).

        The core config key ``init_tasks`` picks one of them as generation 0's Blue tasks
        instead of ``n_task`` random genomes (the one-sided ME baseline plays against a fixed
        opponent). None by default.
        """
        return {}


class Variation:
    """A variation operator: makes a child genome from parent genomes.

    Attributes:
        encoding: the search-space encoding it works on.
        n_parents: how many elites the core draws as parents (the paper uses two).
    """

    encoding: ClassVar[str] = ""
    n_parents: ClassVar[int] = 2

    def vary(
        self, parents: Sequence[Any], rng: np.random.Generator, side: Side, space: SearchSpace
    ) -> Any:
        """A valid child genome of ``side`` made from ``parents``."""
        raise NotImplementedError


class Evaluator:
    """The game: plays batches of duels.

    Attributes:
        phenotype: the phenotype kind it plays.
        features: name -> length of the 1-D float features every valid outcome carries.
        trajectory: the kind of ``Outcome.trajectory`` it produces ("" for none).
        n_steps: the duel's number of timesteps (frames are taken at steps 1..n_steps).
        outcome_bytes: about how many bytes one outcome holds (its trajectory above all), 0
            when small; the run's memory estimate counts a batch of them before it starts.
        raises_invalid: False (default): an exception from :meth:`evaluate` is a bug that
            ends the run (one line naming the plugin). True: the evaluator may raise for a
            duel it cannot play; the batch is then played again one duel at a time, and each
            duel that raises becomes ``Outcome.invalid("evaluator raised Type: message")``
            (counted and reported like any invalid outcome). Results do not change: duels are
            deterministic, alone or in a batch.

    The contract, checked where the duels are played (``game.executors.EvaluationJob``, on
    the workers): one :class:`~game.model.Outcome` per matchup, in order; a valid outcome has
    numeric fitnesses and every feature of :attr:`features` with its declared length; the
    evaluator never ends the process (``sys.exit``, ``os._exit``). A broken contract ends the
    run with one line naming the component and its distribution.
    """

    phenotype: ClassVar[str] = ""
    features: Mapping[str, int] = {}
    trajectory: ClassVar[str] = ""
    n_steps: int = 1
    outcome_bytes: int = 0
    raises_invalid: ClassVar[bool] = False

    def evaluate(self, matchups: Sequence[Matchup]) -> list[Outcome]:
        """One outcome per matchup, in order; never raises for a bad duel (invalid outcome)."""
        raise NotImplementedError


class Renderer:
    """Turns an outcome's trajectory into RGB frames.

    Attributes:
        trajectory: the trajectory kind it reads.
        frame_shape: ``(H, W, 3)`` of the frames it returns.
    """

    trajectory: ClassVar[str] = ""
    frame_shape: tuple[int, int, int] = (224, 224, 3)

    def render(self, outcome: Outcome, timesteps: Sequence[int]) -> np.ndarray:
        """``(len(timesteps), H, W, 3)`` uint8 frames of the duel at ``timesteps`` (1-based).

        By default one :meth:`frame` per timestep, of the outcome's trajectory (or of a
        trajectory given directly); override for a renderer that draws frames together.
        """
        trajectory = outcome.trajectory if isinstance(outcome, Outcome) else outcome
        frames = np.empty((len(timesteps), *self.frame_shape), dtype=np.uint8)
        for i, t in enumerate(timesteps):
            frames[i] = self.frame(trajectory, int(t))
        return frames

    def frame(self, trajectory: Any, t: int) -> np.ndarray:
        """One ``(H, W, 3)`` uint8 frame of ``trajectory`` at timestep ``t``."""
        raise NotImplementedError


class Descriptor:
    """Turns a batch of outcomes (and their frames) into behaviours.

    Attributes:
        dim: the behaviour dimension (may be set in :meth:`bind`).
        metric: "cosine" or "euclidean".
        needs: names of evaluator features it reads.
        n_frames: number of frames per duel it reads (0: none).
        per_side: False (default): the behaviour describes the duel, and both sides' archives
            hold all of it. True: the behaviour is Red's part then Blue's part, ``dim // 2``
            each (e.g. each deck's mana curve), and a side's archives hold only its own part
            (:func:`side_behaviours`); run stores keep the whole behaviour of tournament duels.
            This is an opt-in departure from DESIGN.md ("a duel's behaviour is shared by both
            sides"): some of the paper's descriptors describe one side's genome, not the duel
            (hearthbreaker's mana curve of a deck); shared, the opponent's half would take part
            in each side's task clustering and in the CVT centroids. The default keeps DESIGN.
    """

    dim: int = 0
    metric: str = "euclidean"
    needs: frozenset[str] = frozenset()
    n_frames: int = 0
    per_side: bool = False

    def bind(self, evaluator: Evaluator, renderer: Renderer | None) -> None:
        """Called once before use with the run's evaluator and renderer (to size ``dim``)."""

    def describe(self, outcomes: Sequence[Outcome], frames: np.ndarray | None) -> np.ndarray:
        """``(batch, dim)`` float32 behaviours; ``frames`` is ``(batch, n_frames, H, W, 3)``."""
        raise NotImplementedError


def archive_dim(descriptor: Descriptor) -> int:
    """The behaviour dimension a side's archives hold (half of ``dim`` when ``per_side``)."""
    return descriptor.dim // 2 if descriptor.per_side else descriptor.dim


def side_part(descriptor: Descriptor, side: Side) -> slice:
    """The columns of a duel behaviour that ``side``'s archives hold (all unless ``per_side``)."""
    if not descriptor.per_side:
        return slice(None)
    half = descriptor.dim // 2
    return slice(0, half) if side == "red" else slice(half, descriptor.dim)


def side_behaviours(descriptor: Descriptor, behaviours: np.ndarray, side: Side) -> np.ndarray:
    """The part of duel behaviours ``(n, dim)`` that ``side``'s archives hold."""
    return behaviours[:, side_part(descriptor, side)]


def frame_timesteps(n_steps: int, n_frames: int) -> list[int]:
    """``n_frames`` timesteps evenly spaced over ``1..n_steps``, ending at the last step.

    >>> frame_timesteps(100, 4)
    [25, 50, 75, 100]
    """
    if n_frames <= 0:
        return []
    return [max(1, round(n_steps * (i + 1) / n_frames)) for i in range(n_frames)]


def check_compatible(
    space: SearchSpace,
    variation: Variation,
    evaluator: Evaluator,
    renderer: Renderer | None,
    descriptor: Descriptor,
    names: Mapping[str, str],
) -> None:
    """Raise :class:`IncompatibleComponents` (one line) when the components do not fit.

    ``names`` maps each kind ("search_space", ...) to the chosen component's name, for the
    message.
    """
    if variation.encoding != space.encoding:
        raise IncompatibleComponents(
            f"variation {names['variation']!r} works on encoding {variation.encoding!r}, but "
            f"search space {names['search_space']!r} has encoding {space.encoding!r}"
        )
    if evaluator.phenotype != space.phenotype:
        raise IncompatibleComponents(
            f"evaluator {names['evaluator']!r} plays phenotype {evaluator.phenotype!r}, but "
            f"search space {names['search_space']!r} expresses {space.phenotype!r}"
        )
    if renderer is not None and renderer.trajectory != evaluator.trajectory:
        raise IncompatibleComponents(
            f"renderer {names['renderer']!r} reads trajectories {renderer.trajectory!r}, but "
            f"evaluator {names['evaluator']!r} produces {evaluator.trajectory!r}"
        )
    missing = sorted(set(descriptor.needs) - set(evaluator.features))
    if missing:
        raise IncompatibleComponents(
            f"descriptor {names['descriptor']!r} needs features {missing}, but evaluator "
            f"{names['evaluator']!r} provides {sorted(evaluator.features)}"
        )
    if descriptor.n_frames and renderer is None:
        raise IncompatibleComponents(
            f"descriptor {names['descriptor']!r} needs {descriptor.n_frames} frames, but the "
            "domain has no renderer"
        )
