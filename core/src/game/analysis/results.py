"""The analysis results as values: :class:`Analysis` (what ``game analyze`` computes) and
:class:`Comparison` (what ``game compare`` computes), built of small frozen attrs classes.

Each has ``to_json()`` and ``from_json()``. ``to_json()`` is exactly the JSON the run store
caches (meta key ``analysis``) and ``--json`` prints, key for key and in the same order:
generations are JSON object keys (``{"1": 1523.4}``), sides are ``"red"`` and ``"blue"``.
``from_json()`` reads what this release and earlier ones wrote (an analysis older than the
cumulative measures, per-side descriptors or min-max planes lacks those keys: they default)
and refuses anything else with one :class:`~game.errors.AnalysisError` line, so that a
crafted or damaged cache is analysed again rather than shown (see
:func:`game.analysis.pipeline.stored`).

A per-generation series is a ``dict[int, float]`` (generation to value, in generation order);
NaN stands for a generation without a value.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from typing import Any, Generic, TypeVar

import attrs

from ..errors import AnalysisError

T = TypeVar("T")
U = TypeVar("U")

#: the sides, in the order every result lists them
SIDES = ("red", "blue")

Series = dict[int, float]  # generation -> value


@attrs.frozen
class Sides(Generic[T]):
    """One value for each side.

    Attributes:
        red: Red's value.
        blue: Blue's value.
    """

    red: T
    blue: T

    def of(self, side: str) -> T:
        """The value of ``side`` (``"red"`` or ``"blue"``)."""
        if side not in SIDES:
            raise KeyError(side)
        return self.red if side == "red" else self.blue

    def items(self) -> Iterator[tuple[str, T]]:
        """``("red", red), ("blue", blue)``."""
        yield "red", self.red
        yield "blue", self.blue

    def map(self, fn: Callable[[T], U]) -> Sides[U]:
        """``fn`` applied to each side's value."""
        return Sides(fn(self.red), fn(self.blue))

    def to_json(self, fn: Callable[[T], Any] = lambda v: v) -> dict[str, Any]:
        """``{"red": fn(red), "blue": fn(blue)}``."""
        return {"red": fn(self.red), "blue": fn(self.blue)}

    @staticmethod
    def from_json(data: Any, fn: Callable[[Any, str], U], what: str) -> Sides[U]:
        """Both sides of ``data`` (a JSON object with keys ``red`` and ``blue``), each read
        by ``fn(value, what)``."""
        data = _object(data, what)
        return Sides(*(fn(_key(data, side, what), f"{what}.{side}") for side in SIDES))


# -- reading JSON, refusing what is not an analysis -------------------------------------------

def _bad(what: str, why: str) -> AnalysisError:
    return AnalysisError(f"the stored analysis cannot be read: {what} {why}; run `game analyze`"
                         " again")


def _object(value: Any, what: str) -> dict[str, Any]:
    if not isinstance(value, dict):
        raise _bad(what, "is not an object")
    return value


def _key(data: dict[str, Any], key: str, what: str) -> Any:
    if key not in data:
        raise _bad(f"{what}.{key}", "is missing")
    return data[key]


