"""The conformance suites for domain and archive plugins, shipped as a pytest plugin (entry
point ``pytest11``).

A domain plugin runs it on itself with a few lines in its tests::

    from game.testing import DomainConformance

    class TestMyDomain(DomainConformance):
        domain = "mydomain"            # the name given to register_domains
        plugins = "game-mydomain"      # distributions to load (GAME_LOAD_PLUGINS)
        options = {"fields": 3}        # optional domain.* options for the checks

It checks what every domain must guarantee: sampled genomes are valid, variation keeps them
valid, genomes round-trip through their JSON form, sizes are finite (both sides), evaluation is
deterministic for a fixed seed (``n_determinism`` matchups, each played twice), the same in a
batch as one at a time (fitness, validity and every feature), and the same in a fresh
``spawn`` process started with another ``PYTHONHASHSEED`` (``n_fresh_process`` matchups; this
catches seeds taken from ``hash()`` of a string, which Python salts per process), fitness is
finite, frames have the declared shape and dtype, and every descriptor the domain names returns
behaviours of its declared dimension. Every failure says in words what differed (which
matchup, which value, both values). The fixture ``game_plugins`` loads only the named
distributions for one test.

A slow domain lowers the counts in its subclass (``n_determinism = 8``); ``n_fresh_process =
0`` skips the fresh-process check (it pays the imports, and any compilation, once more).

An archive plugin runs :class:`ArchiveConformance` the same way::

    from game.testing import ArchiveConformance

    class TestMyArchive(ArchiveConformance):
        archive = "myarchive"          # the name given to register_archives
        plugins = "game-myarchive"

It checks the archive contract under both metrics and every fitness rule: the factory takes
the core's arguments; ``add`` returns one status per row; a batch gives what the same rows give
one at a time; a rejected row changes nothing (the core rebuilds an archive by replaying the
rows it accepted); in a full cell a worse row is rejected and the fitness rule decides the
rest; ``state()`` is JSON data (the run store keeps JSON, never pickles) and an archive
restored from it continues identically; elites are rows that were inserted into their task, in
their own cells (nearest their own centroid, where the archive has centroids), at most
``cells_per_task`` a task; ``stats()`` describes the elites.
"""

from __future__ import annotations

import inspect
import json
import math
import multiprocessing
import os
import sqlite3
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any, ClassVar

import attrs
import numpy as np
import pytest

from . import plugins as _plugins  # the module: ``plugins`` is the suites' setting
from .coevolution import Game
from .components import frame_timesteps
from .config import build, resolve
from .errors import ConfigError
from .executors import EvaluationJob
from .model import Matchup
from .store import RunStore


def make_run(directory: Any, plugin: str, presets: tuple[str, ...] = (), *,
             executor: str = "serial", **settings: Any):
    """Run GAME on ``plugin`` into a new run store at ``directory`` and return the store.

    ``settings`` are config overrides (``n_gen=2``, ``domain={...}``); for tests of your own.
    """

    config = resolve(plugin, presets, overrides=settings)
    store = RunStore.create(directory, {"config": config.to_dict()})
    Game(config, store, executor=executor).run()
    return store


def run_content(store: Any) -> dict[str, Any]:
    """Everything a run store holds that must not depend on the executor, the number of
    workers or interruptions (timings excluded): compare two runs with ``==``.

    ``store`` is a :class:`game.store.RunStore` or the path of a run directory.
    """

    conn = store.conn if hasattr(store, "conn") else sqlite3.connect(Path(store) / "run.sqlite")
    q = conn.execute
    try:
        out = {t: q(f"SELECT * FROM {t} ORDER BY 1, 2, 3").fetchall()
               for t in ("solutions", "tasks", "elites", "tournament")}
        out["generations"] = q("SELECT generation, side, phase, evaluations, invalid, bootstrap,"
                               " summary FROM generations ORDER BY 1").fetchall()
        out["checkpoints"] = q("SELECT COUNT(*) FROM checkpoints").fetchall()
        out["next_id"] = q("SELECT value FROM meta WHERE key = 'next_id'").fetchall()
    finally:
        if not hasattr(store, "conn"):
            conn.close()
    return out


def outcome_differences(first: Any, second: Any) -> list[str]:
    """Why two lists of outcomes of the same matchups differ, one line each (empty: equal).

    Compares the count, then per matchup the validity (and reason), both fitnesses and every
    feature (names, shapes, values; NaN equals NaN).
    """
    out: list[str] = []
    if len(first) != len(second):
        return [f"{len(first)} outcomes vs {len(second)}"]
    for i, (a, b) in enumerate(zip(first, second, strict=True)):
        if (a.valid, a.reason) != (b.valid, b.reason):
            out.append(f"matchup {i}: valid {a.valid} ({a.reason!r}) vs {b.valid} ({b.reason!r})")
        for side in ("red", "blue"):
            x, y = getattr(a, f"fitness_{side}"), getattr(b, f"fitness_{side}")
            if not (x == y or (x != x and y != y)):
                out.append(f"matchup {i}: {side} fitness {x!r} vs {y!r}")
        fa, fb = dict(a.features or {}), dict(b.features or {})
        if set(fa) != set(fb):
            out.append(f"matchup {i}: features {sorted(fa)} vs {sorted(fb)}")
        for key in sorted(set(fa) & set(fb)):
            u, v = np.asarray(fa[key]), np.asarray(fb[key])
            if u.shape != v.shape:
                out.append(f"matchup {i}: feature {key!r} has shape {u.shape} vs {v.shape}")
            elif not np.array_equal(u, v, equal_nan=u.dtype.kind in "fc"):
                if u.dtype.kind in "fciu" and v.dtype.kind in "fciu":
                    gap = float(np.nanmax(np.abs(u.astype(np.float64) - v.astype(np.float64))))
                    out.append(f"matchup {i}: feature {key!r} differs by up to {gap:.3g}: "
                               f"{_short(u)} vs {_short(v)}")
                else:
                    out.append(f"matchup {i}: feature {key!r}: {_short(u)} vs {_short(v)}")
    return out


def _short(x: np.ndarray) -> str:
    return np.array2string(np.asarray(x).ravel(), threshold=6, edgeitems=3, precision=6)


