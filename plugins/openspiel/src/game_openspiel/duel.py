"""The OpenSpiel duel: two neural policies play one game, a whole batch in lockstep.

Seats: Red is OpenSpiel's player 0 (it moves first in connect four, tic-tac-toe and Kuhn
poker), Blue player 1. The asymmetry is the game's own: Red's archives hold first movers,
Blue's second movers, and a Red and a Blue policy are never compared on the same seat.

Per step, every duel of the batch whose next node is a chance node draws its outcome from
OpenSpiel's probabilities with the duel's own ``numpy.random.default_rng(seed)``; then all
duels where Red is to move are evaluated in **one** ``MLP.forward`` call (one policy per row),
then all duels where Blue is to move. A policy reads the observation tensor (or the
information-state tensor, ``domain.input``) of its own seat and outputs one logit per
distinct action; :func:`game.neural.choose` picks the best legal one (``sampling=greedy``) or
draws from the softmax over the legal ones (``sampling=sample``, a uniform from the duel's own
generator per move). A duel's outcome thus depends on its two genomes and its seed only,
never on its batch-mates.

``domain.rounds`` games per duel (default 1; poker needs many hands for a duel to say
which policy is better): a duel's games are played in lockstep with the others and share
the duel's generator; fitness is the mean over them, the features pool their moves, the
trajectory is the first game's history.

Fitness: each seat's (mean) return divided by the game's largest absolute utility, so fitness lies
in ``[-1, 1]`` (connect four, tic-tac-toe: win 1, draw 0, loss -1; Kuhn poker: chips won / 2;
Leduc poker: chips won / 13); zero-sum games give ``fitness_blue = -fitness_red``.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from game import Evaluator, Outcome
from game.neural import ENCODING, MLP, choose

from . import games

TRAJECTORY = "openspiel-history"
#: the action histogram has at most this many bins per side (actions are binned evenly)
MAX_BINS = 32
#: the fewest timesteps a duel declares (see ``Duel.n_steps``)
MIN_FRAMES = 5


def n_bins(game: Any) -> int:
    """Bins of each side's action histogram: the distinct actions, at most ``MAX_BINS``."""
    return min(int(game.num_distinct_actions()), MAX_BINS)


