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
        pair_measures: names of the domain's own measures of a (Red, Blue) pair of
            phenotypes, e.g. ``("exploitability",)`` for a small poker game; empty (default)
            for none. ``game analyze`` then calls :meth:`measure_pair` on the best pair of
            each generation (:func:`game.analysis.measures.pair_measures`), stores the values
            in the analysis and the report plots them (section "Domain measures").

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
    pair_measures: tuple[str, ...] = ()

    def evaluate(self, matchups: Sequence[Matchup]) -> list[Outcome]:
        """One outcome per matchup, in order; never raises for a bad duel (invalid outcome)."""
        raise NotImplementedError

    def measure_pair(self, red: Any, blue: Any) -> Mapping[str, float]:
        """One value per name of :attr:`pair_measures` for Red's and Blue's phenotypes
        (called in the main process by ``game analyze``); only for evaluators declaring
        some."""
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
        bounds: None (default): unbounded or unknown. Else ``dim`` pairs ``(low, high)``, one
            per dimension with ``low < high``; a side may be ``-math.inf`` / ``math.inf``
            where only the other is known. Every behaviour is checked against them where the
            duels are played (:meth:`game.evaluation.Context.play`, see ``out_of_bounds``),
            and ``game analyze --raw-units`` bins a 2-D descriptor within them (finite ones).
        labels: None (default): ``"descriptor 1"`` .. ``"descriptor dim"`` (:func:`axis_labels`).
            Else ``dim`` short axis names (the report's axes, the out-of-bounds reasons).
        out_of_bounds: what a behaviour outside ``bounds`` makes of its duel: ``"invalid"``
            (default) an invalid outcome with the reason (e.g. ``behaviour 1.7 outside [0, 1]
            in dimension 'mean mana'``), counted like any invalid outcome; ``"clip"``: the
            behaviour clipped into the bounds (for a descriptor whose values may pass its
            bounds by rounding).

        workers_ok: True (default): the descriptor may run on the evaluation workers (core
            key ``describe_where``): each worker then makes its own copy from the
            descriptor's factory and options (never a pickled instance, so a model's
            weights are loaded by the worker, not sent to it), calls :meth:`bind`, and
            embeds the frames it rendered, so only behaviours travel back. Its factory must
            be importable by reference (a module-level function or class). False: always in
            the main process (e.g. one model shared by all duels that must not be copied).

    ``bounds`` and ``labels`` are checked against ``dim`` once :meth:`bind` has been called
    (:func:`check_declared`, when the run's components are built): one ``Error:`` line before
    anything is written.

    Batch semantics: :meth:`describe` is called on chunks of a batch's duels (the core key
    ``describe_chunk``, 16 by default): chunk ``k`` holds the valid duels among duels
    ``k * chunk .. (k + 1) * chunk - 1`` of the batch, wherever the descriptor runs
    (:func:`describe_valid`), so a descriptor whose numbers depend on its batch (a model's
    float rounding) still gives the same behaviours for any number of workers.
    """

    dim: int = 0
    metric: str = "euclidean"
    needs: frozenset[str] = frozenset()
    n_frames: int = 0
    per_side: bool = False
    bounds: Sequence[tuple[float, float]] | None = None
    labels: Sequence[str] | None = None
    out_of_bounds: str = "invalid"
    workers_ok: bool = True

    def bind(self, evaluator: Evaluator, renderer: Renderer | None) -> None:
        """Called once before use with the run's evaluator and renderer (to size ``dim``)."""

    def describe(self, outcomes: Sequence[Outcome], frames: np.ndarray | None) -> np.ndarray:
        """``(batch, dim)`` float32 behaviours; ``frames`` is ``(batch, n_frames, H, W, 3)``."""
        raise NotImplementedError