def explain(what: str, differences: list[str], hint: str = "", limit: int = 5) -> str:
    """``what`` gave different results: the first ``limit`` differences, then ``hint``."""
    more = len(differences) - limit
    lines = [f"{what} gave different results ({len(differences)} difference"
             f"{'s' if len(differences) != 1 else ''}):",
             *(f"  {d}" for d in differences[:limit]),
             *([f"  ... and {more} more"] if more > 0 else [])]
    return "\n".join(lines + ([hint] if hint else []))


def _evaluate_here(evaluator: Any, matchups: list[Any]) -> list[Any]:
    return [attrs.evolve(o, trajectory=None, frames=None) for o in evaluator.evaluate(matchups)]


def evaluate_in_fresh_process(evaluator: Any, matchups: Any,
                              hash_seed: str | None = None) -> tuple[list[Any], str]:
    """Evaluate ``matchups`` in a new ``spawn`` process whose ``PYTHONHASHSEED`` differs from
    this process's; returns its outcomes (trajectories and frames dropped) and the seed used.

    The evaluator and the matchups travel pickled, as they do to the process executor's
    workers; their classes must be importable by the child (its ``sys.path`` is this one's).
    """

    current = os.environ.get("PYTHONHASHSEED")
    if hash_seed is None:
        # unset or "random": this process has a random salt, so any fixed one differs
        hash_seed = str(int(current) + 1) if current and current.isdigit() else "1"
    os.environ["PYTHONHASHSEED"] = hash_seed  # read by the child when it starts
    try:
        with multiprocessing.get_context("spawn").Pool(1) as pool:
            outcomes = pool.apply(_evaluate_here, (evaluator, list(matchups)))
    finally:
        if current is None:
            os.environ.pop("PYTHONHASHSEED", None)
        else:
            os.environ["PYTHONHASHSEED"] = current
    return outcomes, hash_seed


@pytest.fixture
def game_plugins(monkeypatch: pytest.MonkeyPatch):
    """Call with distribution names: only those plugins (and the built-ins) are loaded."""

    def load(*names: str):
        monkeypatch.setenv("GAME_LOAD_PLUGINS", ",".join(names))
        _plugins.reset()
        return _plugins.registry()

    yield load
    _plugins.reset()


