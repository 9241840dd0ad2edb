"""GAME domain: Parabellum, the paper's multi-agent battle game with evolved behaviour trees.

Two sides of 160 units (32 of each of five types) fight for 100 steps on an open 100 m map;
every unit of a side runs the side's behaviour tree. Trees (:mod:`.trees`) are the genomes,
varied by the paper's five operators (:mod:`.variation`); battles run in one compiled JAX
function for any pair of trees (:mod:`.battle`, :mod:`.evaluator`); frames are drawn by a
numpy rasteriser (:mod:`.render`); the domain brings the issue's ``positions`` and
``handcrafted`` descriptors (:mod:`.descriptors`), registered as ``parabellum-positions`` and
``parabellum-handcrafted`` (game-wrestling has descriptors of the bare names; with
``--plugin parabellum``, ``--descriptor handcrafted`` means ``parabellum-handcrafted``). The
paper's vision embedding (``--descriptor clip``) comes
from the game-clip plugin.

Score for the analysis (Elo, QD-score): Red's score of a duel is ``0.5 + (f_red - f_blue) / 2``
in [0, 1]: 1 when Red destroyed all of Blue and lost nothing, 0.5 when both depleted the same
share of the other, 0 for the converse of the first.
"""

from __future__ import annotations

from game import Option, hookimpl
from game.neural import ISO_LINE_DD_OPTIONS

from .battle import ACTION_KINDS, GEOMETRIES, MAX_UNITS_PER_TYPE, UNITS
from .descriptors import VARIANTS, Handcrafted, Positions
from .evaluator import FITNESS, Battle, BattleRecord
from .neural import (
    ACTIONS,
    CONTROLLERS,
    N_ACT,
    N_OBS,
    OBSERVATION,
    Networks,
    check_controller,
)
from .render import MapRenderer
from .trees import TreeError, parse, unparse
from .variation import Mutation, Trees

__version__ = "0.1.0"
__all__ = ["ACTIONS", "ACTION_KINDS", "CONTROLLERS", "OBSERVATION", "UNITS", "Battle",
           "BattleRecord", "Handcrafted", "MapRenderer", "Mutation", "Positions", "TreeError",
           "Trees", "parse", "red_score", "unparse"]

#: settings for a first try (``game run --plugin parabellum``): a couple of minutes on 2 cores
CONFIG = {"n_gen": 2, "n_task": 8, "n_cell": 5, "budget": 256, "n_init": 64}
PRESETS = {
    # the paper's Parabellum settings (section "Case Study: Parabellum"), with its vision
    # embedding descriptor from game-clip
    "paper": {"n_gen": 20, "n_task": 100, "n_cell": 25, "budget": 100000, "n_init": 100,
              "components": {"descriptor": "clip"}},
    # a full run that shows coevolution at work in a few minutes on 2 cores
    "quick": {"n_gen": 6, "n_task": 10, "n_cell": 10, "budget": 1536, "n_init": 64},
}


def red_score(fitness_red: float, fitness_blue: float) -> float:
    """Red's score in [0, 1]: ``0.5 + (fitness_red - fitness_blue) / 2``."""
    return 0.5 + (fitness_red - fitness_blue) / 2


#: ``domain.controller``, declared by the search space, the variation and the evaluator
CONTROLLER = Option("bt", choices=CONTROLLERS,
                    help="bt: every unit of a side runs the side's behaviour tree (the "
                         "paper's); neural: the side's MLP over each unit's observation "
                         "(game.neural weights; the highest-logit valid action)")


def _neural_options():
    from game.neural import policy_options

    return policy_options()


def make_search_space(controller: str = "bt", init_depth: int = 3, init_shape: str = "reference",
                 hidden: str = "32", activation: str = "tanh", density: float = 1.0):
    """Trees (``controller = "bt"``) or :class:`game.neural.NeuralPolicies` of the neural
    controller's network (``"neural"``: :mod:`game_parabellum.neural`)."""
    check_controller(controller)
    if controller == "bt":
        return Trees(init_depth=init_depth, init_shape=init_shape)
    return Networks.build(red=(N_OBS, N_ACT), hidden=hidden, activation=activation,
                          density=density)


def make_variation(controller: str = "bt", iso_sigma: float = 0.01, line_sigma: float = 0.2,
              prune: float = 0.01, grow: float = 0.01):
    """The paper's tree operators (``"bt"``) or the core's Iso+LineDD on the network's
    weights (``"neural"``)."""
    check_controller(controller)
    if controller == "bt":
        return Mutation()
    from game.neural import IsoLineDD

    return IsoLineDD(iso_sigma=iso_sigma, line_sigma=line_sigma, prune=prune, grow=grow)


def make_battle(controller: str = "bt", hidden: str = "32", activation: str = "tanh", **options):
    """The JAX battle with either controller."""
    return Battle(controller=controller, hidden=hidden, activation=activation, **options)


