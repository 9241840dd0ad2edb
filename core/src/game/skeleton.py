"""``game new-plugin NAME``: the files of a working domain plugin, to start a domain from.

:func:`write_plugin` writes the distribution folder ``game-NAME/``: a ``pyproject.toml``
(one entry point in the group ``game.plugins``, depending on ``game-core``), the module
``src/game_NAME/__init__.py`` (a tiny but real domain: rock, paper, scissors played by mixed
strategies, with its search space, variation, evaluator and domain registered by hooks that
import only ``game``'s public API), a ``README.md`` and ``tests/test_conformance.py`` (the
conformance suite, :class:`game.testing.DomainConformance`, and one hand-checked duel). The
texts are the templates below, filled in with :class:`string.Template` (``$name``), so they
need no package data. There is no ``LICENSE``: the README tells the author to add one.
"""

from __future__ import annotations

import importlib.metadata
import re
from pathlib import Path
from string import Template

from ._version import __version__
from .errors import ConfigError

#: a name that is a Python identifier part, a distribution name part and a registry name:
#: lowercase letters, digits and underscores, starting and ending with a letter or digit
NAME = re.compile(r"[a-z0-9](?:[a-z0-9_]*[a-z0-9])?")
#: names whose distribution ``game-NAME`` is the core's own
RESERVED = frozenset({"core"})

PYPROJECT = '''\
[build-system]
requires = ["setuptools>=68"]
build-backend = "setuptools.build_meta"

[project]
name = "game-$name"
version = "0.1.0"
description = "A GAME domain plugin: $name"
readme = "README.md"
requires-python = ">=3.11"
dependencies = ["$core_requirement", "numpy"]

[project.optional-dependencies]
test = ["pytest>=8"]

# the one line that makes this a GAME plugin: `game plugins` lists it once installed
[project.entry-points."game.plugins"]
$name = "game_$name"

[tool.setuptools.packages.find]
where = ["src"]

[tool.pytest.ini_options]
testpaths = ["tests"]
'''

MODULE = '''\
"""The $name domain for GAME: rock, paper, scissors played by mixed strategies.

A genome is a mixed strategy: the probabilities of playing rock, paper and scissors (a point of
the simplex). A duel plays ``rounds`` rounds, both sides drawing their moves from their
strategies with the duel's seed; Red's fitness is the share of rounds it won (a draw counts
half), Blue's the rest. The features ``actions_red`` and ``actions_blue`` count each side's
moves: the built-in ``features`` descriptor makes them the behaviour, and the analysis reads
them for behavioural complexity.

Written by ``game new-plugin $name``: replace the search space, variation and evaluator with
your domain's and keep the hooks. Import only from ``game`` (its ``__all__``).
"""

from __future__ import annotations

import numpy as np
from game import Evaluator, Option, Outcome, SearchSpace, Variation, hookimpl

#: the genome kind: the variation and the evaluator declare that they work on it
ENCODING = "$name-strategy"
#: rock, paper, scissors: each move beats the one before it (paper beats rock), rock scissors
MOVES = 3


class Strategies(SearchSpace):
    """Genomes: float arrays of ``MOVES`` probabilities, non-negative, summing to 1."""

    encoding = ENCODING
    phenotype = ENCODING

    def sample(self, rng, side):
        """A uniform point of the simplex."""
        return rng.dirichlet(np.ones(MOVES))

    def validate(self, genome, side):
        """None when ``genome`` is a valid strategy, else why not."""
        g = np.asarray(genome, dtype=float)
        if g.shape != (MOVES,):
            return f"expected {MOVES} probabilities, got shape {g.shape}"
        if not np.isfinite(g).all() or (g < 0).any():
            return "probabilities must be finite and non-negative"
        if abs(g.sum() - 1.0) > 1e-6:
            return f"probabilities must sum to 1, got {g.sum():.6f}"
        return None

    def to_json(self, genome):
        """The strategy as a list of floats (the run store keeps JSON)."""
        return [float(x) for x in genome]

    def from_json(self, data):
        """The strategy back as an array."""
        return np.asarray(data, dtype=np.float64)

    def size(self, genome):
        """The number of moves the strategy plays (GAME-MO prefers fewer)."""
        return float(np.count_nonzero(np.asarray(genome) > 0.01))


class Noise(Variation):
    """Gaussian noise on the parent's probabilities, clipped at 0 and renormalised."""

    encoding = ENCODING
    n_parents = 1

    def __init__(self, sigma: float = 0.1):
        self.sigma = sigma

    def vary(self, parents, rng, side, space):
        """A child strategy from one parent strategy."""
        child = np.clip(np.asarray(parents[0], dtype=float)
                        + rng.normal(0.0, self.sigma, MOVES), 0.0, None)
        total = child.sum()
        return child / total if total > 0 else np.full(MOVES, 1.0 / MOVES)


class Duel(Evaluator):
    """Plays ``rounds`` rounds of rock, paper, scissors between two strategies."""

    phenotype = ENCODING

    def __init__(self, rounds: int = 20):
        self.rounds = rounds
        self.features = {"actions_red": MOVES, "actions_blue": MOVES}

    def evaluate(self, matchups):
        """One outcome per matchup, in order; each depends only on its genomes and seed."""
        return [self._duel(m) for m in matchups]

    def _duel(self, m):
        rng = np.random.default_rng(m.seed)  # the duel's seed: never hash() or the clock
        red = self._moves(rng, m.red)
        blue = self._moves(rng, m.blue)
        beats = (red - blue) % MOVES  # 0: a draw, 1: Red's move beats Blue's, 2: Blue's wins
        f_red = float(np.mean(np.where(beats == 1, 1.0, np.where(beats == 0, 0.5, 0.0))))
        return Outcome(f_red, 1.0 - f_red, features={
            "actions_red": np.bincount(red, minlength=MOVES).astype(float),
            "actions_blue": np.bincount(blue, minlength=MOVES).astype(float),
        })

    def _moves(self, rng, strategy):
        p = np.asarray(strategy, dtype=float)
        return rng.choice(MOVES, size=self.rounds, p=p / p.sum())


#: a run in seconds: the domain's recommended settings, also its `quick` preset
QUICK = {"n_gen": 4, "n_task": 10, "n_cell": 5, "budget": 1000, "n_init": 20}


@hookimpl
def register_search_spaces(register):
    """Mixed strategies over the three moves."""
    register("$name", Strategies)


@hookimpl
def register_variations(register):
    """Gaussian noise on the probabilities."""
    register("$name", Noise,
             options={"sigma": Option(0.1, min=0.0, max=10.0, help="mutation noise")})


@hookimpl
def register_evaluators(register):
    """The rock, paper, scissors duel."""
    register("$name", Duel,
             options={"rounds": Option(20, min=1, max=100_000, help="rounds per duel")})


@hookimpl
def register_domains(register):
    """The $name domain, with small settings so a run takes seconds."""
    register(
        "$name",
        search_space="$name",
        variation="$name",
        evaluator="$name",
        descriptors=["features"],  # the built-in descriptor: the move counts
        config=QUICK,
        presets={"quick": QUICK},
        help="$name: rock, paper, scissors by mixed strategies (from game new-plugin)",
        # Red's score of a duel in [0, 1], for Elo and QD-scores: its share of the rounds
        score=lambda fitness_red, fitness_blue: fitness_red,
    )
'''