def _int(value: Any, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise _bad(what, "is not a whole number")
    return value


def _float(value: Any, what: str) -> float:
    """A number (an int stays an int, so that the JSON is written back as it was)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _bad(what, "is not a number")
    return value


def _float_or_none(value: Any, what: str) -> float | None:
    return None if value is None else _float(value, what)


def _floats(value: Any, what: str) -> tuple[float, ...]:
    if not isinstance(value, list):
        raise _bad(what, "is not a list")
    return tuple(_float(v, what) for v in value)


def _ints(value: Any, what: str) -> tuple[int, ...]:
    if not isinstance(value, list):
        raise _bad(what, "is not a list")
    return tuple(_int(v, what) for v in value)


def _str(value: Any, what: str) -> str:
    if not isinstance(value, str):
        raise _bad(what, "is not text")
    return value


def _series(value: Any, what: str) -> Series:
    """``{"1": 0.5, ...}`` -> ``{1: 0.5, ...}`` (NaN for a null value)."""
    out: Series = {}
    for key, v in _object(value, what).items():
        try:
            g = int(key)
        except ValueError:
            raise _bad(what, f"has {key!r} for a generation") from None
        out[g] = math.nan if v is None else _float(v, f"{what}.{key}")
    return out


def series_json(series: Series) -> dict[str, float]:
    """A per-generation series as JSON: ``{1: 0.5}`` -> ``{"1": 0.5}``."""
    return {str(g): v for g, v in series.items()}


def _sides_series(data: dict[str, Any], key: str, default: bool = False) -> Sides[Series]:
    if default and key not in data:  # older than this measure
        return Sides({}, {})
    return Sides.from_json(_key(data, key, "analysis"), _series, key)


# -- the parts --------------------------------------------------------------------------------

@attrs.frozen
class Grid:
    """The grid coverage and QD-score are counted on (:mod:`.measures`).

    Attributes:
        bins: cells per axis of the grid over the 2-D PCA; None for a 2-D descriptor.
        bin_size: side of the square cells on a 2-D descriptor's plane; None with a PCA.
        plane: a 2-D descriptor's plane: ``"min-max"`` (normalised to [0, 1], the
            reference's) or ``"raw"`` (its raw values); None in an analysis older than
            min-max planes, which binned raw values.
    """

    bins: int | None = None
    bin_size: float | None = None
    plane: str | None = None

    @staticmethod
    def of(pca: bool, bins: int, bin_size: float, raw_units: bool) -> Grid:
        """The grid an analysis uses: ``bins`` with a PCA, else cells of ``bin_size`` on the
        raw (``raw_units``) or min-max plane."""
        if pca:
            return Grid(bins=bins)
        return Grid(bin_size=bin_size, plane="raw" if raw_units else "min-max")

    @property
    def raw_units(self) -> bool:
        """True when a 2-D descriptor's raw values are binned (an older analysis' too)."""
        return self.bins is None and self.plane in (None, "raw")

    def to_json(self) -> dict[str, Any]:
        """``{"bins": 100}``, or ``{"bin_size": 0.1, "plane": "min-max"}``."""
        if self.bins is not None:
            return {"bins": self.bins}
        return {"bin_size": self.bin_size, **({} if self.plane is None else
                                              {"plane": self.plane})}

    @staticmethod
    def from_json(data: Any, what: str = "grid") -> Grid:
        """The grid of :meth:`to_json`'s form."""
        data = _object(data, what)
        if "bins" in data:
            bins = _int(data["bins"], f"{what}.bins")
            if bins < 1:
                raise _bad(f"{what}.bins", "is below 1")
            return Grid(bins=bins)
        size = _float(_key(data, "bin_size", what), f"{what}.bin_size")
        if not 0 < size <= 1:
            raise _bad(f"{what}.bin_size", "is not in (0, 1]")
        plane = data.get("plane")
        if plane not in (None, "raw", "min-max"):
            raise _bad(f"{what}.plane", "is neither raw nor min-max")
        return Grid(bin_size=size, plane=plane)