@hookimpl
def register_search_spaces(register):
    """Behaviour trees of at most 100 leaves, or the neural controller's weights."""
    register("parabellum", make_search_space,
             options={"controller": CONTROLLER, **_neural_options(),
                      "init_depth": Option(3, min=0, max=10, help="random trees' depth"),
                      "init_shape": Option("reference", choices=("reference", "ours"),
                                           help="reference: depth U{0..max} per level, 2-3 "
                                                "children, cleaned; ours: 1-4 children, "
                                                "composites 30 %, a Fallback ends in an "
                                                "action")},
             help="behaviour trees (Sequence, Fallback, actions, conditions), <= 100 leaves")


@hookimpl
def register_variations(register):
    """The paper's delete / add / change / replace / crossover operators."""
    register("parabellum", make_variation,
             options={"controller": CONTROLLER, **ISO_LINE_DD_OPTIONS},
             help="bt: delete 35 %, add 21 %, change 7 %, replace 7 %, crossover 30 %; "
                  "neural: Iso+LineDD with prune/grow (game.neural)")


@hookimpl
def register_evaluators(register):
    """The JAX battle."""
    neural = _neural_options()
    register("parabellum", make_battle, options={
        "controller": CONTROLLER, "hidden": neural["hidden"],
        "activation": neural["activation"],
        "steps": Option(100, min=1, max=10_000, help="battle steps"),
        "units": Option(32, min=1, max=MAX_UNITS_PER_TYPE, help="units per type and side"),
        "probes": Option(4, min=1, max=1000, help="steps whose positions are features"),
        "batch": Option(16, min=1, max=1024,
                        help="battles per compiled call: 16 suits a CPU; on a GPU (JAX uses "
                             "one when it sees one) raise it, e.g. 1024"),
        "geometry": Option("reference", choices=GEOMETRIES,
                           help="near: 16 m between the sides, no collisions; reference: the "
                                "reference code's sectors (~40 m apart), radii and pushes, "
                                "movement noise, border sampling, cooldowns"),
        "fitness": Option("reference", choices=FITNESS,
                          help="reference: 1 - the opponent's mean health fraction per unit; "
                               "health: the opponent's depleted share of its total health"),
    },
             help="two sides of 5 x 32 units running behaviour trees for 100 steps (JAX)")


@hookimpl
def register_renderers(register):
    """Top-down dots."""
    register("parabellum", MapRenderer, options={"frame_size": Option(224, min=16, max=2048),
                                                 "dot": Option(2, min=0, max=50)},
             help="RGB frames: every living unit a dot in its side's shade of its type")


@hookimpl
def register_descriptors(register):
    """All units' positions and a handcrafted summary."""
    register("parabellum-positions", Positions,
             help="all units' positions at steps 25, 50, 75, 100 (parabellum)")
    register("parabellum-handcrafted", Handcrafted,
             options={"variant": Option("reference", choices=VARIANTS,
                                        help="reference: each side's [mean health, time], "
                                             "cosine, per side; ours: [both sides' remaining "
                                             "health, time], Euclidean")},
             help="remaining health and time until a side is wiped out (parabellum)")


@hookimpl
def register_commands(cli):
    """``game parabellum atomics``."""
    from .cli import parabellum

    cli.add_command(parabellum)


@hookimpl
def register_studies(register):
    """``parabellum-variants``: the paper's seven GAME variants and ablations;
    ``parabellum-bt-vs-neural``: trees against networks."""
    register("parabellum-variants", _study,
             help="GAME-SO, GAME-MO, no bootstrap, Diversity-only, Quality-only, Positions, "
                  "Handcrafted: size, complexity, coverage, QD-score, open-endedness, top-10 "
                  "Elo, seed robustness, atomic-usage trends, arms race")
    register("parabellum-bt-vs-neural", _neural_study,
             help="behaviour trees against neural controllers at equal budget: Elo, size, "
                  "open-endedness, joint coverage, joint Elo and head to head (trees meet "
                  "networks)")


@hookimpl
def register_report_sections(register):
    """``atomic-usage``: a Parabellum run's atomic-usage trends in ``game report``."""
    register("atomic-usage", _atomic_usage,
             help="the share of elites using each Attack target, each Go_to threshold and the "
                  "arms-race atomics, per generation (parabellum runs)")


def _study():
    from .study import make_study

    return make_study()


def _neural_study():
    from .study_neural import make_study

    return make_study()


def _atomic_usage(ctx):
    """The report section (None for a run of another domain)."""
    from .study import atomic_usage_report

    return atomic_usage_report(ctx)


@hookimpl
def register_domains(register):
    """The Parabellum domain."""
    register(
        "parabellum",
        search_space="parabellum",
        variation="parabellum",
        evaluator="parabellum",
        renderer="parabellum",
        descriptors=["parabellum-handcrafted", "parabellum-positions"],
        config=CONFIG,
        presets=PRESETS,
        help="multi-agent battle with evolved behaviour trees (the paper's first case study)",
        score=red_score,
    )