TESTS = '''\
"""The $name domain passes the conformance suite every GAME domain plugin runs."""

import numpy as np
from game import Matchup
from game.testing import DomainConformance
from game_$name import Duel


class TestConformance(DomainConformance):
    domain = "$name"
    plugins = "game-$name"


class TestConformanceOneRound(DomainConformance):
    domain = "$name"
    plugins = "game-$name"
    options = {"rounds": 1}


def test_rock_loses_every_round_to_paper():
    rock, paper = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    (o,) = Duel(rounds=5).evaluate([Matchup(rock, paper, 0)])
    assert (o.fitness_red, o.fitness_blue) == (0.0, 1.0)
    assert o.features["actions_red"].tolist() == [5.0, 0.0, 0.0]
    assert o.features["actions_blue"].tolist() == [0.0, 5.0, 0.0]
'''

README = '''\
# game-$name

A domain plugin for [GAME](https://github.com/game-qd/game), written by
`game new-plugin $name`: rock, paper, scissors played by mixed strategies, a placeholder to
replace with your own domain (`src/game_$name/__init__.py`).

```sh
pip install -e .            # registers the entry point: `game plugins` lists $name
pytest                      # the conformance suite (game.testing.DomainConformance)
game run --plugin $name --out runs/$name
```

Keep the hooks and the `game.plugins` entry point in `pyproject.toml`; import only from
`game` (its `__all__`) and `game.testing`. An evaluator that reports the features
`actions_red` and `actions_blue` (counts per action type) gets behavioural complexity in
`game analyze`; the domain's `score=` maps a duel's two fitnesses to Red's score in [0, 1]
for Elo and QD-scores.

No licence was chosen for you: add a `LICENSE` file (and the `license` field of
`pyproject.toml`) before you share this plugin.
'''

#: the files of the distribution folder, relative to it, and their templates
FILES = {
    "pyproject.toml": PYPROJECT,
    "README.md": README,
    "src/game_$name/__init__.py": MODULE,
    "tests/test_conformance.py": TESTS,
}


def check_name(name: str) -> None:
    """Raise :class:`~game.errors.ConfigError` (one line) unless ``name`` can name a plugin:
    its domain, entry point, package ``game_NAME`` and distribution ``game-NAME``."""
    if not NAME.fullmatch(name):
        raise ConfigError(
            f"plugin name {name!r} is not a valid Python identifier part: use lowercase "
            "letters, digits and underscores, starting and ending with a letter or digit "
            "(e.g. my_domain)")
    if name in RESERVED:
        raise ConfigError(f"plugin name {name!r} is reserved (game-{name} is GAME's own "
                          "distribution); choose another")
    try:
        importlib.metadata.distribution(f"game-{name}")
    except importlib.metadata.PackageNotFoundError:
        return
    raise ConfigError(f"a distribution game-{name} is already installed; choose another name "
                      f"(or `pip uninstall game-{name}` first)")


def plugin_files(name: str) -> dict[str, str]:
    """The files of plugin ``name``'s distribution folder: relative path -> text."""
    major, minor = (int(x) for x in __version__.split(".")[:2])
    # the core releases this one's API holds for: the same minor before 1.0, then the major
    upper = f"{major}.{minor + 1}" if major == 0 else f"{major + 1}"
    values = {"name": name, "core_requirement": f"game-core>={major}.{minor},<{upper}"}
    return {Template(path).substitute(values): Template(text).substitute(values)
            for path, text in FILES.items()}


def write_plugin(name: str, out: str | Path = ".") -> Path:
    """Write the distribution folder ``OUT/game-NAME`` of a working domain plugin ``name``.

    Everything is checked before anything is written: the name (:func:`check_name`) and that
    the folder does not exist yet (:class:`~game.errors.ConfigError` otherwise). ``out`` is
    created when missing. Returns the folder.
    """
    check_name(name)
    target = Path(out) / f"game-{name}"
    if target.exists():
        raise ConfigError(f"{target} already exists; remove it or choose another --out")
    files = plugin_files(name)
    for rel, text in files.items():
        path = target / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return target