@attrs.frozen
class PcaVariance:
    """How much of the behaviours' variance the 2-D PCA keeps.

    Attributes:
        ratio: ``(2,)`` (or ``(1,)`` for 1-D data) explained variance ratio of each
            component; Red's PCA for a per-side descriptor.
        by_side: each side's ratio (one PCA per side for a per-side descriptor, else the
            same one twice); None in a comparison, and in an analysis older than per-side
            descriptors.
    """

    ratio: tuple[float, ...]
    by_side: Sides[tuple[float, ...]] | None = None

    def to_json(self) -> dict[str, Any]:
        """``{"explained_variance_ratio": [...], "explained_by_side": {...}}``."""
        out: dict[str, Any] = {"explained_variance_ratio": list(self.ratio)}
        if self.by_side is not None:
            out["explained_by_side"] = self.by_side.to_json(list)
        return out

    @staticmethod
    def from_json(data: Any, what: str = "pca") -> PcaVariance:
        """The explained variance of :meth:`to_json`'s form."""
        data = _object(data, what)
        ratio = _floats(_key(data, "explained_variance_ratio", what),
                        f"{what}.explained_variance_ratio")
        by_side = data.get("explained_by_side")
        return PcaVariance(ratio, None if by_side is None else Sides.from_json(
            by_side, _floats, f"{what}.explained_by_side"))


@attrs.frozen
class SeedRobustness:
    """The change when the tournament is replayed with another duel seed.

    Attributes:
        seed: the replay's duel seed.
        elo_spearman: Spearman correlation of every task's Elo in the two tournaments.
        duels_valid_in_both: duels valid in both tournaments (the fitness changes are theirs).
        mean_fitness_change: each side's mean fitness change (replay minus run); None
            without a duel valid in both.
        mean_absolute_fitness_change: each side's mean absolute fitness change, likewise.
        side_spearman: each side's Spearman correlation of its tasks' Elo in the two
            tournaments (the paper's "for the 998 Red elites and ... the 999 Blue elites",
            Hearthbreaker's Table 3 rows); None for an analysis stored before it existed
            or a side of fewer than 2 tasks.
        side_spearman_p: its p-value, likewise.
    """

    seed: int
    elo_spearman: float
    duels_valid_in_both: int
    mean_fitness_change: Sides[float | None]
    mean_absolute_fitness_change: Sides[float | None]
    side_spearman: Sides[float | None] = Sides(None, None)
    side_spearman_p: Sides[float | None] = Sides(None, None)

    def to_json(self) -> dict[str, Any]:
        """The flat JSON object (``mean_fitness_change_red``, ...)."""
        out: dict[str, Any] = {"seed": self.seed, "elo_spearman": self.elo_spearman,
                               "duels_valid_in_both": self.duels_valid_in_both}
        for side in SIDES:
            out[f"mean_fitness_change_{side}"] = self.mean_fitness_change.of(side)
            out[f"mean_absolute_fitness_change_{side}"] = (
                self.mean_absolute_fitness_change.of(side))
            out[f"elo_spearman_{side}"] = self.side_spearman.of(side)
            out[f"elo_spearman_p_{side}"] = self.side_spearman_p.of(side)
        return out

    @staticmethod
    def from_json(data: Any, what: str = "seed_robustness") -> SeedRobustness:
        """The robustness of :meth:`to_json`'s form."""
        data = _object(data, what)

        def per_side(name: str, optional: bool = False) -> Sides[float | None]:
            return Sides(*(_float_or_none(data.get(f"{name}_{side}") if optional else
                                          _key(data, f"{name}_{side}", what), f"{what}.{name}")
                           for side in SIDES))

        return SeedRobustness(
            _int(_key(data, "seed", what), f"{what}.seed"),
            _float(_key(data, "elo_spearman", what), f"{what}.elo_spearman"),
            _int(_key(data, "duels_valid_in_both", what), f"{what}.duels_valid_in_both"),
            per_side("mean_fitness_change"), per_side("mean_absolute_fitness_change"),
            per_side("elo_spearman", optional=True), per_side("elo_spearman_p", optional=True))


# -- game analyze -----------------------------------------------------------------------------

