"""The Parabellum battle as a GAME evaluator: batching, fitness, features and the trajectory.

Fitness of a side (``domain.fitness``, both in [0, 1], not zero-sum: both sides can score):

- ``reference`` (default), the reference code's (REFERENCE.md 1; the paper writes "sum"):
  one minus the opponent's mean over its units of health / maximum health at the end, so
  every unit weighs the same, a 2-health archer as a 24-health spearman;
- ``health``, this plugin's before the reference was read: the opponent's depleted health as
  a fraction of its starting health (``(start - end) / start`` summed over its units), which
  weighs a spearman twelve times an archer.

Features every valid outcome carries (lengths for the defaults: 32 units per type, 4 probes):

========================  ======  ===============================================================
feature                   length  meaning
========================  ======  ===============================================================
``actions_red``           7       how many times Red's living units performed each action over
                                  the battle (unit-steps), in the order of
                                  :data:`~game_parabellum.battle.ACTION_KINDS`: stand, attack,
                                  heal, move_toward, move_away, go_to, set_target (the core's
                                  action entropy reads these)
``actions_blue``          7       the same for Blue
``atomic_counts_red``     101     Red's per-atomic activation record, as the reference keeps it
                                  (REFERENCE.md 3): how many unit-steps executed each action
                                  atomic of :mod:`~game_parabellum.atomics` (the tree's first
                                  valid action, or ``stand``; every unit, dead ones included, at
                                  every step), the side's nonzero counts in the order of their
                                  ids, padded with zeros (the core's behavioural complexity, the
                                  entropy over atomics, reads these)
``atomic_ids_red``        101     the ids of those counts (-1 for the padding): sparse, since the
                                  run store keeps features of at most 256 numbers and a tree of at
                                  most 100 leaves runs at most 101 of the 501 action atomics
``atomic_counts_blue``    101     the same for Blue
``atomic_ids_blue``       101     the same for Blue
``unit_actions``          2240    per unit (Red's first, by type, as ``unit_positions``), how many
                                  steps it performed each action while alive: ``(320, 7)``
                                  flattened (too large to be kept in the run store; descriptors
                                  and custom analyses read it from the outcome)
``remaining_health``      2       Red's and Blue's remaining health as a fraction of the start
``mean_health``           2       Red's and Blue's mean over its units of health / maximum health
                                  when the battle is decided (the ``end_step``: one side's last
                                  unit fell, or the end), as the reference's handcrafted
                                  descriptor measures it; a unit's share counts the same whatever
                                  its type (a 2-health archer as a 24-health spearman)
``end_step``              1       the step at which one side had no living unit left, or
                                  ``steps`` when both still had some
``unit_positions``        2560    every unit's position at the ``probes`` steps (25, 50, 75,
                                  100), ``(probes, 320 units, xy)`` flattened, Red's units first,
                                  divided by the map size (100 m) so in [0, 1]; a dead unit stays
                                  where it fell
========================  ======  ===============================================================

Batches: duels are played ``batch`` (16) at a time; a smaller batch is padded (with copies of
its first duel) to the next size of :data:`PAD_SIZES` (1, 4, 16, ..., up to ``batch``), so a
process compiles the battle at most once per size, whatever trees evolution makes. 16 is the
fastest on a 2-core CPU (68 battles/s against 56 at 64 and 48 at 256: the batch's distance
matrices stay in cache), and what a process-executor worker gets of the core's batch_size 64
(4 chunks); raise it on a GPU. A duel's
result does not depend on the other duels of its batch (each is its own vmapped lane, with
its own seed).

JAX threads: XLA's CPU client sizes its thread pool by the cores the process may use (its
CPU affinity), not by ``OMP_NUM_THREADS`` nor ``--xla_cpu_multi_thread_eigen=false`` (measured
with jax 0.10.2: CPU time stays twice the wall time with either). Two process-executor
workers with a two-thread pool each on 2 cores play as many battles per second as one
process (benchmarks/parabellum.py ``--processes 2``), so nothing is set here.
"""

from __future__ import annotations

from collections.abc import Sequence

import attrs
import numpy as np
from game import Evaluator, Matchup, Outcome, frame_timesteps

from . import atomics as A
from . import neural as NN
from . import trees as T
from .battle import (
    ACTION_KINDS,
    GEOMETRIES,
    MAP,
    MAX_UNITS_PER_TYPE,
    battle_function,
    compile_tree,
    stack_programs,
    start_positions,
    unit_table,
)
from .variation import ENCODING

#: the phenotype of a neural Battle (``domain.controller = "neural"``): game.neural's
NN_ENCODING = "neural-mlp"
_STAND = ("A", ("stand",))


def _kind(genome) -> str:
    """``"neural"`` for a network's weights, ``"bt"`` for a tree."""
    return "neural" if isinstance(genome, np.ndarray) else "bt"

