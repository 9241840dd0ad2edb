"""The conformance suite for domain plugins, shipped as a pytest plugin (entry point ``pytest11``).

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
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import Any, ClassVar

import numpy as np
import pytest


def make_run(directory: Any, plugin: str, presets: tuple[str, ...] = (), *,
             executor: str = "serial", **settings: Any):
    """Run GAME on ``plugin`` into a new run store at ``directory`` and return the store.

    ``settings`` are config overrides (``n_gen=2``, ``domain={...}``); for tests of your own.
    """
    from game.coevolution import Game
    from game.config import resolve
    from game.store import RunStore

    config = resolve(plugin, presets, overrides=settings)
    store = RunStore.create(directory, {"config": config.to_dict()})
    Game(config, store, executor=executor).run()
    return store


def run_content(store: Any) -> dict[str, Any]:
    """Everything a run store holds that must not depend on the executor, the number of
    workers or interruptions (timings excluded): compare two runs with ``==``.

    ``store`` is a :class:`game.store.RunStore` or the path of a run directory.
    """
    import sqlite3
    from pathlib import Path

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
    import attrs

    return [attrs.evolve(o, trajectory=None, frames=None) for o in evaluator.evaluate(matchups)]


def evaluate_in_fresh_process(evaluator: Any, matchups: Any,
                              hash_seed: str | None = None) -> tuple[list[Any], str]:
    """Evaluate ``matchups`` in a new ``spawn`` process whose ``PYTHONHASHSEED`` differs from
    this process's; returns its outcomes (trajectories and frames dropped) and the seed used.

    The evaluator and the matchups travel pickled, as they do to the process executor's
    workers; their classes must be importable by the child (its ``sys.path`` is this one's).
    """
    import multiprocessing
    import os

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
    from game import plugins

    def load(*names: str):
        monkeypatch.setenv("GAME_LOAD_PLUGINS", ",".join(names))
        plugins.reset()
        return plugins.registry()

    yield load
    plugins.reset()


class DomainConformance:
    """Subclass with ``domain`` (and ``plugins``, ``options``) to check a domain plugin."""

    domain: ClassVar[str] = ""
    plugins: ClassVar[str] = ""
    options: ClassVar[dict[str, Any]] = {}
    #: genomes per check, and matchups of the batch-versus-one-at-a-time check
    n_samples: ClassVar[int] = 8
    #: matchups played twice by the determinism check (rare nondeterminism needs many)
    n_determinism: ClassVar[int] = 32
    #: matchups played again in a fresh spawn process with another PYTHONHASHSEED (0: skip)
    n_fresh_process: ClassVar[int] = 4

    @pytest.fixture(autouse=True)
    def _only_this_plugin(self, monkeypatch: pytest.MonkeyPatch) -> Iterator[None]:
        from game import plugins

        if self.plugins:
            monkeypatch.setenv("GAME_LOAD_PLUGINS", self.plugins)
        plugins.reset()
        yield
        plugins.reset()

    # -- helpers ---------------------------------------------------------------------------

    def _components(self, descriptor: str | None = None):
        from game.config import build, resolve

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
        from game.model import Matchup

        space = comps.search_space
        n = n or self.n_samples
        rng_red, rng_blue = np.random.default_rng(0), np.random.default_rng(1)
        reds = self._genomes(comps, "red", rng_red, n)
        blues = self._genomes(comps, "blue", rng_blue, n)
        return [Matchup(space.express(r, "red"), space.express(b, "blue"), seed)
                for r, b in zip(reds, blues, strict=True)]

    # -- the checks ------------------------------------------------------------------------

    def test_domain_is_registered_with_compatible_components(self):
        from game.plugins import registry

        names = registry().names("domains")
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
        from game.components import frame_timesteps

        comps = self._components()
        if comps.renderer is None:
            pytest.skip("the domain has no renderer")
        outcome = next(o for o in comps.evaluator.evaluate(self._matchups(comps)) if o.valid)
        steps = frame_timesteps(comps.evaluator.n_steps, 3)
        frames = comps.renderer.render(outcome, steps)
        expected = (len(steps), *comps.renderer.frame_shape)
        assert frames.shape == expected, (
            f"rendering timesteps {list(steps)} gave frames of shape {frames.shape}, expected "
            f"{expected} (the renderer's frame_shape)")
        assert frames.dtype == np.uint8, f"frames must be uint8, got {frames.dtype}"

    def test_descriptors_have_declared_dimension(self):
        from game.executors import EvaluationJob
        from game.plugins import registry

        for name in registry().get("domains", self.domain).descriptors:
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