@attrs.frozen
class Analysis:
    """What ``game analyze`` computes for one run (:func:`game.analysis.analyze`).

    Attributes:
        generations: the generations of each side in the tournament, sorted.
        elo: each side's mean Elo per generation (:mod:`.elo`; mean 1500 over all tasks).
        coverage: each side's coverage per generation (:mod:`.measures`).
        qd_score: each side's QD-score per generation.
        coverage_cumulative: each side's coverage over its generations up to each.
        qd_score_cumulative: each side's QD-score over its generations up to each.
        novelty: each side's share of new ranking vectors per generation (open-endedness).
        size: each side's mean solution size per generation.
        complexity: each side's mean entropy of action counts per generation; None when the
            domain reports no action counts.
        ratings: the Elo of every task of the tournament, by solution id (Red's, then
            Blue's).
        pca: the PCA's explained variance; None for a 2-D descriptor (no PCA).
        per_side: True when each side was analysed on its own half of the behaviour.
        grid: the grid of coverage and QD-score.
        duels: duels in the tournament.
        invalid_duels: those of them that are invalid.
        seed_robustness: the replay with another duel seed, when asked for; else None.
        pair_measures: the domain's own measures of each generation's best Red and Blue task
            (``Evaluator.pair_measures``), by name then generation; ``{}`` for most domains.
        timings: seconds each step took (``tournament``, ``elo``, ``projection``,
            ``coverage_novelty``); not part of equality.
    """

    generations: Sides[tuple[int, ...]]
    elo: Sides[Series]
    coverage: Sides[Series]
    qd_score: Sides[Series]
    coverage_cumulative: Sides[Series]
    qd_score_cumulative: Sides[Series]
    novelty: Sides[Series]
    size: Sides[Series]
    complexity: Sides[Series] | None
    ratings: dict[int, float]
    pca: PcaVariance | None
    per_side: bool
    grid: Grid
    duels: int
    invalid_duels: int
    seed_robustness: SeedRobustness | None = None
    pair_measures: dict[str, Series] = attrs.field(factory=dict)
    timings: dict[str, float] = attrs.field(factory=dict, eq=False)

    def to_json(self) -> dict[str, Any]:
        """The JSON the run store caches and ``game analyze --json`` prints."""
        return {
            "generations": self.generations.to_json(list),
            "elo": self.elo.to_json(series_json),
            "coverage": self.coverage.to_json(series_json),
            "qd_score": self.qd_score.to_json(series_json),
            "coverage_cumulative": self.coverage_cumulative.to_json(series_json),
            "qd_score_cumulative": self.qd_score_cumulative.to_json(series_json),
            "novelty": self.novelty.to_json(series_json),
            "size": self.size.to_json(series_json),
            "complexity": None if self.complexity is None else self.complexity.to_json(
                series_json),
            "ratings": {str(i): v for i, v in self.ratings.items()},
            "pca": None if self.pca is None else self.pca.to_json(),
            "per_side": self.per_side,
            "grid": self.grid.to_json(),
            "duels": self.duels,
            "invalid_duels": self.invalid_duels,
            "seed_robustness": (None if self.seed_robustness is None
                                else self.seed_robustness.to_json()),
            "pair_measures": {k: series_json(v) for k, v in self.pair_measures.items()},
            "timings": dict(self.timings),
        }

    @staticmethod
    def from_json(data: Any) -> Analysis:
        """The analysis of :meth:`to_json`'s form, or of an earlier release's (keys it did not
        write yet take their defaults).

        Raises:
            AnalysisError: ``data`` is not an analysis (one line).
        """
        data = _object(data, "analysis")
        complexity = data.get("complexity")
        pca = data.get("pca")
        robust = data.get("seed_robustness")
        ratings = {}
        for key, v in _object(_key(data, "ratings", "analysis"), "ratings").items():
            try:
                ratings[int(key)] = _float(v, f"ratings.{key}")
            except ValueError:
                raise _bad("ratings", f"has {key!r} for a solution id") from None
        per_side = data.get("per_side", False)
        if not isinstance(per_side, bool):
            raise _bad("per_side", "is not true or false")
        timings = _object(data.get("timings", {}), "timings")
        pairs = _object(data.get("pair_measures", {}), "pair_measures")
        return Analysis(
            generations=Sides.from_json(_key(data, "generations", "analysis"), _ints,
                                        "generations"),
            elo=_sides_series(data, "elo"),
            coverage=_sides_series(data, "coverage"),
            qd_score=_sides_series(data, "qd_score"),
            coverage_cumulative=_sides_series(data, "coverage_cumulative", default=True),
            qd_score_cumulative=_sides_series(data, "qd_score_cumulative", default=True),
            novelty=_sides_series(data, "novelty"),
            size=_sides_series(data, "size"),
            complexity=None if complexity is None else Sides.from_json(
                complexity, _series, "complexity"),
            ratings=ratings,
            pca=None if pca is None else PcaVariance.from_json(pca),
            per_side=per_side,
            grid=Grid.from_json(_key(data, "grid", "analysis")),
            duels=_int(_key(data, "duels", "analysis"), "duels"),
            invalid_duels=_int(_key(data, "invalid_duels", "analysis"), "invalid_duels"),
            seed_robustness=None if robust is None else SeedRobustness.from_json(robust),
            pair_measures={_str(k, "pair_measures"): _series(v, f"pair_measures.{k}")
                           for k, v in pairs.items()},
            timings={_str(k, "timings"): _float(v, f"timings.{k}") for k, v in timings.items()},
        )


