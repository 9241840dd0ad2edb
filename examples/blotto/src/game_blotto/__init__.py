"""Example GAME domain: a continuous Colonel Blotto duel.

Each side splits one unit of troops over ``fields`` battlefields (a genome is the allocation,
a point of the simplex). Troops arrive over ``steps`` timesteps, each field's arrival noisy
with the duel's seed; at the end a side wins a field by having more troops there. Fitness
is the share of fields won (a tie counts half), so Red + Blue = 1 (zero-sum). Blotto is
intransitive: every allocation is beaten by another, so there is no single best solution and
coevolution keeps finding new ones, which makes it a small, honest test bed for GAME.

This package is the tutorial plugin: copy it to start a domain of your own.
"""

from __future__ import annotations

import time

import numpy as np
from game import Evaluator, Option, Outcome, Renderer, SearchSpace, Variation, hookimpl

ENCODING = "blotto-allocation"


class Allocations(SearchSpace):
    """Genomes: float arrays of length ``fields``, non-negative, summing to 1."""

    encoding = ENCODING
    phenotype = ENCODING

    def __init__(self, fields: int = 5):
        if fields < 2:
            raise ValueError("domain.fields must be at least 2")
        self.fields = fields

    def sample(self, rng, side):
        """A uniform point of the simplex."""
        return rng.dirichlet(np.ones(self.fields))

    def validate(self, genome, side):
        """None when ``genome`` is a valid allocation, else why not."""
        g = np.asarray(genome, dtype=float)
        if g.shape != (self.fields,):
            return f"expected {self.fields} fields, got shape {g.shape}"
        if not np.isfinite(g).all() or (g < 0).any():
            return "allocations must be finite and non-negative"
        if abs(g.sum() - 1.0) > 1e-6:
            return f"allocations must sum to 1, got {g.sum():.6f}"
        return None

    def to_json(self, genome):
        """The allocation as a list of floats."""
        return [float(x) for x in genome]

    def from_json(self, data):
        """The allocation back as an array."""
        return np.asarray(data, dtype=np.float64)

    def size(self, genome):
        """The number of fields with troops (GAME-MO prefers fewer)."""
        return float(np.count_nonzero(np.asarray(genome) > 0.01))


class Mutation(Variation):
    """Uniform crossover of the two parents, then Gaussian noise, clipped and renormalised."""

    encoding = ENCODING
    n_parents = 2

    def __init__(self, sigma: float = 0.1):
        self.sigma = sigma

    def vary(self, parents, rng, side, space):
        """A child allocation from two parent allocations."""
        a, b = (np.asarray(p, dtype=float) for p in parents)
        child = np.where(rng.random(a.shape) < 0.5, a, b)
        child = np.clip(child + rng.normal(0.0, self.sigma, a.shape), 0.0, None)
        total = child.sum()
        return child / total if total > 0 else np.full(a.shape, 1.0 / a.size)


class Duel(Evaluator):
    """Plays Blotto duels; ``work_ms`` burns CPU per duel to emulate a costly simulator."""

    phenotype = ENCODING
    trajectory = "blotto-strengths"

    def __init__(self, fields: int = 5, steps: int = 10, noise: float = 0.2, work_ms: float = 0.0):
        self.fields, self.n_steps, self.noise, self.work_ms = fields, steps, noise, work_ms
        self.features = {"margins": fields, "allocations": 2 * fields}
        self.outcome_bytes = 4 * steps * 2 * fields  # the float32 trajectory

    def evaluate(self, matchups):
        """One outcome per matchup."""
        return [self._duel(m) for m in matchups]

    def _duel(self, m):
        if self.work_ms > 0:
            end = time.perf_counter() + self.work_ms / 1000
            while time.perf_counter() < end:
                pass
        rng = np.random.default_rng(m.seed)
        red, blue = np.asarray(m.red, dtype=float), np.asarray(m.blue, dtype=float)
        # troops arrive over the steps, each field's arrival rate perturbed by the seed
        rates = 1.0 + self.noise * rng.uniform(-1, 1, size=(2, self.fields))
        ramp = np.minimum(1.0, np.arange(1, self.n_steps + 1)[:, None, None] / self.n_steps
                          * rates[None])
        strengths = ramp * np.stack([red, blue])[None]  # (steps, 2, fields)
        final = strengths[-1]
        won = np.where(final[0] > final[1], 1.0, np.where(final[0] < final[1], 0.0, 0.5))
        f_red = float(won.mean())
        return Outcome(
            f_red, 1.0 - f_red,
            features={"margins": final[0] - final[1], "allocations": np.concatenate([red, blue])},
            trajectory=strengths.astype(np.float32),
        )


