"""The conformance suite for domain plugins, shipped as a pytest plugin (entry point ``pytest11``).

A domain plugin runs it on itself with a few lines in its tests::

    from game.testing import DomainConformance

    class TestMyDomain(DomainConformance):
        domain = "mydomain"            # the name given to register_domains
        plugins = "game-mydomain"      # distributions to load (GAME_LOAD_PLUGINS)
        options = {"fields": 3}        # optional domain.* options for the checks

It checks what every domain must guarantee: sampled genomes are valid, variation keeps them
valid, genomes round-trip through their JSON form, sizes are finite, evaluation is
deterministic for a fixed seed and the same in a batch as one at a time, fitness is finite,
frames have the declared shape and dtype, and every descriptor the domain names returns
behaviours of its declared dimension. The fixture ``game_plugins`` loads only the named
distributions for one test.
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
    n_samples: ClassVar[int] = 8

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

    def _genomes(self, comps, side: str, rng: np.random.Generator) -> list[Any]:
        return [comps.search_space.sample(rng, side) for _ in range(self.n_samples)]

    def _matchups(self, comps, seed: int = 7):
        from game.model import Matchup

        rng = np.random.default_rng(0)
        space = comps.search_space
        reds = self._genomes(comps, "red", rng)
        blues = self._genomes(comps, "blue", rng)
        return [Matchup(space.express(r, "red"), space.express(b, "blue"), seed)
                for r, b in zip(reds, blues, strict=True)]

    # -- the checks ------------------------------------------------------------------------

    def test_domain_is_registered_with_compatible_components(self):
        from game.plugins import registry

        assert self.domain in registry().names("domains")
        self._components()

    @pytest.mark.parametrize("side", ["red", "blue"])
    def test_sampled_genomes_are_valid(self, side):
        comps = self._components()
        for genome in self._genomes(comps, side, np.random.default_rng(1)):
            assert comps.search_space.validate(genome, side) is None

    @pytest.mark.parametrize("side", ["red", "blue"])
    def test_variation_keeps_genomes_valid(self, side):
        comps = self._components()
        space, variation = comps.search_space, comps.variation
        rng = np.random.default_rng(2)
        pool = self._genomes(comps, side, rng)
        for _ in range(4 * self.n_samples):
            parents = [pool[i] for i in rng.integers(len(pool), size=variation.n_parents)]
            child = variation.vary(parents, rng, side, space)
            assert space.validate(child, side) is None
            pool.append(child)

    def test_genomes_round_trip_through_json(self):
        comps = self._components()
        space = comps.search_space
        for side in ("red", "blue"):
            for genome in self._genomes(comps, side, np.random.default_rng(3)):
                data = json.loads(json.dumps(space.to_json(genome)))
                back = space.from_json(data)
                assert space.to_json(back) == data
                assert space.validate(back, side) is None
                assert space.size(back) == space.size(genome)

    def test_size_is_finite_and_non_negative(self):
        comps = self._components()
        for genome in self._genomes(comps, "red", np.random.default_rng(4)):
            size = comps.search_space.size(genome)
            assert np.isfinite(size) and size >= 0

    def test_evaluation_is_deterministic_and_batch_independent(self):
        comps = self._components()
        matchups = self._matchups(comps)
        first = comps.evaluator.evaluate(matchups)
        second = comps.evaluator.evaluate(matchups)
        singles = [comps.evaluator.evaluate([m])[0] for m in matchups]
        assert len(first) == len(matchups)
        for a, b, c in zip(first, second, singles, strict=True):
            assert (a.fitness_red, a.fitness_blue, a.valid) == (b.fitness_red, b.fitness_blue,
                                                                b.valid)
            assert (a.fitness_red, a.fitness_blue, a.valid) == (c.fitness_red, c.fitness_blue,
                                                                c.valid)
            for key in a.features:
                np.testing.assert_array_equal(a.features[key], b.features[key])

    def test_fitness_is_finite_and_features_are_declared(self):
        comps = self._components()
        outcomes = comps.evaluator.evaluate(self._matchups(comps))
        assert any(o.valid for o in outcomes), "no valid outcome among sampled duels"
        for o in outcomes:
            assert np.isfinite(o.fitness_red) and np.isfinite(o.fitness_blue)
            if o.valid:
                for name, length in comps.evaluator.features.items():
                    assert np.size(o.features[name]) == length, name
            else:
                assert o.reason, "an invalid outcome must say why"

    def test_frames_have_declared_shape_and_dtype(self):
        from game.components import frame_timesteps

        comps = self._components()
        if comps.renderer is None:
            pytest.skip("the domain has no renderer")
        outcome = next(o for o in comps.evaluator.evaluate(self._matchups(comps)) if o.valid)
        steps = frame_timesteps(comps.evaluator.n_steps, 3)
        frames = comps.renderer.render(outcome, steps)
        assert frames.shape == (len(steps), *comps.renderer.frame_shape)
        assert frames.dtype == np.uint8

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
            assert behaviours.shape == (len(outcomes), d.dim), name
            assert behaviours.dtype == np.float32, name
            assert np.isfinite(behaviours).all(), name
            assert d.metric in ("cosine", "euclidean"), name
