"""The Parabellum battle simulator, in JAX: one compiled step that interprets any behaviour tree.

The battle (paper, section "Case Study: Parabellum"; the issue's unit table). What follows is
the ``near`` geometry; ``domain.geometry = "reference"`` (the default of the evaluator) plays
the reference code's starting sectors, radii and pushes, movement noise, border rule and
cooldowns instead (:func:`start_positions`, :func:`battle_function`):

- Two sides, Red (units ``0 .. 5n-1``) and Blue (``5n .. 10n-1``), each ``n`` (32) units of
  each of five types, ordered by type within a side. The map is 100 x 100 m, open, without
  collisions between units; positions are clipped to it.
- Start: Blue's units are spread uniformly at random over ``x in [10, 90], y in [10, 42]``
  (the bottom part of the map), Red's are Blue's mirrored through ``y = 50`` unit for unit,
  so the two areas are 16 m apart: no unit sees an enemy at first (sight is 15 m), and a
  front-line unit that steps forward does. (Farther apart, a side could only find the other
  by wandering, as target positions are set on units in sight, and almost every random tree
  would score 0.) The draw uses the duel's seed
  (numpy); one fixed seed for every encounter (the run's duel seed) makes a duel a
  deterministic function of the two trees.
- Unit types (:data:`UNITS`): health, attack (healing for the healer), range m, sight m,
  speed m/step, cooldown steps. A unit that attacks (or heals) cannot attack or heal again
  for ``cooldown`` steps (cooldown 1: every step; the grenadier every third step).
- Each step every living unit ticks its side's tree from the root (leftmost depth-first); the
  first *valid* action reached is performed and ends the tick; a condition gives success or
  failure; an invalid action is a failure; when no action is valid the unit stands. All units
  decide on the same state, then every effect is applied at once: damage and healing (health
  clipped to ``[0, max]``; a unit at 0 is dead: it no longer acts, is seen or targeted, and
  stays where it fell), then moves, then target positions.

What each unit observes: only units within its sight (15 m), never itself; "in reach" is
within its own attack range. Validity and effects of the actions:

- ``stand``: always valid.
- ``attack <crit> <type>``: valid when the unit can attack (attack > 0: not a healer), is not
  cooling down, and an enemy of ``<type>`` is in reach; hits the ``<crit>`` one for its attack.
  Grenadiers hit an area instead: 1 damage to **every living unit within 5 m of the target's
  position, allies and the grenadier itself included** (friendly fire: the paper's "area
  damage to all units", and what makes its finding "attack the farthest" pay).
- ``heal <crit> <type>``: valid for a healer not cooling down with a damaged ally (not itself)
  of ``<type>`` in reach; adds 2 health, never above the ally's maximum.
- ``move toward|away <crit> <who> <type>``: valid when a ``<who>`` of ``<type>`` is in sight;
  a step of the unit's speed away from, or toward (never past) the ``<crit>`` one.
- ``go_to <name> <m>``: valid when the side's target position ``<name>`` is set and the unit
  is farther than ``m`` % of its sight from it; steps toward it, stopping at that distance.
- ``set_target <name> <crit> <who> <type>``: valid when a ``<who>`` of ``<type>`` is in sight;
  the side's target position ``<name>`` becomes that unit's position. When several units of a
  side set the same name in one step, the lowest-numbered unit's choice is kept.
- Criteria: closest / farthest by distance; weakest / strongest by current health, ties to the
  closer unit (distances to 1/2 m^2 there); random: fresh 23-bit draws ``u`` per unit and step
  from the duel's key, candidate ``j`` ranked by ``u_i XOR u'_j`` for chooser ``i``, so
  different units pick differently. Remaining ties go to the lowest-numbered unit.
- Conditions: ``in_sight`` as above; ``in_reach <who> <source> <s> <type>``: ``them_from_me``,
  one of them is within my range + ``s`` steps of my speed (``s`` = 0: in reach);
  ``me_from_them``, I am within one's range + ``s`` steps of its speed (the reference's);
  ``is_dying self|ally|enemy p``: my health, or the lowest health fraction of an ally /
  enemy in sight, is below ``p`` % of maximum;
  ``is_type``; ``is_set_target <name>``.

Speed: per step, the pairwise squared distances of all ``10n`` units are computed once and
reused for sensing, target choice and combat; there is no neighbour search (the grenades'
5 m blasts measure from their at most ``2n`` targets, a small block). Sensing reduces the
distances to per-unit facts ("an enemy archer is in reach": :data:`N_COLUMNS` = 160 columns);
the tree walk then needs only those facts: a tree is compiled to jump tables (for each leaf,
the leaf ticked next on success and on failure, always a later leaf),
so the walk is one pass over the leaves in preorder. Only the action finally chosen needs a
target: one masked maximum per unit over all units, whatever the tree holds. Trees are padded
to :data:`~game_parabellum.trees.MAX_LEAVES` leaves, so one compiled function plays any pair
of trees; it is vmapped over a batch of duels and compiled once per batch size.
"""

