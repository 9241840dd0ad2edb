"""The neural controller (``domain.controller = "neural"``): a shared MLP per side.

Every unit of a side runs the side's network (a :class:`game.neural.NeuralPolicies` genome:
the flat weights of one :class:`game.neural.MLP`) on its own local observation, inside the
same compiled JAX step as the behaviour trees (:func:`game_parabellum.battle.battle_function`
with a ``"neural"`` side): sensing, target choice, combat, movement and target positions are
the battle's own code, so both controllers play by exactly the same rules.

Observation (:data:`OBSERVATION`, :data:`N_OBS` = 38 numbers per unit, in [0, 1]; "ally" and
"enemy" are relative to the unit's side, so one network plays either side): the same facts
the conditions and atomics read, plus a few distances:

====  ===========================================================================
0-4   own type, one-hot (spearman, archer, cavalry, healer, grenadier)
5     own health / maximum
6     ready: not cooling down
7-12  an ally of each type / of any type is in sight (``in_sight ally <type>``)
13-18 an enemy of each type / of any type is in sight
19-24 an enemy of each type / of any type is in reach (``in_reach enemy <type>``)
25    a damaged ally is in reach (what ``heal`` needs)
26    I am within an enemy's reach (``in_reach enemy me_from_them 0 any``)
27-28 distance of the closest ally / enemy in sight, / sight (1 when none)
29-30 lowest health fraction of an ally / enemy in sight (1 when none)
31-32 allies / enemies in sight, / the units of a side
33-34 target position ``t0`` / ``t1`` of my side is set
35-36 distance to ``t0`` / ``t1``, / map size (0 when not set)
37    time: step / steps
====  ===========================================================================

Action head (:data:`ACTIONS`, :data:`N_ACT` = 22 outputs): logits over a fixed list of the
battle's own action atomics (tree leaves). Each step the unit performs the highest-logit
action that is **valid** by the battle's rules (as a tree performs its first valid action);
``stand``, always valid, is action 0, so a unit whose valid logits are all ``-inf`` or NaN
stands. Ties go to the lower index. The atomic performed is recorded as a tree's is, so the
atomic-usage measures and the entropy over atomics read neural runs too.
"""

from __future__ import annotations

from typing import Any

from game.neural import MLP, NeuralPolicies

from . import trees as T

#: the action head: one logit per atomic, in this order (the text of a tree leaf)
ACTIONS = (
    "stand",
    "attack closest any", "attack farthest any", "attack weakest any", "attack strongest any",
    "attack random any",
    "heal closest any", "heal weakest any", "heal random any",
    "move toward closest enemy any", "move toward farthest enemy any",
    "move toward weakest enemy any", "move away closest enemy any",
    "move toward closest ally any", "move away closest ally any",
    "set_target t0 closest enemy any", "set_target t0 weakest enemy any",
    "set_target t1 closest ally any",
    "go_to t0 0", "go_to t0 50", "go_to t1 0", "go_to t1 50",
)
N_ACT = len(ACTIONS)

#: what each observation entry is (see the module docstring)
OBSERVATION = (
    *(f"is {t}" for t in T.UNIT_TYPES), "health fraction", "ready",
    *(f"ally {t} in sight" for t in T.TYPES_ANY),
    *(f"enemy {t} in sight" for t in T.TYPES_ANY),
    *(f"enemy {t} in reach" for t in T.TYPES_ANY),
    "damaged ally in reach", "in an enemy's reach",
    "closest ally distance", "closest enemy distance",
    "weakest ally health", "weakest enemy health",
    "allies in sight", "enemies in sight",
    "t0 set", "t1 set", "t0 distance", "t1 distance", "time",
)
N_OBS = len(OBSERVATION)
#: the target positions the observation and the actions use
SLOTS = (0, 1)

#: ``domain.controller``
CONTROLLERS = ("bt", "neural")


def action_leaves() -> list[T.Tree]:
    """The action head's atomics as tree leaves."""
    return [("A", tuple(a.split())) for a in ACTIONS]


def mlp(hidden="32", activation: str = "tanh") -> MLP:
    """The network every unit runs: :data:`N_OBS` inputs, :data:`N_ACT` logits."""
    return MLP(N_OBS, N_ACT, hidden, activation)


class Networks(NeuralPolicies):
    """The neural controller's search space: :class:`game.neural.NeuralPolicies` of
    :func:`mlp`, both sides the same architecture.

    It also decodes and validates a behaviour tree (its text form), which the neural battle
    plays too: a study's joint round-robin decodes every pick with its first run's search
    space, so a neural first arm lets trees meet networks there. Its own genomes, samples
    and variations are always networks.
    """

    def from_json(self, data: Any) -> Any:
        """A network's weights (a list of floats), or a tree (its text)."""
        if isinstance(data, str):
            return T.parse(data)
        return super().from_json(data)

    def to_json(self, genome: Any) -> Any:
        """A list of floats, or a tree's text."""
        if isinstance(genome, tuple):
            return T.unparse(genome)
        return super().to_json(genome)

    def validate(self, genome: Any, side) -> str | None:
        """None for a network of the side's length (or a valid tree), else why not."""
        if isinstance(genome, tuple):
            return T.invalid_reason(genome)
        return super().validate(genome, side)

    def size(self, genome: Any) -> float:
        """Non-zero connection weights (a tree: its number of nodes)."""
        if isinstance(genome, tuple):
            return float(T.n_nodes(genome))
        return super().size(genome)


def check_controller(controller: str) -> None:
    """A one-line ValueError for an unknown ``domain.controller``."""
    if controller not in CONTROLLERS:
        raise ValueError(f"domain.controller must be one of {', '.join(CONTROLLERS)}, "
                         f"got {controller!r}")