class _LoadsPlugins:
    """Each test loads only the distributions ``plugins`` names (and the built-ins)."""

    plugins: ClassVar[str] = ""

    @pytest.fixture(autouse=True)
    def _only_this_plugin(self, monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
        if self.plugins:
            monkeypatch.setenv("GAME_LOAD_PLUGINS", self.plugins)
        _plugins.reset()
        yield
        _plugins.reset()


class DomainConformance(_LoadsPlugins):
    """Subclass with ``domain`` (and ``plugins``, ``options``) to check a domain plugin."""

    domain: ClassVar[str] = ""
    options: ClassVar[dict[str, Any]] = {}
    #: genomes per check, and matchups of the batch-versus-one-at-a-time check
    n_samples: ClassVar[int] = 8
    #: matchups played twice by the determinism check (rare nondeterminism needs many)
    n_determinism: ClassVar[int] = 32
    #: matchups played again in a fresh spawn process with another PYTHONHASHSEED (0: skip)
    n_fresh_process: ClassVar[int] = 4

    # -- helpers ---------------------------------------------------------------------------

    def _components(self, descriptor: str | None = None):
        overrides: dict[str, Any] = {"domain": dict(self.options)}
        if descriptor:
            overrides["components"] = {"descriptor": descriptor}
        return build(resolve(self.domain, overrides=overrides))

    def _genomes(self, comps, side: str, rng: np.random.Generator,
                 n: int | None = None) -> list[Any]:
        return [comps.search_space.sample(rng, side) for _ in range(n or self.n_samples)]

    def _matchups(self, comps, seed: int = 7, n: int | None = None):
        """``n`` (default ``n_samples``) matchups of sampled genomes, all with duel seed ``seed``
        (the first ``k`` of ``n`` are those of ``k``)."""

        space = comps.search_space
        n = n or self.n_samples
        rng_red, rng_blue = np.random.default_rng(0), np.random.default_rng(1)
        reds = self._genomes(comps, "red", rng_red, n)
        blues = self._genomes(comps, "blue", rng_blue, n)
        return [Matchup(space.express(r, "red"), space.express(b, "blue"), seed)
                for r, b in zip(reds, blues, strict=True)]

    # -- the checks ------------------------------------------------------------------------

    def test_domain_is_registered_with_compatible_components(self):
        names = _plugins.registry().names("domains")
        assert self.domain in names, (
            f"domain {self.domain!r} is not registered (plugins {self.plugins!r} give: "
            f"{', '.join(sorted(names)) or 'none'})")
        self._components()

    @pytest.mark.parametrize("side", ["red", "blue"])
    def test_sampled_genomes_are_valid(self, side):
        comps = self._components()
        for i, genome in enumerate(self._genomes(comps, side, np.random.default_rng(1))):
            reason = comps.search_space.validate(genome, side)
            assert reason is None, f"sampled {side} genome {i} is invalid: {reason}"

    @pytest.mark.parametrize("side", ["red", "blue"])
    def test_variation_keeps_genomes_valid(self, side):
        comps = self._components()
        space, variation = comps.search_space, comps.variation
        rng = np.random.default_rng(2)
        pool = self._genomes(comps, side, rng)
        for _ in range(4 * self.n_samples):
            parents = [pool[i] for i in rng.integers(len(pool), size=variation.n_parents)]
            child = variation.vary(parents, rng, side, space)
            reason = space.validate(child, side)
            assert reason is None, (
                f"variation made an invalid {side} child of valid parents: {reason}; parents "
                f"{[space.to_json(p) for p in parents]!r}")
            pool.append(child)

    def test_genomes_round_trip_through_json(self):
        comps = self._components()
        space = comps.search_space
        for side in ("red", "blue"):
            for i, genome in enumerate(self._genomes(comps, side, np.random.default_rng(3))):
                data = json.loads(json.dumps(space.to_json(genome)))
                back = space.from_json(data)
                what = f"{side} genome {i}, read back from its JSON form {data!r},"
                assert space.to_json(back) == data, (
                    f"{what} writes a different JSON form: {space.to_json(back)!r}")
                reason = space.validate(back, side)
                assert reason is None, f"{what} is invalid: {reason}"
                assert space.size(back) == space.size(genome), (
                    f"{what} has size {space.size(back)!r} instead of {space.size(genome)!r}")

    @pytest.mark.parametrize("side", ["red", "blue"])
    def test_size_is_finite_and_non_negative(self, side):
        comps = self._components()
        for i, genome in enumerate(self._genomes(comps, side, np.random.default_rng(4))):
            size = comps.search_space.size(genome)
            assert np.isfinite(size) and size >= 0, (
                f"sampled {side} genome {i} has size {size!r}: sizes must be finite and >= 0")

    def test_evaluation_is_deterministic(self):
        comps = self._components()
        matchups = self._matchups(comps, n=self.n_determinism)
        first = comps.evaluator.evaluate(matchups)
        assert len(first) == len(matchups), (
            f"evaluating {len(matchups)} matchups gave {len(first)} outcomes")
        second = comps.evaluator.evaluate(matchups)
        diffs = outcome_differences(first, second)
        if diffs:  # raised, not asserted: pytest would append the list's repr
            raise AssertionError(explain(
                f"evaluating the same {len(matchups)} matchups twice (same genomes, same seed)",
                diffs, "an outcome must depend only on the two genomes and the duel's seed "
                "(no unseeded random numbers, no state kept between calls)"))

    def test_evaluation_is_the_same_in_a_batch_as_one_at_a_time(self):
        comps = self._components()
        matchups = self._matchups(comps)
        batch = comps.evaluator.evaluate(matchups)
        singles = [o for m in matchups for o in comps.evaluator.evaluate([m])]
        diffs = outcome_differences(batch, singles)
        if diffs:  # raised, not asserted: pytest would append the list's repr
            raise AssertionError(explain(
                f"evaluating {len(matchups)} matchups in one batch and one at a time", diffs,
                "an outcome must not depend on the other matchups of its batch nor on the batch "
                "size (executors split batches as they like)"))

    def test_evaluation_is_the_same_in_a_fresh_process(self):
        if not self.n_fresh_process:
            pytest.skip("n_fresh_process = 0")
        comps = self._components()
        matchups = self._matchups(comps, n=self.n_fresh_process)
        here = _evaluate_here(comps.evaluator, matchups)
        there, hash_seed = evaluate_in_fresh_process(comps.evaluator, matchups)
        diffs = outcome_differences(here, there)
        if diffs:  # raised, not asserted: pytest would append the list's repr
            raise AssertionError(explain(
                f"evaluating the same {len(matchups)} matchups here and in a fresh spawn "
                f"process (PYTHONHASHSEED={hash_seed})", diffs,
                "an outcome must not depend on the process: no seed from hash() of a str or "
                "bytes (salted per process), id(), the clock or the order of a set of strings"))

    def test_fitness_is_finite_and_features_are_declared(self):
        comps = self._components()
        outcomes = comps.evaluator.evaluate(self._matchups(comps))
        assert any(o.valid for o in outcomes), (
            f"none of {len(outcomes)} duels of sampled genomes was valid: "
            f"{sorted({o.reason for o in outcomes})}")
        declared = comps.evaluator.features
        for i, o in enumerate(outcomes):
            assert np.isfinite(o.fitness_red) and np.isfinite(o.fitness_blue), (
                f"matchup {i}: fitness must be finite, got red {o.fitness_red!r}, "
                f"blue {o.fitness_blue!r}")
            if o.valid:
                missing = sorted(set(declared) - set(o.features))
                assert not missing, (
                    f"matchup {i}: the outcome lacks the declared features {missing}")
                for name, length in declared.items():
                    assert np.size(o.features[name]) == length, (
                        f"matchup {i}: feature {name!r} has {np.size(o.features[name])} values, "
                        f"the evaluator declares {length}")
            else:
                assert o.reason, f"matchup {i}: an invalid outcome must say why (empty reason)"

    def test_frames_have_declared_shape_and_dtype(self):
        """Rendered frames have the renderer's shape and uint8; a domain without a renderer
        instead refuses a descriptor that reads frames, in one line, at build time."""
        comps = self._components()
        if comps.renderer is None:
            with pytest.raises(ConfigError, match="the domain has no renderer"):
                self._components("pixels")
            return
        outcome = next(o for o in comps.evaluator.evaluate(self._matchups(comps)) if o.valid)
        steps = frame_timesteps(comps.evaluator.n_steps, 3)
        frames = comps.renderer.render(outcome, steps)
        expected = (len(steps), *comps.renderer.frame_shape)
        assert frames.shape == expected, (
            f"rendering timesteps {list(steps)} gave frames of shape {frames.shape}, expected "
            f"{expected} (the renderer's frame_shape)")
        assert frames.dtype == np.uint8, f"frames must be uint8, got {frames.dtype}"

    def test_descriptors_have_declared_dimension(self):
        for name in _plugins.registry().get("domains", self.domain).descriptors:
            comps = self._components(name)
            d = comps.descriptor
            job = EvaluationJob(comps.evaluator, comps.renderer, comps.timesteps)
            outcomes = [o for o in job(self._matchups(comps)) if o.valid]
            frames = np.stack([o.frames for o in outcomes]) if d.n_frames else None
            behaviours = d.describe(outcomes, frames)
            assert behaviours.shape == (len(outcomes), d.dim), (
                f"descriptor {name!r} gave behaviours of shape {behaviours.shape} for "
                f"{len(outcomes)} outcomes; it declares dim {d.dim}")
            assert behaviours.dtype == np.float32, (
                f"descriptor {name!r} gave {behaviours.dtype} behaviours, not float32")
            assert np.isfinite(behaviours).all(), (
                f"descriptor {name!r} gave non-finite behaviours: {_short(behaviours)}")
            assert d.metric in ("cosine", "euclidean"), (
                f"descriptor {name!r} has metric {d.metric!r}, not cosine or euclidean")


# -- archives ------------------------------------------------------------------------------

#: the statuses ``add`` returns, in words (``game.archives``: REJECTED, IMPROVED, NEW_CELL,
#: PENDING); a status above 0 means the core logs the row for its replay
STATUSES = {0: "rejected", 1: "improved", 2: "new cell", 3: "pending"}
_ARCHIVE_METHODS = ("add", "elites", "elite_ids", "stats", "flush", "state", "load_state")
_ELITE_FIELDS = ("task", "cell", "solution_id", "fitness", "size", "behaviour")
_STATS = ("num_elites", "coverage", "obj_max", "obj_mean")
_JSON_KINDS = "biufU"  # numpy dtype kinds with an exact JSON form: bool, int, float, str


def _plain_state(value: Any, where: str) -> Any:
    if value is None or isinstance(value, bool | int | float | str):
        return value
    if isinstance(value, np.ndarray):
        if value.dtype.kind not in _JSON_KINDS:
            raise TypeError(f"{where} is an array of dtype {value.dtype}, which has no JSON form "
                            "(numbers, booleans and strings only)")
        return {"__ndarray__": value.dtype.str, "shape": list(value.shape),
                "data": value.ravel().tolist()}
    if isinstance(value, np.generic) and value.dtype.kind in _JSON_KINDS:
        return value.item()
    if isinstance(value, list | tuple):
        return [_plain_state(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, Mapping):
        if not all(isinstance(k, str) for k in value):
            raise TypeError(f"{where} has keys that are not strings: {list(value)[:5]!r}")
        if "__ndarray__" in value:
            raise TypeError(f"{where} uses the reserved key '__ndarray__'")
        return {k: _plain_state(v, f"{where}[{k!r}]") for k, v in value.items()}
    raise TypeError(f"{where} holds a {type(value).__name__}, which has no JSON form")


def _unplain_state(d: dict[str, Any]) -> Any:
    if "__ndarray__" in d:
        return np.array(d["data"], dtype=np.dtype(d["__ndarray__"])).reshape(d["shape"])
    return d


def state_to_json(state: Any) -> str:
    """An archive's ``state()`` as JSON text, exactly (keys sorted: equal states, equal texts).

    Each numpy array becomes ``{"__ndarray__": dtype, "shape": [...], "data": [...]}`` (bool,
    integer, float and str dtypes only), a numpy scalar its Python value; plain JSON values
    pass through. Anything else (an object array, a set, an instance of a class) raises
    ``TypeError`` naming where it is: the run store keeps state as JSON, never as pickles. NaN
    and infinities are written as Python's :mod:`json` (and the run store) writes them.
    """
    return json.dumps(_plain_state(state, "state()"), sort_keys=True)


def state_from_json(text: str) -> Any:
    """The inverse of :func:`state_to_json`: arrays come back with their dtype and shape."""
    return json.loads(text, object_hook=_unplain_state)


@attrs.frozen(eq=False)
class ArchiveRows:
    """Rows for an archive's ``add``, as the core passes them (structure of arrays)."""

    task: np.ndarray  # (B,) int64
    solution_id: np.ndarray  # (B,) int64, distinct
    fitness: np.ndarray  # (B,) float64
    size: np.ndarray  # (B,) float64
    behaviour: np.ndarray  # (B, dim) float32

    def __len__(self) -> int:
        return int(self.task.shape[0])

    def __getitem__(self, index: slice) -> ArchiveRows:
        return ArchiveRows(self.task[index], self.solution_id[index], self.fitness[index],
                           self.size[index], self.behaviour[index])

    def add_to(self, archive: Any) -> np.ndarray:
        """``archive.add`` of these rows, in one batch; the statuses."""
        return archive.add(self.task, self.solution_id, self.fitness, self.size, self.behaviour)


def _same(x: Any, y: Any) -> bool:
    """Equal values, NaN equal to NaN."""
    return x == y or (isinstance(x, float) and isinstance(y, float) and x != x and y != y)


def archive_differences(first: Any, second: Any) -> list[str]:
    """Why two archives differ, one line each (empty: the same elites, ids and stats).

    Compares ``num_elites``, every field of ``elites()`` (exactly; NaN equals NaN),
    ``elite_ids()`` and ``stats()``.
    """
    out: list[str] = []
    ea, eb = first.elites(), second.elites()
    ia, ib = np.asarray(ea.solution_id), np.asarray(eb.solution_id)
    if ia.shape != ib.shape:
        only_a, only_b = np.setdiff1d(ia, ib), np.setdiff1d(ib, ia)
        out.append(f"{ia.shape[0]} elites vs {ib.shape[0]} (solution ids only in the first: "
                   f"{_short(only_a)}, only in the second: {_short(only_b)})")
    else:
        task, cell = np.asarray(ea.task), np.asarray(ea.cell)
        for field in _ELITE_FIELDS:
            x, y = np.asarray(getattr(ea, field)), np.asarray(getattr(eb, field))
            if x.shape != y.shape:
                out.append(f"elites().{field} has shape {x.shape} vs {y.shape}")
                continue
            nan = x.dtype.kind == "f" and y.dtype.kind == "f"
            if x.dtype != y.dtype or not np.array_equal(x, y, equal_nan=nan):
                rows = [i for i in range(x.shape[0])
                        if not np.array_equal(x[i], y[i], equal_nan=nan)]
                if not rows:
                    out.append(f"elites().{field} has dtype {x.dtype} vs {y.dtype}")
                    continue
                i = rows[0]
                out.append(f"elite {i} (task {task[i]}, cell {cell[i]}): {field} "
                           f"{_short(x[i])} vs {_short(y[i])}"
                           + (f" ({len(rows) - 1} more elites differ)" if len(rows) > 1 else ""))
    for name, x, y in (("elite_ids()", first.elite_ids(), second.elite_ids()),):
        if not np.array_equal(np.asarray(x), np.asarray(y)):
            out.append(f"{name} {_short(np.asarray(x))} vs {_short(np.asarray(y))}")
    if first.num_elites != second.num_elites:
        out.append(f"num_elites {first.num_elites} vs {second.num_elites}")
    sa, sb = first.stats(), second.stats()
    for name in _STATS:
        x, y = getattr(sa, name), getattr(sb, name)
        if not _same(float(x), float(y)):
            out.append(f"stats().{name} {x!r} vs {y!r}")
    return out


def _status_differences(got: Any, expected: Any, label: str = "row") -> list[str]:
    """The rows whose statuses differ, in words."""
    got, expected = np.asarray(got), np.asarray(expected)
    if got.shape != expected.shape:
        return [f"{got.shape[0]} statuses vs {expected.shape[0]}"]
    return [f"{label} {i}: status {STATUSES.get(int(a), a)} vs {STATUSES.get(int(b), b)}"
            for i, (a, b) in enumerate(zip(got.tolist(), expected.tolist(), strict=True))
            if a != b]


def _state_differences(first: str, second: str) -> list[str]:
    """The keys on which two :func:`state_to_json` texts differ."""
    a, b = json.loads(first), json.loads(second)
    if not isinstance(a, dict) or not isinstance(b, dict):
        return [] if a == b else ["state() differs"]
    out = [f"state()[{k!r}] only in the {which}" for which, x, y in
           (("first", a, b), ("second", b, a)) for k in sorted(set(x) - set(y))]
    out += [f"state()[{k!r}] differs" for k in sorted(set(a) & set(b))
            if json.dumps(a[k], sort_keys=True) != json.dumps(b[k], sort_keys=True)]
    return out


def _centroid_distances(metric: str, x: np.ndarray, centroids: np.ndarray) -> np.ndarray:
    """Distances (float64) from ``x`` (dim,) to each row of ``centroids`` (k, dim), as the core
    defines them (``game.archives``): under cosine a zero vector is at distance 1 from all."""
    x = np.asarray(x, dtype=np.float64)
    c = np.asarray(centroids, dtype=np.float64)
    if metric == "cosine":
        def unit(a: np.ndarray) -> np.ndarray:
            n = np.sqrt((a * a).sum(axis=-1, keepdims=True))
            return np.divide(a, n, out=np.zeros_like(a), where=n > 0)

        return 1.0 - unit(c) @ unit(x)
    return np.sqrt(((c - x) ** 2).sum(axis=1))


class ArchiveConformance(_LoadsPlugins):
    """Subclass with ``archive`` (and ``plugins``) to check an archive plugin.

    Every check runs under each of ``metrics`` and ``fitness_rules`` (a test of its own each).
    Class attributes set the sizes; ``cells_per_task`` is the most elites a task may hold
    (``None``: ``n_cell``; the single-elite archive holds 1). Override :meth:`rows` for
    behaviours of your own, :meth:`centroids_of` when the archive's centroids are not its
    ``centroids(task)`` (per task) or ``centroids()`` (shared) method.
    """

    archive: ClassVar[str] = ""
    metrics: ClassVar[tuple[str, ...]] = ("euclidean", "cosine")
    fitness_rules: ClassVar[tuple[str, ...]] = ("so", "mo", "diversity")
    n_task: ClassVar[int] = 3
    n_cell: ClassVar[int] = 6
    dim: ClassVar[int] = 3
    seed: ClassVar[int] = 11
    #: rows inserted by each check (enough to fill every task, and a data-fitted archive)
    n_rows: ClassVar[int] = 240
    cells_per_task: ClassVar[int | None] = None

    def pytest_generate_tests(self, metafunc: pytest.Metafunc) -> None:
        """Each check that takes ``metric`` / ``fitness`` runs once per metric / rule."""
        if "metric" in metafunc.fixturenames:
            metafunc.parametrize("metric", self.metrics)
        if "fitness" in metafunc.fixturenames:
            metafunc.parametrize("fitness", self.fitness_rules)

    # -- helpers ---------------------------------------------------------------------------

    def make(self, metric: str, fitness: str) -> Any:
        """A new archive from the registered factory, with the arguments the core passes."""
        names = _plugins.registry().names("archives")
        assert self.archive in names, (
            f"archive {self.archive!r} is not registered (plugins {self.plugins!r} give: "
            f"{', '.join(names) or 'none'})")
        factory = _plugins.registry().get("archives", self.archive).factory
        kwargs = dict(n_task=self.n_task, n_cell=self.n_cell, dim=self.dim, metric=metric,
                      fitness=fitness, seed=self.seed)
        try:
            return factory(**kwargs)
        except Exception as exc:
            raise AssertionError(
                f"archive {self.archive!r} could not be made with the core's arguments "
                f"{kwargs}: {type(exc).__name__}: {exc}") from exc

    def rows(self, metric: str, seed: int = 0, n: int | None = None) -> ArchiveRows:
        """``n`` (default ``n_rows``) rows over all tasks, as a search makes them: behaviours
        that spread out and fitness that rises, so that cells move and elites are replaced,
        with many ties (fitness in quarters, sizes 1 to 3, half the behaviours on an integer
        grid, repeats of earlier rows and, under cosine, zero vectors)."""
        n = self.n_rows if n is None else n
        rng = np.random.default_rng([seed, self.n_task, self.dim])
        spread = (1.0 + 3.0 * np.arange(n) / max(n, 1))[:, None]
        normal = rng.standard_normal((n, self.dim)) * spread
        behaviour = np.where(rng.random((n, 1)) < 0.5, np.round(normal), normal)
        behaviour = behaviour.astype(np.float32)
        repeats = np.flatnonzero(rng.random(n) < 0.15)
        repeats = repeats[repeats > 0]
        behaviour[repeats] = behaviour[rng.integers(0, repeats)]
        if metric == "cosine" and n:
            behaviour[rng.integers(0, n, 2)] = 0.0
        return ArchiveRows(
            task=rng.integers(0, self.n_task, n).astype(np.int64),
            solution_id=(1000 * (seed + 1) + np.arange(n)).astype(np.int64),
            fitness=np.floor(4.0 * np.arange(n) / max(n, 1) + rng.integers(0, 3, n)) / 4.0,
            size=rng.integers(1, 4, n).astype(np.float64),
            behaviour=behaviour,
        )

    def centroids_of(self, archive: Any, task: int) -> np.ndarray | None:
        """The centroids of ``task``'s cells, float (k, dim), row ``i`` that of cell ``i``;
        None when the archive has none (the check of cells is then skipped)."""
        method = getattr(archive, "centroids", None)
        if method is None:
            return None
        takes_task = bool(inspect.signature(method).parameters)
        return np.asarray(method(task) if takes_task else method())

    def _name(self, metric: str, fitness: str) -> str:
        return f"archive {self.archive!r} (metric {metric}, fitness {fitness})"

    def _state(self, archive: Any, what: str) -> str:
        try:
            return state_to_json(archive.state())
        except TypeError as exc:
            raise AssertionError(
                f"{what}: {exc}; state() must be JSON data (numpy arrays of numbers, booleans "
                "or strings, or plain JSON values): the run store keeps state as JSON, never "
                "as pickles") from None

    def _statuses(self, status: Any, n: int, what: str) -> np.ndarray:
        status = np.asarray(status)
        assert status.shape == (n,) and status.dtype == np.int8, (
            f"{what}: add() of {n} rows returned {status.dtype} of shape {status.shape}; it "
            f"must return one int8 status per row, shape ({n},)")
        bad = sorted(set(status.tolist()) - set(STATUSES))
        assert not bad, f"{what}: add() returned statuses {bad}, not one of {STATUSES}"
        return status

    @staticmethod
    def _fail(what: str, differences: list[str], hint: str, compared: bool = True) -> None:
        """Raise the differences (``compared``: two ways that must agree) or the problems."""
        if not differences:
            return
        if compared:  # raised, not asserted: pytest would append the list's repr
            raise AssertionError(explain(what, differences, hint))
        n, more = len(differences), len(differences) - 5
        lines = [f"{what}: {n} problem{'s' if n != 1 else ''} with the archive contract:",
                 *(f"  {d}" for d in differences[:5]),
                 *([f"  ... and {more} more"] if more > 0 else []), hint]
        raise AssertionError("\n".join(lines))

    # -- the checks ------------------------------------------------------------------------

    def test_archive_is_made_with_the_core_arguments_and_starts_empty(self, metric, fitness):
        archive = self.make(metric, fitness)
        what = self._name(metric, fitness)
        missing = [m for m in _ARCHIVE_METHODS if not callable(getattr(archive, m, None))]
        assert not missing, f"{what} lacks the methods {missing} of the archive contract"
        assert archive.num_elites == 0, f"{what}: a new archive has {archive.num_elites} elites"
        elites = archive.elites()
        for field in _ELITE_FIELDS:
            shape = np.shape(getattr(elites, field))
            expected = (0, self.dim) if field == "behaviour" else (0,)
            assert shape == expected, (
                f"{what}: a new archive's elites().{field} has shape {shape}, not {expected}")
        assert len(elites) == 0 and np.shape(archive.elite_ids()) == (0,), (
            f"{what}: a new archive has elites")
        stats = archive.stats()
        assert stats.num_elites == 0 and stats.coverage == 0, (
            f"{what}: a new archive's stats() are {stats}")
        assert math.isnan(stats.obj_max) and math.isnan(stats.obj_mean), (
            f"{what}: an empty archive's obj_max and obj_mean must be nan, got {stats}")
        empty = self.rows(metric, n=0)
        self._statuses(empty.add_to(archive), 0, what)
        flushed = np.asarray(archive.flush())
        assert flushed.shape == (0,) and flushed.dtype == np.int8, (
            f"{what}: flush() of an empty archive returned {flushed.dtype} {flushed.shape}, "
            "not an empty int8 array")

    def test_a_batch_gives_what_the_same_rows_give_one_at_a_time(self, metric, fitness):
        what = self._name(metric, fitness)
        rows, more = self.rows(metric, seed=0), self.rows(metric, seed=1)
        n = len(rows)
        singles, whole, chunked = (self.make(metric, fitness) for _ in range(3))
        one = np.concatenate([self._statuses(rows[i:i + 1].add_to(singles), 1, what)
                              for i in range(n)])
        parts, lo, k = [], 0, 0
        while lo < n:  # batches of 1, 2, 3, 5, 8, 13, ... rows
            part = rows[lo:lo + (1, 2, 3, 5, 8, 13, 21, 34)[k % 8]]
            parts.append(self._statuses(part.add_to(chunked), len(part), what))
            lo, k = lo + len(part), k + 1
        batched = {"in one batch": (whole, self._statuses(rows.add_to(whole), n, what)),
                   "in batches of 1, 2, 3, 5, 8, ... rows": (chunked, np.concatenate(parts))}
        hint = ("add() must give the same result in one batch as one row at a time (the core "
                "inserts batches of any size, and rebuilds an archive on resume by replaying "
                "its rows one batch at a time)")
        for how, (archive, got) in batched.items():
            diffs = _status_differences(got, one) + archive_differences(archive, singles)
            self._fail(f"{what}: adding {n} rows {how} and one at a time", diffs, hint)
        # state the elites do not show must agree too: the same later rows, then flush()
        later_one = more.add_to(singles)
        flushed_one = np.asarray(singles.flush())
        for how, (archive, _) in batched.items():
            diffs = _status_differences(more.add_to(archive), later_one, "later row")
            flushed = np.asarray(archive.flush())
            if flushed.shape != flushed_one.shape or not np.array_equal(flushed, flushed_one):
                diffs.append(f"flush() returned {_short(flushed)} vs {_short(flushed_one)}")
            diffs += archive_differences(archive, singles)
            self._fail(f"{what}: adding {n} rows {how} and one at a time, then the same "
                       f"{len(more)} later rows in one batch to both, then flush(),", diffs,
                       hint)

    def test_a_rejected_row_changes_nothing_and_a_stored_one_is_an_elite(self, metric, fitness):
        what = self._name(metric, fitness)
        archive = self.make(metric, fitness)
        rows = self.rows(metric)
        problems: list[str] = []
        before = self._state(archive, what)
        for i in range(len(rows)):
            row = rows[i:i + 1]
            status = int(self._statuses(row.add_to(archive), 1, what)[0])
            after = self._state(archive, what)
            sid = int(row.solution_id[0])
            if status == 0 and after != before:
                problems.append(f"row {i} (solution {sid}) was rejected but changed "
                                f"{', '.join(_state_differences(before, after))}")
            if status in (1, 2) and sid not in np.asarray(archive.elite_ids()).tolist():
                problems.append(f"row {i} (solution {sid}) got status {STATUSES[status]} but "
                                "is not an elite")
            before = after
        self._fail(f"{what}, adding {len(rows)} rows one at a time", problems,
                   "a rejected row must leave the archive exactly as it was (the core logs only "
                   "the rows with a status above 0, and replays them on resume); a row reported "
                   "improved or new cell is an elite", compared=False)

    def _full(self, metric: str, fitness: str) -> tuple[Any, ArchiveRows]:
        """An archive that took ``rows(metric)`` and flushed, and those rows."""
        archive = self.make(metric, fitness)
        rows = self.rows(metric)
        rows.add_to(archive)
        archive.flush()
        assert archive.num_elites, (
            f"{self._name(metric, fitness)}: no elites after {len(rows)} rows")
        return archive, rows

    def _probes(self, archive: Any, metric: str, n: int = 12) -> Iterator[tuple[int, int, Any]]:
        """Up to ``n`` occupied cells, spread over the elites, each with a behaviour that falls
        in it: ``(task, cell, behaviour (dim,))``. The behaviour is the cell's centroid where
        the archive has centroids (an elite of the growing archive can lie farther from its
        centroid than the two closest centroids lie apart, and a row there grows the archive),
        else the elite's own behaviour."""
        el = archive.elites()
        tasks, cells = np.asarray(el.task).tolist(), np.asarray(el.cell).tolist()
        occupied = set(zip(tasks, cells, strict=True))
        for i in np.unique(np.linspace(0, len(tasks) - 1, n).astype(int)).tolist():
            centroids = self.centroids_of(archive, tasks[i])
            if centroids is None:
                yield tasks[i], cells[i], np.asarray(el.behaviour[i], dtype=np.float32)
                continue
            at = np.asarray(centroids[cells[i]], dtype=np.float32)
            if metric == "cosine" and not at.any():
                continue  # a zero vector is at distance 1 from every centroid, its own too
            cell = int(_centroid_distances(metric, at, centroids).argmin())  # ties: lowest
            if (tasks[i], cell) in occupied:
                yield tasks[i], cell, at

    @staticmethod
    def _elite_of(archive: Any, task: int, cell: int) -> tuple[int, float, float] | None:
        """(solution id, fitness, size) of the elite of ``(task, cell)``; None when empty."""
        el = archive.elites()
        hit = np.flatnonzero((np.asarray(el.task) == task) & (np.asarray(el.cell) == cell))
        if not hit.size:
            return None
        j = int(hit[0])
        return int(el.solution_id[j]), float(el.fitness[j]), float(el.size[j])

    @staticmethod
    def _probe(task: int, sid: int, fitness: float, size: float, at: Any) -> ArchiveRows:
        return ArchiveRows(task=np.array([task], dtype=np.int64),
                           solution_id=np.array([sid], dtype=np.int64),
                           fitness=np.array([fitness], dtype=np.float64),
                           size=np.array([size], dtype=np.float64),
                           behaviour=np.asarray(at, dtype=np.float32)[None])

    def test_a_worse_row_in_a_full_cell_is_rejected_and_changes_nothing(self, metric, fitness):
        what = self._name(metric, fitness)
        archive, rows = self._full(metric, fitness)
        worst, largest = float(rows.fitness.min()) - 1.0, float(rows.size.max()) + 1.0
        problems: list[str] = []
        for k, (task, cell, at) in enumerate(self._probes(archive, metric)):
            before = self._state(archive, what)
            probe = self._probe(task, 10**9 + k, worst, largest, at)
            status = int(self._statuses(probe.add_to(archive), 1, what)[0])
            if status != 0:
                problems.append(f"a worse row in task {task}, cell {cell} got "
                                f"status {STATUSES[status]}")
            elif (after := self._state(archive, what)) != before:
                problems.append(f"a worse row in task {task}, cell {cell} was rejected but "
                                f"changed {', '.join(_state_differences(before, after))}")
        self._fail(f"{what}, adding worse rows to full cells (at the cell's centroid, or its "
                   f"elite's behaviour; a lower fitness, a larger size) after {len(rows)} rows",
                   problems, "a full cell keeps its better elite, and a rejected row changes "
                   "nothing", compared=False)

    def test_the_fitness_rule_decides_who_keeps_a_full_cell(self, metric, fitness):
        what = self._name(metric, fitness)
        archive, rows = self._full(metric, fitness)
        newcomers = (("a better row", 1.0, 0.0),
                     ("a row of equal fitness and smaller size", 0.0, -0.5),
                     ("a row of equal fitness and size", 0.0, 0.0))
        problems: list[str] = []
        for k, (task, cell, at) in enumerate(self._probes(archive, metric)):
            label, more_fitness, more_size = newcomers[k % len(newcomers)]
            incumbent = self._elite_of(archive, task, cell)
            if incumbent is None:
                continue
            _, f, size = incumbent
            replaces = {"so": more_fitness > 0, "mo": more_fitness > 0 or more_size < 0,
                        "diversity": False}.get(fitness, None)
            if replaces is None:
                continue  # a rule of the archive's own: the core's rules only
            sid = 10**9 + k
            probe = self._probe(task, sid, f + more_fitness, size + more_size, at)
            status = int(self._statuses(probe.add_to(archive), 1, what)[0])
            expected = 1 if replaces else 0
            now = self._elite_of(archive, task, cell)
            if status != expected:
                problems.append(f"{label} in task {task}, cell {cell} (elite fitness {f!r}, "
                                f"size {size!r}) got status {STATUSES[status]}, not "
                                f"{STATUSES[expected]}")
            elif (now is not None and now[0] == sid) != replaces:
                problems.append(f"{label} in task {task}, cell {cell} got status "
                                f"{STATUSES[status]}, but the cell's elite is now solution "
                                f"{now[0] if now else None}")
        self._fail(f"{what}, adding rows to full cells (at the cell's centroid, or its elite's "
                   f"behaviour) after {len(rows)} rows", problems,
                   "the fitness rule decides (game.archives): 'so' replaces the elite on a "
                   "strictly greater fitness; 'mo' on a greater fitness, or an equal fitness "
                   "and a strictly smaller size; 'diversity' never; a tie keeps the incumbent",
                   compared=False)

    def test_state_is_json_and_a_restored_archive_continues_identically(self, metric, fitness):
        what = self._name(metric, fitness)
        rows = self.rows(metric)
        n = len(rows)
        hint = ("state() must hold everything that decides later inserts, as JSON data, and "
                "load_state() must restore all of it into a new archive made with the same "
                "arguments")
        for cut in (0, n // 8, n // 2):
            whole, first, restored = (self.make(metric, fitness) for _ in range(3))
            rows[:cut].add_to(whole)
            rows[:cut].add_to(first)
            state = first.state()
            text = self._state(first, what)
            at_cut = f"{what}: state() after {cut} rows"
            rows[cut:].add_to(first)  # a state that shares arrays with the archive changes now
            try:
                late = state_to_json(state)
            except TypeError:
                late = None
            self._fail(f"{at_cut}, encoded now and after more rows,",
                       ["state() changed"] if late != text else [],
                       "state() must return copies, not the archive's own arrays")
            back = state_from_json(text)
            try:
                restored.load_state(back)
            except Exception as exc:
                raise AssertionError(
                    f"{at_cut}, read back from JSON, could not be loaded into a new archive: "
                    f"{type(exc).__name__}: {exc}") from exc
            diffs = _state_differences(text, self._state(restored, what))
            diffs += archive_differences(restored, whole)
            self._fail(f"{at_cut}, and the archive restored from it as JSON,", diffs, hint)
            statuses = self._statuses(rows[cut:].add_to(restored), n - cut, what)
            expected = rows[cut:].add_to(whole)
            diffs = _status_differences(statuses, expected, f"row {cut} +")
            flushed, flushed_whole = np.asarray(restored.flush()), np.asarray(whole.flush())
            if flushed.shape != flushed_whole.shape or not np.array_equal(flushed,
                                                                          flushed_whole):
                diffs.append(f"flush() returned {_short(flushed)} vs {_short(flushed_whole)}")
            diffs += archive_differences(restored, whole)
            diffs += _state_differences(self._state(restored, what), self._state(whole, what))
            self._fail(f"{what}: restored from the state after {cut} rows, then given the "
                       f"other {n - cut}, and never interrupted", diffs, hint)

    def test_elites_are_inserted_rows_in_their_own_cells(self, metric, fitness):
        what = self._name(metric, fitness)
        problems: dict[str, str] = {}  # each problem once, where it first shows
        for seed in (0, 1):
            archive = self.make(metric, fitness)
            rows = self.rows(metric, seed=seed)
            for i in range(len(rows) + 1):  # after every row (cells move), then after flush()
                if i < len(rows):
                    rows[i:i + 1].add_to(archive)
                else:
                    archive.flush()
                when = f"after {i + 1} rows" if i < len(rows) else "after flush()"
                for p in self._cell_problems(archive, rows, metric):
                    problems.setdefault(f"{seed}: {p}", f"rows {seed}, {when}: {p}")
        self._fail(f"{what}, the elites", list(problems.values()),
                   "each elite is a row inserted into its task, as given, in a cell of its own, "
                   "nearest its own cell's centroid", compared=False)

    def _cell_problems(self, archive: Any, rows: ArchiveRows, metric: str) -> list[str]:
        out: list[str] = []
        el = archive.elites()
        task, cell = np.asarray(el.task), np.asarray(el.cell)
        sid, fit = np.asarray(el.solution_id), np.asarray(el.fitness)
        size, beh = np.asarray(el.size), np.asarray(el.behaviour)
        n = task.shape[0]
        for name, a, shape in (("task", task, (n,)), ("cell", cell, (n,)),
                               ("solution_id", sid, (n,)), ("fitness", fit, (n,)),
                               ("size", size, (n,)), ("behaviour", beh, (n, self.dim))):
            if a.shape != shape:
                return [f"elites().{name} has shape {a.shape}, not {shape}"]
        if len(el) != n or archive.num_elites != n:
            out.append(f"len(elites()) is {len(el)} and num_elites {archive.num_elites}, but "
                       f"elites() holds {n}")
        if not np.array_equal(np.asarray(archive.elite_ids()), sid):
            out.append(f"elite_ids() {_short(np.asarray(archive.elite_ids()))} are not "
                       f"elites().solution_id {_short(sid)}")
        if n and not (np.diff(task * (cell.max() + 1) + cell) > 0).all():
            out.append("elites() are not ordered by task then cell, one per (task, cell)")
        capacity = self.n_cell if self.cells_per_task is None else self.cells_per_task
        if n and (task.min() < 0 or task.max() >= self.n_task):
            out.append(f"elite tasks {_short(np.unique(task))} outside [0, {self.n_task})")
        if n and (cell.min() < 0 or cell.max() >= capacity):
            out.append(f"elite cells {_short(np.unique(cell))} outside [0, {capacity})")
        for t, count in zip(*np.unique(task, return_counts=True), strict=True):
            if count > capacity:
                out.append(f"task {t} holds {count} elites, more than {capacity}")
        index = {s: i for i, s in enumerate(rows.solution_id.tolist())}
        for i in range(n):
            j = index.get(int(sid[i]))
            if j is None:
                out.append(f"elite {i} (task {task[i]}, cell {cell[i]}) has solution id "
                           f"{sid[i]}, which no row had")
                continue
            given = (int(rows.task[j]), float(rows.fitness[j]), float(rows.size[j]))
            if (int(task[i]), float(fit[i]), float(size[i])) != given or not np.array_equal(
                    beh[i].astype(np.float32), rows.behaviour[j]):
                out.append(f"elite {i} (solution {sid[i]}) is in task {task[i]} with fitness "
                           f"{fit[i]!r}, size {size[i]!r}, behaviour {_short(beh[i])}; it was "
                           f"inserted into task {given[0]} with {given[1]!r}, {given[2]!r}, "
                           f"{_short(rows.behaviour[j])}")
        for t in np.unique(task).tolist():
            centroids = self.centroids_of(archive, t)
            if centroids is None:
                continue
            for i in np.flatnonzero(task == t).tolist():
                c = int(cell[i])
                if c >= centroids.shape[0]:
                    out.append(f"task {t}: an elite is in cell {c}, but the task has "
                               f"{centroids.shape[0]} centroids")
                    continue
                d = _centroid_distances(metric, beh[i], centroids)
                nearest = int(d.argmin())
                if d[c] > d[nearest] + 1e-4 * (1.0 + abs(d[nearest])):
                    out.append(f"task {t}: the elite of cell {c} (solution {sid[i]}) is at "
                               f"{d[c]:.6g} from its centroid but at {d[nearest]:.6g} from "
                               f"cell {nearest}'s")
        return out

    def test_stats_describe_the_elites(self, metric, fitness):
        what = self._name(metric, fitness)
        archive = self.make(metric, fitness)
        self.rows(metric).add_to(archive)
        archive.flush()
        stats = archive.stats()
        fit = np.asarray(archive.elites().fitness, dtype=np.float64)
        n = fit.shape[0]
        problems = []
        if stats.num_elites != n:
            problems.append(f"num_elites is {stats.num_elites}, elites() holds {n}")
        if not 0 < stats.coverage <= 1:
            problems.append(f"coverage {stats.coverage!r} is not in (0, 1] with {n} elites")
        if not _same(float(stats.obj_max), float(fit.max())):
            problems.append(f"obj_max {stats.obj_max!r}, the best elite's fitness {fit.max()!r}")
        if not math.isclose(stats.obj_mean, fit.mean(), rel_tol=1e-12, abs_tol=1e-12):
            problems.append(f"obj_mean {stats.obj_mean!r}, the elites' mean fitness "
                            f"{fit.mean()!r}")
        self._fail(f"{what}, stats()", problems, "stats() describes the elites, in pyribs' "
                   "vocabulary: num_elites, coverage, obj_max, obj_mean")