from __future__ import annotations

import functools
import warnings
from collections.abc import Sequence

import numpy as np

from . import atomics as A
from . import trees as T

MAP = 100.0
BLAST = 5.0
#: ``domain.geometry``: ``near``, this plugin's (16 m between the sides, no collisions, no
#: noise), or ``reference``, the reference code's (REFERENCE.md 1): see :func:`start_positions`
#: and :func:`battle_function`
GEOMETRIES = ("near", "reference")
#: unit radii in metres (the reference's; ``geometry = "reference"`` only)
RADIUS = {"spearman": 0.6, "archer": 0.3, "cavalry": 0.45, "healer": 0.3, "grenadier": 0.45}
PUSH = 0.01  # the reference's push factor
PUSH_SCALE = 65536.0  # the push pass sums in fixed point: 2^-16 m
NOISE = 0.02  # standard deviation of the reference's movement noise, m
BORDER_SAMPLES = 30  # points at which the reference samples a move's path against the border
#: type: (health, attack or heal, range m, sight m, speed m/step, cooldown steps)
UNITS = {
    "spearman": (24, 1, 1, 15, 1, 1),
    "archer": (2, 3, 15, 15, 2, 1),
    "cavalry": (12, 1, 1, 15, 6, 1),
    "healer": (2, 2, 1, 15, 1, 1),
    "grenadier": (2, 1, 10, 15, 1, 3),
}
HEALER, GRENADIER = T.UNIT_TYPES.index("healer"), T.UNIT_TYPES.index("grenadier")
ANY = len(T.UNIT_TYPES)

#: action codes; the order of the ``actions_red`` / ``actions_blue`` counts
ACTION_KINDS = ("stand", "attack", "heal", "move_toward", "move_away", "go_to", "set_target")
STAND, ATTACK, HEAL, TOWARD, AWAY, GO_TO, SET_TARGET = range(len(ACTION_KINDS))
CRIT = {c: i for i, c in enumerate(T.CRITERIA)}

# columns of the per-unit fact table the tree walk reads
C_TRUE = 0
C_SIGHT = 1  # + who * 6 + type
C_REACH = C_SIGHT + 12  # + ((who * 2 + source) * 4 + steps) * 6 + type
C_DYING = C_REACH + 96  # + who3 * 3 + threshold
C_TYPE = C_DYING + 9
C_SET = C_TYPE + 5  # + name
C_ATTACK = C_SET + len(T.TARGETS)  # + type
C_HEAL = C_ATTACK + 6
C_GOTO = C_HEAL + 6  # + name * 4 + margin
N_COLUMNS = C_GOTO + len(T.TARGETS) * len(T.MARGINS)
PROGRAM_FIELDS = ("col", "is_action", "on_true", "on_false", "kind", "crit", "who", "type",
                  "name", "margin", "atomic")

# target keys: a positive float32 criterion value, its lowest IDX_BITS mantissa bits replaced
D2_CAP = 512.0  # > any squared distance in sight (225 m^2): "closest" values stay positive
HEALTH_UNIT = 1024.0  # health outranks distance: weakest / strongest, ties to the closer
H_MAX = 32.0  # health < 32
ONE_BITS = 0x3F800000  # the bits of 1.0f
MANTISSA = (1 << 23) - 1
IDX_BITS = 9
IDX_MAX = (1 << IDX_BITS) - 1  # at most 512 units (51 per type per side)
MAX_UNITS_PER_TYPE = (IDX_MAX + 1) // 10

#: how many times the battle function was traced (compiled): tests check that evolution
#: never recompiles
TRACES = {"count": 0}


def unit_table(n: int) -> dict[str, np.ndarray]:
    """Per-unit constants ``(10 n,)`` for ``n`` units of each type per side, Red first."""
    stats = np.array([UNITS[t] for t in T.UNIT_TYPES], dtype=np.float32)  # (5, 6)
    typ = np.tile(np.repeat(np.arange(5), n), 2)
    side = np.repeat(np.arange(2), 5 * n)
    s = stats[typ]
    return {"side": side, "type": typ, "health": s[:, 0], "attack": s[:, 1],
            "range": s[:, 2], "sight": s[:, 3], "speed": s[:, 4], "cooldown": s[:, 5]}