class Bars(Renderer):
    """Each field as a red and a blue bar, heights the troops present at that timestep."""

    trajectory = "blotto-strengths"

    def __init__(self, frame_size: int = 64):
        self.frame_shape = (frame_size, frame_size, 3)

    def render(self, outcome, timesteps):
        """``(len(timesteps), H, W, 3)`` uint8 frames."""
        h, w, _ = self.frame_shape
        s = np.asarray(outcome.trajectory)
        fields = s.shape[2]
        frames = np.full((len(timesteps), h, w, 3), 255, dtype=np.uint8)
        slot = w // (2 * fields)
        for i, t in enumerate(timesteps):
            for side, colour in ((0, (220, 40, 40)), (1, (40, 60, 220))):
                for f in range(fields):
                    height = int(round(min(1.0, float(s[t - 1, side, f])) * (h - 1)))
                    x0 = (2 * f + side) * slot
                    frames[i, h - height :, x0 : x0 + slot - 1] = colour
        return frames


#: the number of battlefields, shared by the search space and the evaluator
FIELDS = Option(5, min=2, max=1000, help="battlefields")


@hookimpl
def register_search_spaces(register):
    """The allocation simplex."""
    register("blotto", Allocations, options={"fields": FIELDS})


@hookimpl
def register_variations(register):
    """Crossover plus Gaussian mutation."""
    register("blotto", Mutation,
             options={"sigma": Option(0.1, min=0.0, max=10.0, help="mutation noise")})


@hookimpl
def register_evaluators(register):
    """The Blotto duel."""
    register("blotto", Duel, options={
        "fields": FIELDS,
        "steps": Option(10, min=1, max=10_000, help="timesteps over which troops arrive"),
        "noise": Option(0.2, min=0.0, max=1.0, help="spread of the arrival rates, 1 +- noise"),
        "work_ms": Option(0.0, min=0.0, max=60_000.0, help="CPU time burnt per duel"),
    })


@hookimpl
def register_renderers(register):
    """Bar charts of the troops."""
    register("blotto", Bars, options={"frame_size": Option(64, min=8, max=2048)})


#: a run in seconds: the domain's recommended settings, also its `quick` preset
QUICK = {"n_gen": 4, "n_task": 10, "n_cell": 5, "budget": 1000, "n_init": 20}


@hookimpl
def register_domains(register):
    """The blotto domain, with small settings so a run takes seconds."""
    register(
        "blotto",
        search_space="blotto",
        variation="blotto",
        evaluator="blotto",
        renderer="blotto",
        descriptors=["features", "pixels"],
        config=QUICK,
        presets={"quick": QUICK},
        help="continuous Colonel Blotto: split troops over battlefields (example domain)",
        score=lambda fitness_red, fitness_blue: fitness_red,  # the share of fields Red won
    )


@hookimpl
def register_studies(register):
    """A study of the tutorial domain: how a domain ships its own (see ``study.py``)."""
    register("blotto-variants", _study,
             help="GAME against its one-sided baseline and random search on Colonel Blotto")


def _study():
    from .study import STUDY  # imported when the study is used: `game` starts fast

    return STUDY