TRAJECTORY = "parabellum-units"
PAD_SIZES = (1, 4, 16, 64, 256, 1024, 4096)
_CACHE = 4096
#: ``domain.fitness``: how a side's fitness is read from the opponent's health at the end
FITNESS = ("reference", "health")
#: the most action atomics a side can execute in a duel: its tree's at most 100 leaves, and stand
MAX_ATOMICS = T.MAX_LEAVES + 1


def sparse_counts(counts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(ids, counts)`` of the nonzero entries of dense per-atomic ``counts``, each padded to
    :data:`MAX_ATOMICS` (ids -1, counts 0), float32."""
    ids = np.flatnonzero(counts)[:MAX_ATOMICS]
    out_ids = np.full(MAX_ATOMICS, -1, np.float32)
    out_counts = np.zeros(MAX_ATOMICS, np.float32)
    out_ids[:ids.size], out_counts[:ids.size] = ids, counts[ids]
    return out_ids, out_counts


def dense_counts(ids, counts) -> np.ndarray:
    """The dense ``(501,)`` per-atomic counts of a sparse ``(ids, counts)`` pair."""
    ids, counts = np.asarray(ids), np.asarray(counts, np.float64)
    out = np.zeros(A.N_ACTIONS)
    keep = ids >= 0
    np.add.at(out, ids[keep].astype(int), counts[keep])
    return out


@attrs.frozen(eq=False)
class BattleRecord:
    """What the renderer needs to draw a battle.

    Attributes:
        positions: ``(steps + 1, N, 2)`` float16, every unit's position in metres at steps
            0..steps (Red's units first, by type).
        health: ``(steps + 1, N)`` uint8, every unit's health (0: dead).
        types: ``(N,)`` int8, each unit's type (index into ``UNIT_TYPES``).
        sides: ``(N,)`` int8, 0 for Red, 1 for Blue.
    """

    positions: np.ndarray
    health: np.ndarray
    types: np.ndarray
    sides: np.ndarray


class Battle(Evaluator):
    """Plays Parabellum battles in JAX (see :mod:`game_parabellum.battle` for the rules)."""

    phenotype = ENCODING
    trajectory = TRAJECTORY

    def __init__(self, steps: int = 100, units: int = 32, probes: int = 4, batch: int = 16,
                 fitness: str = "reference", geometry: str = "reference",
                 controller: str = "bt", hidden: str = "32", activation: str = "tanh"):
        NN.check_controller(controller)
        self.controller = controller
        if controller == "neural":
            self.phenotype = NN_ENCODING
        self.hidden, self.activation = hidden, activation
        self._mlp = None
        if controller == "neural":
            self.mlp  # noqa: B018 - a bad hidden / activation is refused here, in one line
        if geometry not in GEOMETRIES:
            raise ValueError(f"domain.geometry must be one of {', '.join(GEOMETRIES)}, "
                             f"got {geometry!r}")
        self.geometry = geometry
        if fitness not in FITNESS:
            raise ValueError(f"domain.fitness must be one of {', '.join(FITNESS)}, "
                             f"got {fitness!r}")
        self.fitness = fitness
        for name, value, least in (("steps", steps, 1), ("units", units, 1),
                                   ("probes", probes, 1), ("batch", batch, 1)):
            if value < least:
                raise ValueError(f"domain.{name} must be at least {least}, got {value}")
        if units > MAX_UNITS_PER_TYPE:
            raise ValueError(f"domain.units must be at most {MAX_UNITS_PER_TYPE}, got {units}")
        self.n_steps = steps
        self.units = units
        self.batch = batch
        self.probe_steps = tuple(frame_timesteps(steps, probes))
        self.n_units = 10 * units
        # the record: float16 positions and uint8 health of every unit at every step
        self.outcome_bytes = (steps + 1) * self.n_units * 5
        self.features = {"actions_red": len(ACTION_KINDS), "actions_blue": len(ACTION_KINDS),
                         "atomic_counts_red": MAX_ATOMICS, "atomic_ids_red": MAX_ATOMICS,
                         "atomic_counts_blue": MAX_ATOMICS, "atomic_ids_blue": MAX_ATOMICS,
                         "unit_actions": self.n_units * len(ACTION_KINDS),
                         "remaining_health": 2, "mean_health": 2, "end_step": 1,
                         "unit_positions": len(self.probe_steps) * self.n_units * 2}
        self.pad_sizes = tuple(s for s in PAD_SIZES if s < batch) + (batch,)
        table = unit_table(units)
        self._max_health = table["health"]
        self._sides = table["side"].astype(np.int8)
        self._types = table["type"].astype(np.int8)
        self._programs: dict[T.Tree, dict] = {}
        self._starts: dict[int, np.ndarray] = {}

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_programs"], state["_starts"] = {}, {}  # caches: workers build their own
        state["_mlp"] = None
        return state

    @property
    def mlp(self):
        """The network a neural side runs (:func:`game_parabellum.neural.mlp` of
        ``domain.hidden`` and ``domain.activation``)."""
        if self._mlp is None:
            try:
                self._mlp = NN.mlp(self.hidden, self.activation)
            except ValueError as exc:
                raise ValueError(f"domain.hidden / domain.activation: {exc}") from None
        return self._mlp

    def _check_weights(self, genome):
        """(weights, None) or (None, reason) for a neural side's flat weights."""
        try:
            w = np.asarray(genome)
        except (ValueError, TypeError) as exc:
            return None, f"not a weight vector: {' '.join(str(exc).split())[:80]}"
        n = self.mlp.n_params
        if w.ndim != 1 or w.shape[0] != n:
            return None, f"expected {n} weights for {self.mlp.describe()}, got shape {w.shape}"
        if not np.issubdtype(w.dtype, np.number) or not np.isfinite(w).all():
            return None, "weights must be finite numbers"
        return w.astype(np.float32), None

    def _program(self, tree) -> dict:
        prog = self._programs.get(tree)
        if prog is None:
            prog = compile_tree(tree)
            if len(self._programs) >= _CACHE:
                self._programs.clear()
            self._programs[tree] = prog
        return prog

    def _start(self, seed: int) -> np.ndarray:
        if seed not in self._starts:
            self._starts[seed] = start_positions(seed, self.units, self.geometry)
        return self._starts[seed]

    def _check(self, genome):
        """(tree, None) or (None, reason) for a red or blue phenotype (a tree or its text),
        or (weights, None) for a neural side's flat weights (a numpy array; a list of numbers
        too when ``controller = "neural"``)."""
        if isinstance(genome, np.ndarray) or (self.controller == "neural"
                                              and isinstance(genome, list)):
            return self._check_weights(genome)
        if isinstance(genome, str):
            try:
                genome = T.parse(genome)
            except T.TreeError as exc:
                return None, str(exc)
        else:
            try:
                if genome in self._programs:  # compiled before: valid
                    return genome, None
            except TypeError:  # unhashable: not a tree
                return None, f"not a tree: {type(genome).__name__}"
            except RecursionError:
                return None, f"the tree is nested more than {T.MAX_DEPTH} levels deep"
            reason = T.invalid_reason(genome)
            if reason:
                return None, reason
        try:
            self._program(genome)  # compiled here, so that a tree that cannot be fails alone
        except (T.TreeError, RecursionError, ValueError, TypeError, IndexError) as exc:
            return None, str(exc) or type(exc).__name__
        return genome, None

    def evaluate(self, matchups: Sequence[Matchup]) -> list[Outcome]:
        """One outcome per matchup, in order; invalid (never raised) for a bad tree: only that
        duel's outcome, the rest of the batch is played."""
        outcomes: list[Outcome | None] = [None] * len(matchups)
        todo = []
        for i, m in enumerate(matchups):
            (red, why_r), (blue, why_b) = self._check(m.red), self._check(m.blue)
            if why_r or why_b:
                bad = m.red if why_r else m.blue
                what = "network" if isinstance(bad, np.ndarray) or (
                    self.controller == "neural" and isinstance(bad, list)) else "tree"
                outcomes[i] = Outcome.invalid(f"bad {'red' if why_r else 'blue'} {what}: "
                                              f"{why_r or why_b}")
            else:
                todo.append((i, red, blue, int(m.seed)))
        # duels of the same pair of controllers share a compiled battle (a study's joint
        # round-robin pits trees against networks); a run of one controller has one group
        groups: dict[tuple[str, str], list] = {}
        for item in todo:
            groups.setdefault((_kind(item[1]), _kind(item[2])), []).append(item)
        for group in groups.values():
            for start in range(0, len(group), self.batch):
                chunk = group[start:start + self.batch]
                for (i, *_), outcome in zip(chunk, self._play(chunk), strict=True):
                    outcomes[i] = outcome
        return outcomes  # type: ignore[return-value]

    def play_raw(self, pairs, seeds, positions=None):
        """Run the compiled battle on ``pairs`` of trees: ``(positions (B, steps, N, 2),
        health (B, steps, N), actions (B, N, 7) per unit, start (B, N, 2), atomics (B, 2, 501)
        per side)`` as numpy arrays.

        ``positions`` (``(B, N, 2)``) replaces the seeded start (tests place units by hand).
        The batch is padded to a size of ``pad_sizes``; at most ``batch`` pairs.
        """
        b = len(pairs)
        size = next(s for s in self.pad_sizes if s >= b)
        kinds = {(_kind(r), _kind(bl)) for r, bl in pairs}
        if len(kinds) != 1:
            raise ValueError("play_raw plays one pair of controllers at a time, got "
                             f"{sorted(kinds)}")
        controllers = kinds.pop()
        start = (np.stack([self._start(s) for s in seeds]) if positions is None
                 else np.asarray(positions, np.float32))
        pad = size - b
        start_p = np.concatenate([start, np.repeat(start[:1], pad, axis=0)])
        seeds_p = np.array([*seeds, *[seeds[0]] * pad], dtype=np.uint32)
        if controllers == ("bt", "bt"):
            progs = [(self._program(r), self._program(bl)) for r, bl in pairs]
            progs += [progs[0]] * pad
            fn = battle_function(self.units, self.n_steps, "", self.geometry)
            ps, hs, acts, atoms = fn(start_p, seeds_p, stack_programs(progs))
        else:
            stand = self._program(_STAND)
            n = self.mlp.n_params
            progs = [tuple(self._program(g) if k == "bt" else stand
                           for g, k in zip(pair, controllers, strict=True)) for pair in pairs]
            weights = np.stack([np.stack([np.asarray(g, np.float32) if k == "neural"
                                          else np.zeros(n, np.float32)
                                          for g, k in zip(pair, controllers, strict=True)])
                                for pair in pairs])
            progs += [progs[0]] * pad
            weights = np.concatenate([weights, np.repeat(weights[:1], pad, axis=0)])
            fn = battle_function(self.units, self.n_steps, "", self.geometry, controllers,
                                 self.mlp.hidden, self.mlp.activation)
            ps, hs, acts, atoms = fn(start_p, seeds_p, stack_programs(progs), weights)
        return (np.asarray(ps)[:b], np.asarray(hs)[:b], np.asarray(acts)[:b], start,
                np.asarray(atoms)[:b])

    def _play(self, chunk) -> list[Outcome]:
        pairs = [(r, b) for _, r, b, _ in chunk]
        seeds = [s for *_, s in chunk]
        ps, hs, acts, start, atoms = self.play_raw(pairs, seeds)
        return [self._outcome(ps[k], hs[k], acts[k], start[k], atoms[k])
                for k in range(len(chunk))]

    def fitnesses(self, health) -> tuple[float, float]:
        """``(fitness_red, fitness_blue)`` from every unit's ``health (N,)`` at the end, by
        ``domain.fitness`` (see the module docstring)."""
        half = self.n_units // 2
        max_h = self._max_health
        h = np.asarray(health, np.float64)
        if self.fitness == "reference":
            share = h / max_h
            return 1.0 - float(share[half:].mean()), 1.0 - float(share[:half].mean())
        start_red, start_blue = float(max_h[:half].sum()), float(max_h[half:].sum())
        return ((start_blue - float(h[half:].sum())) / start_blue,
                (start_red - float(h[:half].sum())) / start_red)

    def _outcome(self, ps, hs, acts, start, atoms=None) -> Outcome:
        half = self.n_units // 2
        max_h = self._max_health
        start_red, start_blue = float(max_h[:half].sum()), float(max_h[half:].sum())
        end_red, end_blue = float(hs[-1, :half].sum()), float(hs[-1, half:].sum())
        alive = hs > 0
        wiped = ~alive[:, :half].any(1) | ~alive[:, half:].any(1)
        end_step = int(np.argmax(wiped)) + 1 if wiped.any() else self.n_steps
        decided = hs[end_step - 1] / max_h  # each unit's share of its health at that step
        probes = np.array(self.probe_steps) - 1
        positions = np.concatenate([start[None], ps]).astype(np.float16)
        health = np.concatenate([max_h[None], hs]).round().astype(np.uint8)
        if atoms is None:
            atoms = np.zeros((2, A.N_ACTIONS), np.float32)
        (ids_red, counts_red), (ids_blue, counts_blue) = (sparse_counts(atoms[0]),
                                                          sparse_counts(atoms[1]))
        return Outcome(
            *self.fitnesses(hs[-1]),
            features={
                "actions_red": acts[:half].sum(0).astype(np.float32),
                "actions_blue": acts[half:].sum(0).astype(np.float32),
                "atomic_counts_red": counts_red, "atomic_ids_red": ids_red,
                "atomic_counts_blue": counts_blue, "atomic_ids_blue": ids_blue,
                "unit_actions": acts.astype(np.float32).ravel(),
                "remaining_health": np.array([end_red / start_red, end_blue / start_blue],
                                             np.float32),
                "mean_health": np.array([decided[:half].mean(), decided[half:].mean()],
                                        np.float32),
                "end_step": np.array([end_step], np.float32),
                "unit_positions": (ps[probes] / MAP).astype(np.float32).ravel(),
            },
            trajectory=BattleRecord(positions, health, self._types, self._sides),
        )