def start_positions(seed: int, n: int, geometry: str = "near") -> np.ndarray:
    """``(10 n, 2)`` float32 start positions for seed ``seed``.

    ``near`` (see the module docstring): Blue uniform over x 10-90, y 10-42 m, Red mirrored
    through y = 50, 16 m apart. ``reference``, the reference code's starting sectors: each of
    Blue's units in a uniform 1 m cell of x 33-66, y 10-30 (inclusive) plus U(.25, .75) per
    axis, Red's likewise in the mirrored sector, y 70-90, drawn apart: the sides start about
    39.5 m apart, far out of sight (15 m).
    """
    rng = np.random.default_rng(np.random.SeedSequence([int(seed) & 0xFFFFFFFF, 7]))
    if geometry == "reference":
        def sector(y0):
            cells = np.stack([rng.integers(33, 67, 5 * n), rng.integers(y0, y0 + 21, 5 * n)], 1)
            return cells + rng.uniform(0.25, 0.75, (5 * n, 2))

        blue = sector(10)
        return np.concatenate([sector(70), blue]).astype(np.float32)
    blue = np.stack([rng.uniform(10, 90, 5 * n), rng.uniform(10, 42, 5 * n)], axis=1)
    red = blue * [1, -1] + [0, MAP]
    return np.concatenate([red, blue]).astype(np.float32)


def border_stop(pos, step, xp=np):
    """Where moves ``step (N, 2)`` from ``pos (N, 2)`` end by the reference's border rule: the
    path is sampled at 30 evenly spaced points (the last the full move); the unit stops at the
    sample before the first one on or beyond the border (0 or 100 m), or at its start."""
    samples = xp.arange(1, BORDER_SAMPLES + 1, dtype=xp.float32) / BORDER_SAMPLES
    path = pos[:, None, :] + samples[None, :, None] * step[:, None, :]
    out = ((path <= 0.0) | (path >= MAP)).any(-1)  # (N, 30)
    first = xp.argmax(out, axis=1)
    frac = xp.where(out.any(1), first.astype(xp.float32) / BORDER_SAMPLES, 1.0)
    return pos + frac[:, None] * step


def push_apart(pos, radius, xp=np):
    """The reference's one push pass: ``pos_i + 0.01 sum_j (pos_i - pos_j) max(0, (r_i + r_j)
    / d_ij - 1)`` (``radius (N,)``: 0 for a dead unit)."""
    px = pos[:, None, 0] - pos[None, :, 0]
    py = pos[:, None, 1] - pos[None, :, 1]
    d2 = px * px + py * py
    reach = radius[:, None] + radius[None, :]
    close = (d2 > 0) & (d2 < reach * reach)  # overlapping: the only pairs that push
    over = xp.where(close, reach / xp.sqrt(xp.where(close, d2, 1.0)) - 1.0, 0.0)
    # summed in fixed point (2^-16 m): an integer sum is exact in any order, so the result
    # does not depend on how XLA vectorises the reduction for a batch size (float sums did,
    # by an ulp; a duel must not depend on its batch)
    def total(x):
        return (xp.round(x * PUSH_SCALE).astype(xp.int32).sum(1).astype(xp.float32)
                / PUSH_SCALE)

    return pos + PUSH * xp.stack([total(px * over), total(py * over)], 1)


# -- trees as jump tables ----------------------------------------------------------------------

def _leaf_code(leaf: T.Tree) -> dict[str, float]:
    kind, (name, *q) = leaf
    ty = {t: i for i, t in enumerate(T.TYPES_ANY)}
    who = {"ally": 0, "enemy": 1}
    tg = {t: i for i, t in enumerate(T.TARGETS)}
    if kind == "C":
        if name == "in_sight":
            col = C_SIGHT + who[q[0]] * 6 + ty[q[1]]
        elif name == "in_reach":
            col = C_REACH + ((who[q[0]] * 2 + T.SOURCES.index(q[1])) * 4
                             + T.STEPS.index(q[2])) * 6 + ty[q[3]]
        elif name == "is_dying":
            col = C_DYING + ("self", "ally", "enemy").index(q[0]) * 3 + T.THRESHOLDS.index(q[1])
        elif name == "is_type":
            col = C_TYPE + ty[q[0]]
        else:  # is_set_target
            col = C_SET + tg[q[0]]
        return {"col": col, "is_action": 0, "atomic": A.atomic_id(leaf)}
    code = {"is_action": 1, "crit": 0, "who": 0, "type": ANY, "name": 0, "margin": 0.0,
            "atomic": A.atomic_id(leaf)}
    if name == "stand":
        code.update(col=C_TRUE, kind=STAND)
    elif name == "attack":
        code.update(col=C_ATTACK + ty[q[1]], kind=ATTACK, crit=CRIT[q[0]], who=1, type=ty[q[1]])
    elif name == "heal":
        code.update(col=C_HEAL + ty[q[1]], kind=HEAL, crit=CRIT[q[0]], who=0, type=ty[q[1]])
    elif name == "move":
        code.update(col=C_SIGHT + who[q[2]] * 6 + ty[q[3]],
                    kind=TOWARD if q[0] == "toward" else AWAY, crit=CRIT[q[1]], who=who[q[2]],
                    type=ty[q[3]])
    elif name == "go_to":
        code.update(col=C_GOTO + tg[q[0]] * 4 + T.MARGINS.index(q[1]), kind=GO_TO,
                    name=tg[q[0]], margin=int(q[1]) / 100)
    else:  # set_target
        code.update(col=C_SIGHT + who[q[2]] * 6 + ty[q[3]], kind=SET_TARGET, name=tg[q[0]],
                    crit=CRIT[q[1]], who=who[q[2]], type=ty[q[3]])
    return code


