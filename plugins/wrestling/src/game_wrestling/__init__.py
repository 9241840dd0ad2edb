"""GAME domain: 2-D soft-robot wrestling (the paper's second case study) on pymunk.

Two voxel robots start at the two walls of an arena 30 voxels wide, facing each other; each
scores the share of 200 timesteps in which it is the one closer to the centre. Genomes are
5x5 grids of voxel types (:mod:`.morphology`); duels are mass-spring simulations
(:mod:`.physics`, :mod:`.duel`); frames are drawn by a numpy rasteriser (:mod:`.render`);
the domain brings two descriptors, ``positions`` and ``handcrafted`` (:mod:`.descriptors`).
The paper's vision embedding (``--descriptor clip``) comes from the game-clip plugin.
"""

from __future__ import annotations

from game import Option, hookimpl

from . import physics
from .descriptors import Handcrafted, Positions
from .duel import Duel, DuelRecord
from .morphology import Bodies, Mutation
from .render import ArenaRenderer, write_video

__version__ = "0.1.0"
__all__ = ["ArenaRenderer", "Bodies", "Duel", "DuelRecord", "Handcrafted", "Mutation",
           "Positions", "write_video"]

#: settings for a first try (``game run --plugin wrestling``): under a minute on 2 cores
CONFIG = {"n_gen": 2, "n_task": 8, "n_cell": 5, "budget": 400, "n_init": 40}
PRESETS = {
    # the paper's Wrestling settings (Section "Case study: Wrestling"), with its vision
    # embedding descriptor from game-clip
    "paper": {"n_gen": 10, "n_task": 50, "n_cell": 20, "budget": 20000, "n_init": 100,
              "components": {"descriptor": "clip"}},
    # a full run that shows coevolution at work in a few minutes on 2 cores
    "quick": {"n_gen": 4, "n_task": 10, "n_cell": 10, "budget": 2000, "n_init": 50},
}


#: options shared by two components
GRID = Option(5, min=1, max=20, help="the robots' grid is grid x grid voxels")
ARENA = Option(physics.ARENA, min=4.0, max=1000.0, help="arena width in voxels")


@hookimpl
def register_search_spaces(register):
    """5x5 voxel robots."""
    register("wrestling", Bodies, options={"grid": GRID},
             help="grids of voxel types 0-6, connected, with an actuator")


@hookimpl
def register_variations(register):
    """Add, delete or retype voxels."""
    register("wrestling", Mutation, options={"mutations": Option(3, min=1, max=100)},
             help="k mutations of one parent: add, delete or change a voxel (1/3 each)")


@hookimpl
def register_evaluators(register):
    """The pymunk wrestling duel."""
    register("wrestling", Duel,
             options={"grid": GRID,
                      "steps": Option(physics.STEPS, min=1, max=10_000, help="timesteps"),
                      "substeps": Option(physics.SUBSTEPS, min=1, max=100),
                      "iterations": Option(physics.ITERATIONS, min=1, max=1000),
                      "period": Option(physics.PERIOD, min=2, max=10_000),
                      "amplitude": Option(physics.AMPLITUDE, min=0.0, max=0.9),
                      "response": Option(physics.RESPONSE, min=0.001, max=1.0,
                                         help="share of the way to its target an actuator "
                                              "moves per timestep (EvoGym's 0.165; 1: none)"),
                      "arena": ARENA,
                      "probes": Option(5, min=1, max=1000)},
             help="mass-spring soft robots wrestling for the centre of the arena (pymunk)")


@hookimpl
def register_renderers(register):
    """Voxel quads over the arena."""
    register("wrestling", ArenaRenderer,
             options={"frame_size": Option(224, min=16, max=2048), "arena": ARENA},
             help="RGB frames: voxels in the paper's colours, ground and walls")


@hookimpl
def register_descriptors(register):
    """Voxel positions and a handcrafted summary."""
    register("positions", Positions,
             help="both robots' voxel-centre positions at a few timesteps (wrestling)")
    register("handcrafted", Handcrafted,
             help="each robot's velocity, height and bounce, scaled (wrestling)")


def _study():
    from .study import wrestling_variants

    return wrestling_variants()


@hookimpl
def register_studies(register):
    """The paper's Wrestling study."""
    register("wrestling-variants", _study,
             help="GAME, GAME-CVT, MTMB-ME and Random on Wrestling (the paper's case study)")


@hookimpl
def register_domains(register):
    """The wrestling domain."""
    register(
        "wrestling",
        search_space="wrestling",
        variation="wrestling",
        evaluator="wrestling",
        renderer="wrestling",
        descriptors=["positions", "handcrafted"],
        config=CONFIG,
        presets=PRESETS,
        help="2-D soft-robot wrestling (the paper's second case study), on pymunk",
        # Red's share of the timesteps closer to the centre: already a score in [0, 1]
        score=lambda fitness_red, fitness_blue: fitness_red,
    )
