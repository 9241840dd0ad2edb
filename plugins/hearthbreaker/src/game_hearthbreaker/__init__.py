"""GAME domain: Hearthstone deck building played by a greedy Trade agent (the paper's third
case study, "Hearthbreaker").

GAME evolves the decks (a class and 30 cards) of two classes, Red's and Blue's
(``domain.red_class``, ``domain.blue_class``). A matchup is 50 duels between the two decks,
both played by the Trade agent; fitness is the mean life difference. The card pool is the
launch Basic and Classic cards of HearthSim's hearthstone-data that the engine implements
(:mod:`.cards`, ``game hearthbreaker cards``); the engine is our own (:mod:`.engine`), not
Hearthbreaker. Modules, along the pipeline: card text to effects -- :mod:`.vocabulary` (the
ops, selectors, events and triggers as IntEnums), :mod:`.parsing` (the phrase rules, one named
rule each), :mod:`.cards` (the pool); the game -- :mod:`.state` (game, players, minions),
:mod:`.targeting` (one rule per selector), :mod:`.effects` (one handler per op),
:mod:`.actions` (the interpreter and basic actions), :mod:`.turns` (playing, attacking, the
turn loop), :mod:`.engine` (the rules in prose, and the names others import); then
:mod:`.agents` (Trade and random agents), :mod:`.decks` (genome, variation, deck codes,
starting decks), :mod:`.duel` (evaluator, ``mana`` descriptor), :mod:`.cli` (commands),
:mod:`.study` (the paper's study ``hearthbreaker-game-vs-me``, and the ``vs-starting`` section
of ``game report``).
"""

from __future__ import annotations

from game import Option, hookimpl

from .agents import AGENTS
from .cards import CLASSES, pool, support_table
from .decks import Deck, Decks, Swap, from_code, starting_deck, to_code
from .duel import Duels, Mana, play_duel
from .engine import MAX_TURNS

__version__ = "0.1.0"
__all__ = ["CLASSES", "Deck", "Decks", "Duels", "Mana", "Swap", "from_code", "play_duel",
           "pool", "starting_deck", "support_table", "to_code"]

#: the paper's five match-ups (Red's class, Blue's class)
MATCHUPS = (("warrior", "warlock"), ("rogue", "paladin"), ("hunter", "druid"),
            ("shaman", "mage"), ("mage", "priest"))

#: settings for a first try (``game run --plugin hearthbreaker``): about a minute on 2 cores
CONFIG = {"n_gen": 2, "n_task": 5, "n_cell": 5, "budget": 200, "n_init": 20}
PRESETS = {
    # the paper's Hearthbreaker settings (Section "Case Study: Hearthbreaker")
    "paper": {"n_gen": 8, "n_task": 50, "n_cell": 20, "budget": 10000, "n_init": 100},
    # the one-sided ME baseline (refines the core's me: each side once, one task): each side
    # against the other class's starting deck, 1000 cells, n_gen x budget // 2 = 40,000
    # evaluations per side, the paper's GAME run's total (its n_gen and budget)
    "me": {"n_gen": 8, "n_task": 1, "n_cell": 1000, "budget": 10000, "n_init": 100,
           "init_tasks": "starting"},
    # a full run that shows coevolution in a few minutes on 2 cores
    "quick": {"n_gen": 4, "n_task": 8, "n_cell": 8, "budget": 800, "n_init": 40},
}


def red_score(fitness_red: float, fitness_blue: float) -> float:
    """Red's score in [0, 1]: its mean life difference in [-30, 30] mapped linearly."""
    return min(1.0, max(0.0, (fitness_red + 30.0) / 60.0))


@hookimpl
def register_search_spaces(register):
    """Decks of a class: 30 cards, at most 2 copies (1 of a legendary)."""
    register("hearthbreaker", Decks,
             options={"red_class": Option("warrior", choices=CLASSES, help="Red's class"),
                      "blue_class": Option("warlock", choices=CLASSES, help="Blue's class")},
             help="Hearthstone decks: a class and 30 launch Basic/Classic cards")


@hookimpl
def register_variations(register):
    """Replace k ~ Geometric(1/2) cards."""
    register("hearthbreaker", Swap,
             help="replace k ~ Geometric(1/2) cards of one parent by uniformly drawn valid cards")


@hookimpl
def register_evaluators(register):
    """Fifty duels between two decks."""
    register("hearthbreaker", Duels,
             options={"n_duels": Option(50, min=1, max=10_000, help="duels per matchup"),
                      "max_turns": Option(MAX_TURNS, min=2, max=1000),
                      "agent": Option("trade", choices=tuple(AGENTS))},
             help="n_duels duels, half with each deck first; fitness: mean life difference")


@hookimpl
def register_descriptors(register):
    """Mana cost mean and standard deviation of both decks."""
    register("mana", Mana, help="mana cost mean and std of Red's deck, then Blue's (hearthbreaker)")


@hookimpl
def register_commands(cli):
    """``game hearthbreaker cards | vs-starting | deck | decode``."""
    from .cli import hearthbreaker

    cli.add_command(hearthbreaker)


@hookimpl
def register_studies(register):
    """``hearthbreaker-game-vs-me``: GAME against ME on the paper's five pairs of classes."""
    register("hearthbreaker-game-vs-me", _study,
             help="the paper's Hearthbreaker case study: GAME (both sides) against ME (each "
                  "side against the other's starting deck) on five pairs of classes")


def _study():
    from .study import study

    return study()


@hookimpl
def register_report_sections(register):
    """``vs-starting``: a hearthbreaker run's last elites against the starting deck."""
    register("vs-starting", _vs_starting_section,
             help="the last generation's elites against the opponent class's starting deck, "
                  "on the mana plane (hearthbreaker runs)")


def _vs_starting_section(ctx):
    """The section (:func:`game_hearthbreaker.study.vs_starting_section`), loaded on use."""
    from .study import vs_starting_section

    return vs_starting_section(ctx)


@hookimpl
def register_domains(register):
    """The hearthbreaker domain."""
    register(
        "hearthbreaker",
        search_space="hearthbreaker",
        variation="hearthbreaker",
        evaluator="hearthbreaker",
        descriptors=["mana"],
        config=CONFIG,
        presets=PRESETS,
        help="Hearthstone deck building with a greedy Trade agent (the paper's third case study)",
        score=red_score,
    )