def compile_tree(tree: T.Tree) -> dict[str, np.ndarray]:
    """The jump tables of ``tree``: arrays ``(MAX_LEAVES,)`` per :data:`PROGRAM_FIELDS` and
    ``n_leaves``.

    ``on_true[l]`` / ``on_false[l]`` is the leaf ticked after leaf ``l`` succeeds / fails,
    ``MAX_LEAVES`` for "the tick is over" (the unit stands). In a Sequence a success moves to
    the next sibling's first leaf and a failure ends the Sequence as failed; in a Fallback the
    other way round; the root's end ends the tick. Successors are always later leaves.
    """
    L = T.MAX_LEAVES
    leaves = T.leaves(tree)
    if len(leaves) > L:
        raise T.TreeError(f"the tree has {len(leaves)} leaves; at most {L} are allowed")
    out = {f: np.zeros(L, np.float32 if f == "margin" else np.int32) for f in PROGRAM_FIELDS}
    out["on_true"][:] = L
    out["on_false"][:] = L
    for i, leaf in enumerate(leaves):
        for k, v in _leaf_code(leaf).items():
            out[k][i] = v
    counts: dict[int, int] = {}

    def count(node) -> int:
        key = id(node)
        if key not in counts:
            counts[key] = 1 if node[0] in "AC" else sum(count(c) for c in node[1])
        return counts[key]

    def assign(node, start: int, on_t: int, on_f: int) -> int:
        if node[0] in "AC":
            out["on_true"][start], out["on_false"][start] = on_t, on_f
            return start + 1
        kids = node[1]
        idx = start
        for j, child in enumerate(kids):
            last = j == len(kids) - 1
            nxt = idx + count(child)
            if node[0] == "S":
                idx = assign(child, idx, on_t if last else nxt, on_f)
            else:
                idx = assign(child, idx, on_t, on_f if last else nxt)
        return idx

    assign(tree, 0, L, L)
    out["n_leaves"] = np.int32(len(leaves))
    return out


def stack_programs(pairs: Sequence[tuple[dict, dict]]) -> dict[str, np.ndarray]:
    """Batch ``(red, blue)`` compiled trees into arrays ``(B, 2, MAX_LEAVES)`` (``(B, 2)``
    for ``n_leaves``)."""
    return {f: np.stack([np.stack([r[f], b[f]]) for r, b in pairs])
            for f in (*PROGRAM_FIELDS, "n_leaves")}


# -- the compiled battle -----------------------------------------------------------------------

def action_program() -> dict[str, np.ndarray]:
    """The neural controller's action head (:data:`game_parabellum.neural.ACTIONS`) compiled
    as tree leaves: per :data:`PROGRAM_FIELDS`, ``(N_ACT,)`` arrays (the validity column,
    kind, criterion, ... and atomic id of each action)."""
    from . import neural as NN

    prog = compile_tree(("F", tuple(NN.action_leaves())))
    return {f: prog[f][:NN.N_ACT] for f in PROGRAM_FIELDS}