# -- game compare -----------------------------------------------------------------------------

@attrs.frozen
class Variant:
    """Runs with the same configuration apart from their seeds.

    Attributes:
        label: the settings that tell it from the other variants (``fitness=so``), or the
            configuration's digest when nothing does.
        runs: the names of its runs.
    """

    label: str
    runs: tuple[str, ...]

    def to_json(self) -> dict[str, Any]:
        """``{"label": ..., "runs": [...]}``."""
        return {"label": self.label, "runs": list(self.runs)}

    @staticmethod
    def from_json(data: Any) -> Variant:
        """The variant of :meth:`to_json`'s form."""
        data = _object(data, "variant")
        return Variant(_str(_key(data, "label", "variant"), "variant.label"),
                       tuple(_str(r, "variant.runs") for r in _key(data, "runs", "variant")))


@attrs.frozen
class MannWhitney:
    """A two-sided Mann-Whitney U test between two variants' picks' Elo values.

    Attributes:
        a: the first variant's label.
        b: the second variant's label.
        u: the U statistic.
        p: the p-value.
        p_bonferroni: ``p`` times the number of pairs of variants, at most 1.
    """

    a: str
    b: str
    u: float
    p: float
    p_bonferroni: float

    def to_json(self) -> dict[str, Any]:
        """``{"a", "b", "u", "p", "p_bonferroni"}``."""
        return {"a": self.a, "b": self.b, "u": self.u, "p": self.p,
                "p_bonferroni": self.p_bonferroni}

    @staticmethod
    def from_json(data: Any) -> MannWhitney:
        """The test of :meth:`to_json`'s form."""
        data = _object(data, "mann_whitney")

        def number(key: str) -> float:
            return _float(_key(data, key, "mann_whitney"), key)

        return MannWhitney(_str(_key(data, "a", "mann_whitney"), "a"),
                           _str(_key(data, "b", "mann_whitney"), "b"),
                           number("u"), number("p"), number("p_bonferroni"))