class Duel(Evaluator):
    """Plays batches of OpenSpiel games between Red's (player 0) and Blue's (player 1) MLPs.

    Features (for the core's ``features`` descriptor): ``length``, the number of moves the
    players made over the game's longest possible game (chance outcomes not counted), and
    ``actions``, the share of Red's moves on each action bin, then Blue's (each side's shares
    sum to 1; the game's distinct actions in order, binned evenly into at most 32 bins).
    The trajectory is the whole history (chance outcomes included) as int32: the renderer
    replays it with OpenSpiel.
    """

    phenotype: ClassVar[str] = ENCODING
    trajectory: ClassVar[str] = TRAJECTORY
    raises_invalid: ClassVar[bool] = True

    def __init__(self, game: str = "connect_four", input: str = "auto",
                 sampling: str = "greedy", hidden: str = "32", activation: str = "tanh",
                 rounds: int = 1):
        if sampling not in ("greedy", "sample"):
            raise ValueError(f"domain.sampling must be greedy or sample, got {sampling!r}")
        if int(rounds) < 1:
            raise ValueError(f"domain.rounds must be at least 1, got {rounds}")
        self.options = {"game": game, "input": input, "sampling": sampling, "hidden": hidden,
                        "activation": activation, "rounds": int(rounds)}
        self._setup()

    def _setup(self) -> None:
        o = self.options
        self.game = games.load(o["game"])
        self.input = games.input_kind(self.game, o["input"])
        self.sampling = o["sampling"]
        self.rounds = int(o.get("rounds", 1))
        self.n_actions = int(self.game.num_distinct_actions())
        self.mlp = MLP(games.input_size(self.game, self.input), self.n_actions, o["hidden"],
                       o["activation"])
        self.scale = games.utility_scale(self.game)
        self.bins = n_bins(self.game)
        self._bin_of = (np.arange(self.n_actions) * self.bins) // self.n_actions
        self.max_length = int(self.game.max_game_length())
        # frames are taken at steps 1..n_steps; at least MIN_FRAMES so that the pixels
        # descriptor's and a VEM's 5 frames fit short games (Kuhn poker: 3 moves at most);
        # a step past the game's end shows its final position
        self.n_steps = max(self.max_length, MIN_FRAMES)
        self.features = {"length": 1, "actions": 2 * self.bins}
        self.outcome_bytes = 4 * (self.n_steps + 8)
        self.pair_measures: tuple[str, ...] = (
            ("exploitability", "nash_conv")
            if games.short_name(o["game"]) in games.EXPLOITABLE else ())
        self._observer: Any = None

    # pickled (the process executor's workers) as its options: pyspiel observers do not pickle
    def __getstate__(self) -> dict[str, Any]:
        return {"options": dict(self.options)}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.options = state["options"]
        self._setup()

    def observe(self, state: Any, player: int) -> np.ndarray:
        """``player``'s view of ``state``: the flat float32 tensor its policy reads (a view
        of a buffer the next call overwrites)."""
        if self._observer is None:
            self._observer = games.observer(self.game, self.input)
        self._observer.set_from(state, player)
        return self._observer.tensor

    def evaluate(self, matchups):
        """One outcome per matchup, played in lockstep (see the module docstring)."""
        matchups = list(matchups)
        n_params = self.mlp.n_params
        outcomes: list[Outcome | None] = [None] * len(matchups)
        playing = []
        for i, m in enumerate(matchups):
            reason = _bad_genome(m.red, n_params) or _bad_genome(m.blue, n_params)
            if reason:
                outcomes[i] = Outcome.invalid(reason)
            else:
                playing.append(i)
        if playing:
            for i, outcome in zip(playing, self._play([matchups[i] for i in playing]),
                                  strict=True):
                outcomes[i] = outcome
        return outcomes

    def _play(self, matchups: list[Any]) -> list[Outcome]:
        # one game per (matchup, round), all in lockstep; game g belongs to matchup owner[g]
        owner = np.repeat(np.arange(len(matchups)), self.rounds)
        n = owner.size
        # each side's networks unflattened once for the batch (one stack per layer)
        layers = [self.mlp.unflatten(np.stack([np.asarray(getattr(m, side), dtype=np.float32)
                                               for m in matchups])[owner])
                  for side in ("red", "blue")]
        # each matchup's generator, made when its first draw is needed (greedy games without
        # chance never need one); a matchup's rounds share it
        duel_rngs: dict[int, np.random.Generator] = {}

        def rng_of(i: int) -> np.random.Generator:
            k = int(owner[i])
            if k not in duel_rngs:
                duel_rngs[k] = np.random.default_rng(matchups[k].seed)
            return duel_rngs[k]

        states = [self.game.new_initial_state() for _ in range(n)]
        counts = np.zeros((n, 2, self.bins), dtype=np.int64)
        sample = self.sampling == "sample"
        obs = np.empty((n, self.mlp.n_in), dtype=np.float32)
        mask = np.zeros((n, self.n_actions), dtype=bool)
        if self._observer is None:
            self._observer = games.observer(self.game, self.input)
        observer = self._observer
        tensor = observer.tensor
        moved_rows: list[int] = []  # every move: its game, player and action
        moved_players: list[int] = []
        moved_actions: list[int] = []
        live = list(range(n))
        while live:
            for i in live:
                state = states[i]
                while state.is_chance_node():
                    state.apply_action(_chance(state, rng_of(i)))
            live = [i for i in live if not states[i].is_terminal()]
            by_player: tuple[list[int], list[int]] = ([], [])
            for i in live:
                by_player[states[i].current_player()].append(i)
            for player, rows in enumerate(by_player):
                if not rows:
                    continue
                k = len(rows)
                # most games of the batch to move: every row of the stacks in one call (rows
                # of the others are stale and ignored), cheaper than copying the movers'
                # weights; a few: the movers' rows alone
                full = 4 * k >= n
                for j, i in enumerate(rows):
                    state = states[i]
                    at = i if full else j
                    observer.set_from(state, player)
                    obs[at] = tensor
                    mask[at] = state.legal_actions_mask(player)
                if full:
                    logits = self.mlp.forward(layers[player], obs)[rows]
                    legal = mask[rows]
                else:
                    logits = self.mlp.forward([(w[rows], b[rows]) for w, b in layers[player]],
                                              obs[:k])
                    legal = mask[:k]
                u = np.array([rng_of(i).random() for i in rows]) if sample else None
                actions = choose(logits, legal, u).tolist()
                for i, action in zip(rows, actions, strict=True):
                    states[i].apply_action(action)
                moved_rows += rows
                moved_players += [player] * k
                moved_actions += actions
        np.add.at(counts, (np.asarray(moved_rows, dtype=np.int64),
                           np.asarray(moved_players, dtype=np.int64),
                           self._bin_of[np.asarray(moved_actions, dtype=np.int64)]), 1)
        return self._outcomes(states, counts, len(matchups))

    def _outcomes(self, states: list[Any], counts: np.ndarray, m: int) -> list[Outcome]:
        """The ``m`` matchups' outcomes from their rounds (``states`` and ``counts`` hold
        ``rounds`` games per matchup, in order): mean returns, moves pooled, the first
        round's history as the trajectory. Computed for the whole batch at once."""
        r = self.rounds
        pooled = counts.reshape(m, r, 2, self.bins).sum(axis=1)  # (m, 2, bins)
        moves = pooled.sum(axis=2, keepdims=True)
        shares = (pooled / np.maximum(moves, 1)).astype(np.float32).reshape(m, 2 * self.bins)
        lengths = (moves.sum(axis=(1, 2)) / r / max(self.max_length, 1)).astype(np.float32)
        returns = (np.array([s.returns() for s in states], dtype=np.float64).reshape(m, r, 2)
                   .mean(axis=1) / self.scale).tolist()
        return [Outcome(returns[k][0], returns[k][1],
                        features={"length": lengths[k:k + 1], "actions": shares[k]},
                        trajectory=np.asarray(states[k * r].history(), dtype=np.int32))
                for k in range(m)]

    # -- OpenSpiel's own evaluation (``game analyze``) ------------------------------------

    def measure_pair(self, red_genome: Any, blue_genome: Any) -> dict[str, float]:
        """Exploitability and NashConv of the joint policy (Red's MLP as player 0, Blue's as
        player 1), for the games in :data:`games.EXPLOITABLE`; ``{}`` for the others."""
        if not self.pair_measures:
            return {}
        from .exploit import measures

        return measures(self, red_genome, blue_genome)


def _chance(state: Any, rng: np.random.Generator) -> int:
    """A chance outcome drawn from its probabilities: the first whose cumulative
    probability passes one uniform times their total (inverse CDF; plain Python, as the
    outcomes are few)."""
    outcomes = state.chance_outcomes()
    x = rng.random() * sum(p for _, p in outcomes)
    acc = 0.0
    for action, p in outcomes:
        acc += p
        if acc > x:
            return int(action)
    return int(outcomes[-1][0])


def _bad_genome(genome: Any, n_params: int) -> str:
    g = np.asarray(genome)
    if g.ndim != 1 or g.shape[0] != n_params:
        return f"expected a policy of {n_params} weights, got shape {g.shape}"
    if not np.isfinite(g).all():
        return "policy weights must be finite"
    return ""