@functools.cache
def battle_function(n: int, steps: int, stop_after: str = "", geometry: str = "near",
                    controllers: tuple[str, str] = ("bt", "bt"), hidden: tuple[int, ...] = (32,),
                    activation: str = "tanh"):
    """The jitted, batched battle for ``n`` units per type per side and ``steps`` steps.

    The returned function takes ``positions (B, 10n, 2)`` float32, ``seeds (B,)`` uint32 and
    the programs of :func:`stack_programs`, and returns ``(positions (B, steps, 10n, 2),
    health (B, steps, 10n), actions (B, 10n, 7), atomics (B, 2, 501))``: every unit's
    position and health after each step, how many steps each unit performed each action while
    alive, and per side how many unit-steps executed each action atomic of
    :mod:`.atomics` (its id; ``stand`` when no action was valid; dead units included, as the
    reference records them).
    ``stop_after`` ("sensing", "tree", "targets") makes a variant that skips the later phases
    of each step, for the benchmark's breakdown. Cached: one function (and one compilation per batch
    size) per process.

    ``geometry = "reference"`` plays the reference code's step (REFERENCE.md 1) where ours
    differs: a unit that attacked or healed waits ``cooldown`` whole steps (every second step,
    the grenadier every fourth); every unit's move gets N(0, 0.02^2) noise per axis; a move
    stops before the first of 30 points along its path that is on or beyond the border; then
    positions are clipped to the map, units are pushed apart once (``dp_i = 0.01 sum_j (p_i -
    p_j) max(0, (r_i + r_j) / d_ij - 1)``, radii :data:`RADIUS`, a dead unit's 0) and clipped
    again. (Moving away stays a step of the unit's speed, as in ours.)

    ``controllers`` (Red's, Blue's): ``"bt"`` plays the side's tree; ``"neural"`` its network
    (:mod:`game_parabellum.neural`: an MLP of ``hidden`` widths and ``activation`` over each
    unit's observation; the highest-logit valid action of the action head), then every later
    phase is the same code. With a neural side the function takes a fourth argument,
    ``weights (B, 2, P)`` float32 (Red's and Blue's flat weights; a tree side's row is
    ignored), and a tree side's ``programs`` are ignored by a neural side. Both ``"bt"`` (the
    default) traces exactly the tree battle.
    """
    import jax
    import jax.numpy as jnp

    # JAX warns at every fork; the one fork a GAME process makes after a battle is
    # subprocess's fork-exec of ffmpeg for a video (game replay), which is safe
    warnings.filterwarnings("ignore", message=r"os\.fork\(\) was called",
                            category=RuntimeWarning)

    u = unit_table(n)
    N = 10 * n
    half = 5 * n
    L = T.MAX_LEAVES
    side = jnp.asarray(u["side"])
    typ = jnp.asarray(u["type"])
    max_h = jnp.asarray(u["health"])
    attack = jnp.where(typ == HEALER, 0.0, jnp.asarray(u["attack"]))
    heal_amt = jnp.where(typ == HEALER, jnp.asarray(u["attack"]), 0.0)
    rng_ = jnp.asarray(u["range"])
    range2 = rng_ ** 2
    sight = jnp.asarray(u["sight"])
    sight2 = sight ** 2
    speed = jnp.asarray(u["speed"])
    cooldown = jnp.asarray(u["cooldown"]).astype(jnp.int32)
    reference = geometry == "reference"
    radius = jnp.asarray([RADIUS[t] for t in T.UNIT_TYPES], jnp.float32)[typ]
    is_gren = typ == GRENADIER
    gren_idx = jnp.asarray(np.flatnonzero(u["type"] == GRENADIER))
    eye = jnp.eye(N, dtype=bool)
    type_onehot = jax.nn.one_hot(typ, 5, dtype=bool)
    margins = jnp.asarray([int(m) / 100 for m in T.MARGINS], jnp.float32)
    thresholds = jnp.asarray([int(t) / 100 for t in T.THRESHOLDS], jnp.float32)
    ar = jnp.arange(N)

    def relative(x):  # (N, 2, ...) by absolute side -> (N, 2, ...) as (ally, enemy)
        return jnp.concatenate([x[:half], x[half:, ::-1]])

    def with_any(x):  # (N, 2, 5) -> (N, 2, 6)
        return jnp.concatenate([x, x.any(-1, keepdims=True)], axis=-1)

    any_bt = "bt" in controllers
    any_nn = "neural" in controllers
    if any_nn:
        from . import neural as NN

        net = NN.mlp(hidden, activation)
        head = {f: jnp.asarray(v) for f, v in action_program().items()}
        # per unit: does it play its side's tree? (a mixed duel: one side each)
        tree_unit = jnp.asarray(np.array([controllers[s_] == "bt" for s_ in u["side"]]))
        slots = jnp.asarray(NN.SLOTS)

    def one(pos0, seed, prog, w=None):
        key = jax.random.key(seed)
        if any_bt:
            p_side = {f: prog[f][side] for f in PROGRAM_FIELDS}  # (N, L): each unit's tree
            n_iter = jnp.max(prog["n_leaves"])

        def step(carry, t):
            pos, h, cd, tpos, tset, counts, atoms = carry
            alive = h > 0
            # sensing: one pairwise distance matrix per step, reused below
            dx = pos[:, None, 0] - pos[None, :, 0]
            dy = pos[:, None, 1] - pos[None, :, 1]
            d2 = dx * dx + dy * dy
            pair = alive[:, None] & alive[None, :] & ~eye
            vis = pair & (d2 <= sight2[:, None])
            reach = pair & (d2 <= range2[:, None])
            damaged = alive & (h < max_h)
            frac = h / max_h
            # every fact about a pair in one int8 of bits, OR-reduced over each group of n
            # units (side, type) at once: one pass (XLA fuses it; separate boolean
            # reductions cost several times more)
            weak = (frac[None, :] < thresholds[:, None]).astype(jnp.int16)  # (3, N)
            bits = (vis.astype(jnp.int16) | (reach.astype(jnp.int16) << 1)
                    | ((reach & damaged[None, :]).astype(jnp.int16) << 2)
                    | (vis.astype(jnp.int16) * ((weak[0] << 3) | (weak[1] << 4)
                                                | (weak[2] << 5))[None, :]))
            # in_reach's other reaches: mine + s steps (bits 6-8), theirs + s steps (9-12)
            for s_ in range(1, 4):
                bits = bits | ((pair & (d2 <= ((rng_ + s_ * speed) ** 2)[:, None]))
                               .astype(jnp.int16) << (5 + s_))
            for s_ in range(4):
                bits = bits | ((pair & (d2 <= ((rng_ + s_ * speed) ** 2)[None, :]))
                               .astype(jnp.int16) << (9 + s_))
            g = relative(jax.lax.reduce(bits.reshape(N, 2, 5, n), np.int16(0),
                                        jax.lax.bitwise_or, (3,)))  # (N, ally/enemy, 5)

            def bit(b):
                return (g >> b) & 1 == 1

            in_sight, in_reach, healable = with_any(bit(0)), with_any(bit(1)), with_any(bit(2))
            mine_r = [in_reach] + [with_any(bit(5 + s_)) for s_ in range(1, 4)]
            theirs_r = [with_any(bit(9 + s_)) for s_ in range(4)]
            reaches = jnp.stack([jnp.stack(theirs_r, 2), jnp.stack(mine_r, 2)], 2)  # (N,2,2,4,6)
            low = jnp.stack([bit(3).any(-1), bit(4).any(-1), bit(5).any(-1)], -1)  # (N, 2, 3)
            mine = (frac[:, None] < thresholds[None, :])[:, None, :]  # (N, 1, 3)
            dying = jnp.concatenate([mine, low], axis=1)  # (N, self/ally/enemy, 3)
            ready = cd == 0
            own_tpos, own_tset = tpos[side], tset[side]  # (N, 3, 2), (N, 3)
            tx = own_tpos[:, :, 0] - pos[:, None, 0]
            ty = own_tpos[:, :, 1] - pos[:, None, 1]
            tdist = jnp.sqrt(tx * tx + ty * ty)  # (N, 3)
            goto_ok = own_tset[:, :, None] & (
                tdist[:, :, None] > margins[None, None, :] * sight[:, None, None] + 1e-3)
            table = jnp.concatenate([
                jnp.ones((N, 1), bool), in_sight.reshape(N, 12), reaches.reshape(N, 96),
                dying.reshape(N, 9), type_onehot, own_tset,
                (ready & (attack > 0))[:, None] & in_reach[:, 1],
                (ready & (heal_amt > 0))[:, None] & healable[:, 0],
                goto_ok.reshape(N, -1)], axis=1)
            if stop_after == "sensing":  # keep the table alive: XLA drops unused work
                drift = pos + 1e-6 * table.sum(1, dtype=jnp.float32)[:, None]
                worn = h - 1e-6 * (t % 2)  # a changing state: nothing is constant-folded
                return (drift, worn, cd, tpos, tset, counts, atoms), (drift, worn)

            if any_bt:
                # the tree walk: one pass over the leaves in preorder, following the jump tables
                def tick(k, c):
                    ptr, chosen = c
                    at = ptr == k
                    r = table[ar, p_side["col"][:, k]]
                    take = at & r & (p_side["is_action"][:, k] == 1)
                    nxt = jnp.where(r, p_side["on_true"][:, k], p_side["on_false"][:, k])
                    return (jnp.where(at, jnp.where(take, L, nxt), ptr),
                            jnp.where(take, k, chosen))

                _, chosen = jax.lax.fori_loop(
                    0, n_iter, tick, (jnp.zeros(N, jnp.int32), jnp.full(N, -1, jnp.int32)))
            if any_nn:
                # the network: each unit's observation, its side's MLP, the best valid action
                obs = observe(g, reaches, in_sight, in_reach, healable, frac, ready, d2, vis,
                              own_tset, tdist, t)
                logits = jnp.concatenate([net.forward(w[0], obs[:half], xp=jnp),
                                          net.forward(w[1], obs[half:], xp=jnp)])
                valid = table[:, head["col"]]  # (N, N_ACT): the battle's own validity
                logits = jnp.where(valid & ~jnp.isnan(logits), logits, -jnp.inf)
                pick = jnp.argmax(logits, axis=1).astype(jnp.int32)  # stand (0) if none
            if not any_nn:
                acting = alive & (chosen >= 0)
                ci = jnp.maximum(chosen, 0)

                def param(f):
                    return p_side[f][ar, ci]
            elif not any_bt:
                chosen = pick
                acting = alive

                def param(f):
                    return head[f][pick]
            else:  # a tree against a network
                chosen = jnp.where(tree_unit, chosen, pick)
                acting = alive & (chosen >= 0)
                ci = jnp.maximum(chosen, 0)

                def param(f):
                    return jnp.where(tree_unit, p_side[f][ar, ci], head[f][pick])

            kind = jnp.where(acting, param("kind"), STAND)
            # the reference's activation record: the atomic each unit executed (its tree's
            # first valid action, or stand), dead units included, summed per side
            atom = jnp.where(chosen >= 0, param("atomic"), A.STAND)
            atoms = atoms + jax.ops.segment_sum(
                jnp.ones(N, jnp.float32), side * A.N_ACTIONS + atom,
                2 * A.N_ACTIONS).reshape(2, A.N_ACTIONS)
            if stop_after == "tree":
                drift = pos + 1e-6 * kind[:, None]
                worn = h - 1e-6 * (t % 2)  # a changing state: nothing is constant-folded
                return (drift, worn, cd, tpos, tset, counts, atoms), (drift, worn)
            crit, who, want_type = param("crit"), param("who"), param("type")
            name, margin = param("name"), param("margin")

            # one target per unit: the chosen action's candidates, best by its criterion
            k2 = jax.random.fold_in(key, t)
            rnd = jax.random.randint(k2, (2, N), 0, MANTISSA + 1, jnp.int32)
            want_side = jnp.where((kind == ATTACK) | (((kind == TOWARD) | (kind == AWAY)
                                                       | (kind == SET_TARGET)) & (who == 1)),
                                  1 - side, side)
            use_reach = (kind == ATTACK) | (kind == HEAL)
            cand = (jnp.where(use_reach[:, None], reach, vis)
                    & (side[None, :] == want_side[:, None])
                    & ((want_type[:, None] == ANY) | (typ[None, :] == want_type[:, None]))
                    & ((kind != HEAL)[:, None] | damaged[None, :]))
            # the criterion as a positive float whose 9 lowest mantissa bits are replaced by
            # the candidate's (reversed) index: one float max finds the best candidate and
            # breaks ties to the lowest index (positive floats order as their bit patterns);
            # XLA's CPU argmax and integer max are several times slower
            c = crit[:, None]
            hj = h[None, :]
            value = jnp.where(c == 0, D2_CAP - d2, jnp.where(c == 1, d2 + 1.0, jnp.where(
                c == 2, (H_MAX - hj) * HEALTH_UNIT + (D2_CAP - d2),
                (hj + 1.0) * HEALTH_UNIT + (D2_CAP - d2))))
            bits = jax.lax.bitcast_convert_type(value, jnp.int32)
            # random: a fresh 23-bit draw per unit and step; the XOR of the chooser's and the
            # candidate's gives each chooser its own order of the candidates
            shuffled = ONE_BITS | ((rnd[0][None, :] ^ rnd[1][:, None]) & MANTISSA)
            bits = jnp.where(c == 4, shuffled, bits)
            key_ = jnp.where(cand, (bits & ~IDX_MAX) | (IDX_MAX - ar)[None, :], 0)
            best = jax.lax.bitcast_convert_type(key_, jnp.float32).max(axis=1)
            has = best > 0
            tgt = jnp.where(has, IDX_MAX - (jax.lax.bitcast_convert_type(best, jnp.int32)
                                            & IDX_MAX), 0)
            if stop_after == "targets":
                drift = pos + 1e-6 * tgt[:, None]
                worn = h - 1e-6 * (t % 2)
                return (drift, worn, cd, tpos, tset, counts, atoms), (drift, worn)

            # combat: direct hits, grenade blasts (5 m around the target), healing
            hitting = (kind == ATTACK) & has
            healing = (kind == HEAL) & has
            direct = jax.ops.segment_sum(jnp.where(hitting & ~is_gren, attack, 0.0), tgt, N)
            # a blast hits every living unit within 5 m of the grenadier's target
            # distances from the G grenadiers' targets, a (N, G) block: cheaper than reading
            # G rows of d2, which makes XLA keep the whole matrix (measured: 2x the combat
            # phase); x and y apart, as XLA's CPU reduction over a minor axis of 2 is slow
            g_at = pos[tgt[gren_idx]]  # (G, 2)
            bx = pos[:, None, 0] - g_at[None, :, 0]
            by = pos[:, None, 1] - g_at[None, :, 1]
            g_on = hitting[gren_idx]
            blast = ((bx * bx + by * by <= BLAST * BLAST) & g_on[None, :]).astype(
                jnp.int8).sum(1, dtype=jnp.int8).astype(jnp.float32)  # (N,): < 128 grenadiers
            healed = jax.ops.segment_sum(jnp.where(healing, heal_amt, 0.0), tgt, N)
            h_new = jnp.where(alive, jnp.clip(h - direct - blast + healed, 0.0, max_h), h)
            cd_new = jnp.where(hitting | healing, cooldown if reference else cooldown - 1,
                               jnp.maximum(cd - 1, 0))

            # movement
            moving = (kind == TOWARD) & has | (kind == AWAY) & has | (kind == GO_TO)
            dest = jnp.where((kind == GO_TO)[:, None],
                             own_tpos[ar, name], pos[tgt])
            vec = dest - pos
            dist = jnp.sqrt(vec[:, 0] * vec[:, 0] + vec[:, 1] * vec[:, 1])
            unit_dir = vec / jnp.maximum(dist, 1e-6)[:, None]
            stride = jnp.where(kind == AWAY, -speed, jnp.where(
                kind == GO_TO, jnp.minimum(speed, dist - margin * sight),
                jnp.minimum(speed, dist)))
            if not reference:
                pos_new = jnp.where(moving[:, None],
                                    jnp.clip(pos + unit_dir * stride[:, None], 0.0, MAP), pos)
            else:
                step_vec = jnp.where((moving & alive)[:, None], unit_dir * stride[:, None], 0.0)
                step_vec = step_vec + NOISE * jax.random.normal(
                    jax.random.fold_in(k2, 1), (N, 2), jnp.float32)
                moved = jnp.clip(border_stop(pos, step_vec, jnp), 0.0, MAP)
                # one push pass: overlapping units move apart, a dead unit has radius 0
                pos_new = jnp.clip(push_apart(moved, jnp.where(h_new > 0, radius, 0.0), jnp),
                                   0.0, MAP)

            # target positions: per side and name, the lowest-numbered setter wins
            setting = (kind == SET_TARGET) & has
            slot = side * len(T.TARGETS) + name
            marks = setting[:, None] & (slot[:, None] == jnp.arange(2 * len(T.TARGETS)))
            first = jnp.argmax(marks, axis=0)
            any_mark = marks.any(axis=0)
            new_pos = pos[tgt[first]].reshape(2, len(T.TARGETS), 2)
            tpos_new = jnp.where(any_mark.reshape(2, -1, 1), new_pos, tpos)
            tset_new = tset | any_mark.reshape(2, -1)

            counted = jax.nn.one_hot(kind, len(ACTION_KINDS)) * alive[:, None]
            counts_new = counts + counted
            return ((pos_new, h_new, cd_new, tpos_new, tset_new, counts_new, atoms),
                    (pos_new, h_new))

        carry0 = (pos0, max_h, jnp.zeros(N, jnp.int32),
                  jnp.zeros((2, len(T.TARGETS), 2), jnp.float32),
                  jnp.zeros((2, len(T.TARGETS)), bool),
                  jnp.zeros((N, len(ACTION_KINDS)), jnp.float32),
                  jnp.zeros((2, A.N_ACTIONS), jnp.float32))
        carry, (ps, hs) = jax.lax.scan(step, carry0, jnp.arange(steps))
        return ps, hs, carry[5], carry[6]

    def observe(g, reaches, in_sight, in_reach, healable, frac, ready, d2, vis, own_tset,
                tdist, t):
        """``(N, N_OBS)`` float32: every unit's observation (:mod:`.neural`)."""
        f32 = jnp.float32
        by_side = vis.reshape(N, 2, half)
        closest = relative(jnp.where(by_side, d2.reshape(N, 2, half), jnp.inf).min(-1))
        weakest = relative(jnp.where(by_side, jnp.broadcast_to(frac.reshape(1, 2, half),
                                                               (N, 2, half)), jnp.inf).min(-1))
        seen = relative(by_side.sum(-1, dtype=f32))
        has = jnp.isfinite(closest)
        dist = jnp.where(has, jnp.sqrt(jnp.where(has, closest, 0.0)) / sight[:, None], 1.0)
        low = jnp.where(has, weakest, 1.0)
        return jnp.concatenate([
            type_onehot.astype(f32), frac[:, None], ready[:, None].astype(f32),
            in_sight.reshape(N, 12).astype(f32), in_reach[:, 1].astype(f32),
            healable[:, 0, 5:6].astype(f32), reaches[:, 1, 0, 0, 5:6].astype(f32),
            dist, low, seen / half,
            own_tset[:, slots].astype(f32),
            jnp.where(own_tset[:, slots], tdist[:, slots] / MAP, 0.0),
            jnp.full((N, 1), t / steps, f32)], axis=1)

    batched = jax.vmap(one)

    def run(positions, seeds, programs, weights=None):
        TRACES["count"] += 1  # runs only while tracing: counts compilations
        if weights is None:
            return batched(positions, seeds, programs)
        return batched(positions, seeds, programs, weights)

    return jax.jit(run)