def describe_valid(descriptor: Descriptor, outcomes: Sequence[Outcome], chunk: int
                   ) -> np.ndarray:
    """``(n_valid, dim)`` float32 behaviours of the valid ``outcomes``, in order: one
    :meth:`Descriptor.describe` call per run of ``chunk`` consecutive outcomes (valid or not)
    that holds a valid one, with their frames ``(n, n_frames, H, W, 3)`` when it reads frames.

    Both places a descriptor runs call this (the main process on a whole batch, a worker on
    its part of a batch, which starts at a multiple of ``chunk``), so each chunk is described
    by one call of the same composition. Raises ValueError when ``describe`` returns another
    shape than ``(n, dim)``.
    """
    dim = int(descriptor.dim)
    parts = [np.zeros((0, dim), dtype=np.float32)]
    for start in range(0, len(outcomes), max(1, int(chunk))):
        chosen = [o for o in outcomes[start:start + chunk] if o.valid]
        if not chosen:
            continue
        frames = (np.stack([np.asarray(o.frames) for o in chosen]) if descriptor.n_frames
                  else None)
        behaviours = np.asarray(descriptor.describe(chosen, frames), dtype=np.float32)
        if behaviours.shape != (len(chosen), dim):
            raise ValueError(
                f"descriptor returned behaviours of shape {behaviours.shape}, expected "
                f"{(len(chosen), dim)}"
            )
        parts.append(behaviours)
    return np.concatenate(parts)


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


#: the values of :attr:`Descriptor.out_of_bounds`
OUT_OF_BOUNDS = ("invalid", "clip")


def axis_labels(descriptor: Descriptor) -> tuple[str, ...]:
    """The ``dim`` axis names of a descriptor: its ``labels``, or ``"descriptor 1"`` ..
    ``"descriptor dim"`` when it declares none."""
    labels = getattr(descriptor, "labels", None)
    if labels is None:
        return tuple(f"descriptor {i + 1}" for i in range(int(descriptor.dim)))
    return tuple(str(label) for label in labels)


def bounds_array(descriptor: Descriptor) -> np.ndarray | None:
    """``(dim, 2)`` float64 ``[low, high]`` rows of a descriptor's ``bounds``; None without."""
    bounds = getattr(descriptor, "bounds", None)
    if bounds is None:
        return None
    return np.asarray([[float(lo), float(hi)] for lo, hi in bounds], dtype=np.float64
                      ).reshape(-1, 2)


def check_declared(descriptor: Descriptor, name: str) -> None:
    """Raise :class:`IncompatibleComponents` (one line) when a bound descriptor's ``bounds``,
    ``labels`` or ``out_of_bounds`` do not fit its ``dim`` (see :class:`Descriptor`)."""
    dim = int(descriptor.dim)
    what = f"descriptor {name!r}"
    policy = getattr(descriptor, "out_of_bounds", "invalid")
    if policy not in OUT_OF_BOUNDS:
        raise IncompatibleComponents(
            f"{what} has out_of_bounds {policy!r}; choose from: {', '.join(OUT_OF_BOUNDS)}")
    bounds = getattr(descriptor, "bounds", None)
    if bounds is not None:
        try:
            pairs = [tuple(pair) for pair in bounds]
        except TypeError:
            raise IncompatibleComponents(
                f"{what} declares bounds that are not (low, high) pairs") from None
        if len(pairs) != dim:
            raise IncompatibleComponents(
                f"{what} declares {len(pairs)} bounds for its {dim} dimensions; give one "
                "(low, high) per dimension, or None")
        for i, pair in enumerate(pairs):
            try:
                lo, hi = (float(v) for v in pair)
            except (TypeError, ValueError):
                raise IncompatibleComponents(
                    f"{what} declares bounds {pair!r} in dimension {i + 1}, not a (low, high) "
                    "pair of numbers") from None
            if not lo < hi:  # NaN too
                raise IncompatibleComponents(
                    f"{what} declares bounds ({lo:g}, {hi:g}) in dimension {i + 1}; low must "
                    "be below high")
    labels = getattr(descriptor, "labels", None)
    if labels is not None:
        if isinstance(labels, str) or len(labels) != dim:
            n = 1 if isinstance(labels, str) else len(labels)
            raise IncompatibleComponents(
                f"{what} declares {n} labels for its {dim} dimensions; give one short name "
                "per dimension, or None")
        bad = [i + 1 for i, label in enumerate(labels) if not isinstance(label, str)
               or not label.strip()]
        if bad:
            raise IncompatibleComponents(
                f"{what} has an empty or non-text label in dimension {bad[0]}")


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