@attrs.frozen
class ComparisonRow:
    """One run's row of the comparison table.

    Attributes:
        run: the run's name.
        variant: its variant's label.
        elo_mean: the mean of its picks' Elo in the round-robin.
        elo_median: their median.
        coverage: each side's coverage, averaged over its generations (the joint PCA).
        qd_score: each side's QD-score, averaged likewise.
        coverage_cumulative: each side's coverage over all its generations.
        qd_score_cumulative: each side's QD-score over all its generations.
    """

    run: str
    variant: str
    elo_mean: float
    elo_median: float
    coverage: Sides[float]
    qd_score: Sides[float]
    coverage_cumulative: Sides[float]
    qd_score_cumulative: Sides[float]

    _MEASURES = ("coverage", "qd_score", "coverage_cumulative", "qd_score_cumulative")

    def to_json(self) -> dict[str, Any]:
        """The flat JSON row (``coverage_red``, ``qd_score_red``, ..., ``coverage_blue``)."""
        out: dict[str, Any] = {"run": self.run, "variant": self.variant,
                               "elo_mean": self.elo_mean, "elo_median": self.elo_median}
        for side in SIDES:
            for name in self._MEASURES:
                out[f"{name}_{side}"] = getattr(self, name).of(side)
        return out

    @staticmethod
    def from_json(data: Any) -> ComparisonRow:
        """The row of :meth:`to_json`'s form."""
        data = _object(data, "table")
        measured = {name: Sides(*(_float(_key(data, f"{name}_{side}", "table"), name)
                                  for side in SIDES)) for name in ComparisonRow._MEASURES}
        return ComparisonRow(_str(_key(data, "run", "table"), "run"),
                             _str(_key(data, "variant", "table"), "variant"),
                             _float(_key(data, "elo_mean", "table"), "elo_mean"),
                             _float(_key(data, "elo_median", "table"), "elo_median"),
                             **measured)


@attrs.frozen
class Comparison:
    """What ``game compare`` computes (:func:`game.analysis.compare.compare`).

    Attributes:
        runs: the runs' names, in the order given.
        top: the best solutions of each side of each run in the round-robin.
        elo: each run's picks' Elo in the round-robin (Red's picks, then Blue's).
        variants: the variants, in the order of their first run.
        mann_whitney: a test for every pair of variants.
        table: one row per run, in the order of ``runs``.
        pca: the joint PCA's explained variance (``by_side`` None); None for a 2-D
            descriptor.
        grid: the grid of coverage and QD-score.
    """

    runs: tuple[str, ...]
    top: int
    elo: dict[str, tuple[float, ...]]
    variants: tuple[Variant, ...]
    mann_whitney: tuple[MannWhitney, ...]
    table: tuple[ComparisonRow, ...]
    pca: PcaVariance | None
    grid: Grid

    def to_json(self) -> dict[str, Any]:
        """The JSON ``game compare --json`` prints."""
        return {
            "runs": list(self.runs),
            "top": self.top,
            "elo": {name: list(v) for name, v in self.elo.items()},
            "variants": [v.to_json() for v in self.variants],
            "mann_whitney": [t.to_json() for t in self.mann_whitney],
            "table": [row.to_json() for row in self.table],
            "pca": None if self.pca is None else self.pca.to_json(),
            "grid": self.grid.to_json(),
        }

    @staticmethod
    def from_json(data: Any) -> Comparison:
        """The comparison of :meth:`to_json`'s form."""
        data = _object(data, "comparison")

        def listed(key: str) -> list[Any]:
            value = _key(data, key, "comparison")
            if not isinstance(value, list):
                raise _bad(key, "is not a list")
            return value

        pca = data.get("pca")
        return Comparison(
            runs=tuple(_str(r, "runs") for r in listed("runs")),
            top=_int(_key(data, "top", "comparison"), "top"),
            elo={_str(k, "elo"): _floats(v, f"elo.{k}")
                 for k, v in _object(_key(data, "elo", "comparison"), "elo").items()},
            variants=tuple(Variant.from_json(v) for v in listed("variants")),
            mann_whitney=tuple(MannWhitney.from_json(t) for t in listed("mann_whitney")),
            table=tuple(ComparisonRow.from_json(r) for r in listed("table")),
            pca=None if pca is None else PcaVariance.from_json(pca),
            grid=Grid.from_json(_key(data, "grid", "comparison")),
        )
