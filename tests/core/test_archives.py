"""Tests of game.archives: growing (Cluster-Elites variant), CVT and single-elite archives."""

from __future__ import annotations

import math

import numpy as np
import pytest
from game.archives import (
    ARCHIVES,
    IMPROVED,
    NEW_CELL,
    PENDING,
    REJECTED,
    CVTArchive,
    GrowingArchive,
    SingleArchive,
    distances,
)
from game.archives.base import RowDistance, row_sq_norms
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

TOL = 1e-5  # float32 rounding between matrix-vector (archive) and matrix-matrix (distances)
PROPS = settings()  # the profile decides (tests/conftest.py): max_examples, deadline, seed


# ------------------------------------------------------------------------------------ helpers
def make(kind, *, n_task=1, n_cell=3, dim=2, metric="euclidean", fitness="so", **options):
    return ARCHIVES[kind](
        n_task=n_task, n_cell=n_cell, dim=dim, metric=metric, fitness=fitness, **options
    )


def add(archive, behaviour, fitness=None, *, task=None, sid=None, size=None):
    """Add rows; behaviour (B, dim); defaults: task 0, ids 0.., fitness 0, size 1."""
    b = np.asarray(behaviour, dtype=np.float32)
    if b.ndim == 1:
        b = b[None]
    n = b.shape[0]
    return archive.add(
        np.zeros(n, np.int64) if task is None else np.broadcast_to(task, (n,)),
        np.arange(n, dtype=np.int64) if sid is None else np.broadcast_to(sid, (n,)),
        np.zeros(n) if fitness is None else np.broadcast_to(np.asarray(fitness, float), (n,)),
        np.ones(n) if size is None else np.broadcast_to(np.asarray(size, float), (n,)),
        b,
    )


def add_rows(archive, rows, lo=0, hi=None):
    hi = len(rows["task"]) if hi is None else hi
    return archive.add(*(rows[k][lo:hi] for k in ("task", "sid", "fitness", "size", "behaviour")))


def assert_same_elites(a, b):
    ea, eb = a.elites(), b.elites()
    for field in ("task", "cell", "solution_id", "fitness", "size", "behaviour"):
        np.testing.assert_array_equal(getattr(ea, field), getattr(eb, field), err_msg=field)


def assert_same_state(sa, sb):
    assert sa.keys() == sb.keys()
    for k in sa:
        x, y = np.asarray(sa[k]), np.asarray(sb[k])
        assert x.dtype == y.dtype and x.shape == y.shape, k
        if np.issubdtype(x.dtype, np.floating):
            assert np.array_equal(x, y, equal_nan=True), k
        else:
            assert np.array_equal(x, y), k


def exact_behaviours(rng, n, metric):
    """Behaviours whose distances are exact in float32 whatever the summation order, so that any
    two correct implementations take the same decisions, ties included (and ties abound)."""
    if metric == "euclidean":
        dim = int(rng.integers(2, 5))
        return rng.integers(-3, 4, (n, dim)).astype(np.float32)
    # cosine: 0 or 1 or 4 non-zero entries of magnitude s: unit vectors have entries 0, ±1, ±1/2
    dim = int(rng.choice([4, 8]))
    out = np.zeros((n, dim), np.float32)
    for i in range(n):
        nnz = int(rng.choice([0, 1, 1, 4, 4, 4], 1)[0])
        pos = rng.choice(dim, nnz, replace=False)
        out[i, pos] = rng.choice([-1.0, 1.0], nnz) * rng.choice([0.5, 1.0, 2.0, 4.0])
    return out


@st.composite
def cases(draw, kinds=("growing", "cvt", "cvt-data", "single"),
          styles=("gauss", "grid", "exact")):
    kind = draw(st.sampled_from(kinds))
    metric = draw(st.sampled_from(["cosine", "euclidean"]))
    fitness = draw(st.sampled_from(["so", "mo", "diversity"]))
    n_task = draw(st.integers(1, 3))
    n_cell = draw(st.integers(1, 12))
    n = draw(st.integers(0, 80))
    style = draw(st.sampled_from(styles))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    if style == "exact":
        beh = exact_behaviours(rng, n, metric)
    else:
        dim = draw(st.integers(2, 8))
        if style == "gauss":
            beh = (rng.standard_normal((n, dim)) * 10.0 ** rng.uniform(-2, 2)).astype(np.float32)
        else:  # a small grid: duplicates, zero vectors, positive multiples, distance ties
            beh = rng.integers(-2, 3, (n, dim)).astype(np.float32)
    tie_fitness = draw(st.booleans())
    rows = {
        "task": rng.integers(0, n_task, n),
        "sid": np.arange(n, dtype=np.int64) + 1000,
        "fitness": rng.integers(0, 4, n).astype(float) if tie_fitness else rng.random(n),
        "size": rng.integers(1, 4, n).astype(float),
        "behaviour": beh,
    }
    options = {}
    if kind == "cvt-data":
        options["fit_size"] = draw(st.integers(n_cell, n_cell + 40))
    cfg = dict(n_task=n_task, n_cell=n_cell, dim=beh.shape[1], metric=metric, fitness=fitness,
               seed=draw(st.integers(0, 5)), **options)
    return kind, cfg, rows


def build(kind, cfg):
    return ARCHIVES[kind](**cfg)


def finish(archive):
    if isinstance(archive, CVTArchive):
        archive.flush()


# -------------------------------------------------------------------------- reference (slow)
class ReferenceGrowing:
    """Algorithm 3 written literally for one task: a list of cells, and every distance recomputed
    with `distances` at each insert. Same rules and tie rules as the module docstring states."""

    def __init__(self, n_cell, metric, fitness):
        self.n_cell, self.metric, self.fitness = n_cell, metric, fitness
        self.cells = []  # dicts: centroid, elite (sid, fit, size, beh), backup (sid, fit, size)

    def insert(self, sid, f, size, b):
        new = {"centroid": b, "elite": (sid, f, size, b), "backup": (sid, f, size)}
        if len(self.cells) < self.n_cell:
            self.cells.append(new)
            return NEW_CELL
        C = np.stack([c["centroid"] for c in self.cells])
        n = len(C)
        pair = distances(self.metric, C, C).astype(float)
        np.fill_diagonal(pair, np.inf)
        dmin = pair.min()
        to_b = distances(self.metric, b[None], C)[0].tolist()
        d = min(to_b)
        c = to_b.index(d)  # lowest index on ties
        if d > dmin:
            j, k = min((i, m) for i in range(n) for m in range(i + 1, n) if pair[i, m] == dmin)
            others = [i for i in range(n) if i not in (j, k)]
            dj = min((pair[j, i] for i in others), default=math.inf)
            dk = min((pair[k, i] for i in others), default=math.inf)
            drop = j if dj < dk else k
            self.cells[drop] = new
            for i, cell in enumerate(self.cells):
                e = cell["elite"][3][None]
                to_new, to_own = distances(self.metric, e, np.stack([b, cell["centroid"]]))[0]
                if i != drop and to_new < to_own:
                    cell["elite"] = (*cell["backup"], cell["centroid"])
            return NEW_CELL
        sid0, f0, size0, _ = self.cells[c]["elite"]
        better = (self.fitness == "so" and f > f0) or (
            self.fitness == "mo" and (f > f0 or (f == f0 and size < size0))
        )
        if better:
            self.cells[c]["elite"] = (sid, f, size, b)
            return IMPROVED
        return REJECTED


def check_against_reference(cfg, rows):
    fast = GrowingArchive(**cfg)
    refs = [
        ReferenceGrowing(cfg["n_cell"], cfg["metric"], cfg["fitness"])
        for _ in range(cfg["n_task"])
    ]
    status = add_rows(fast, rows)
    ref_status = [
        refs[t].insert(s, f, z, b)
        for t, s, f, z, b in zip(
            rows["task"], rows["sid"], rows["fitness"], rows["size"], rows["behaviour"],
            strict=True,
        )
    ]
    assert status.tolist() == ref_status
    el = fast.elites()
    for t, ref in enumerate(refs):
        ref_centroids = np.array([c["centroid"] for c in ref.cells]).reshape(-1, cfg["dim"])
        np.testing.assert_array_equal(fast.centroids(t), ref_centroids)
        mine = el.task == t
        assert el.cell[mine].tolist() == list(range(len(ref.cells)))
        assert el.solution_id[mine].tolist() == [c["elite"][0] for c in ref.cells]
        assert el.fitness[mine].tolist() == [c["elite"][1] for c in ref.cells]
        assert el.size[mine].tolist() == [c["elite"][2] for c in ref.cells]
        ref_behaviour = np.array([c["elite"][3] for c in ref.cells]).reshape(-1, cfg["dim"])
        np.testing.assert_array_equal(el.behaviour[mine], ref_behaviour)


# ------------------------------------------------------------------------- property tests
@PROPS
@given(cases(kinds=("growing",)))
def test_growing_min_centroid_distance_never_decreases_once_full(case):
    _, cfg, rows = case
    a = GrowingArchive(**cfg)
    last = {}
    for i in range(len(rows["task"])):
        add_rows(a, rows, i, i + 1)
        t = int(rows["task"][i])
        C = a.centroids(t)
        if len(C) == cfg["n_cell"] and len(C) > 1:
            D = distances(cfg["metric"], C, C)
            np.fill_diagonal(D, np.inf)
            dmin = float(D.min())
            assert a.min_centroid_distance(t) == pytest.approx(dmin, abs=TOL)
            assert dmin >= last.get(t, -np.inf) - TOL
            last[t] = dmin


@PROPS
@given(cases(kinds=("growing", "cvt", "cvt-data")))
def test_every_elite_lies_in_its_own_cell(case):
    kind, cfg, rows = case
    a = build(kind, cfg)
    n = len(rows["task"])
    for lo, hi in ((0, n // 2), (n // 2, n)):
        add_rows(a, rows, lo, hi)
        finish(a)
        el = a.elites()
        for t in range(cfg["n_task"]):
            mine = el.task == t
            if not mine.any():
                continue
            C = a.centroids(t) if kind == "growing" else a.centroids()
            D = distances(cfg["metric"], el.behaviour[mine], C)
            own = D[np.arange(D.shape[0]), el.cell[mine]]
            assert (own <= D.min(axis=1) + TOL).all()


@PROPS
@given(cases())
def test_per_task_cells_never_exceed_n_cell(case):
    kind, cfg, rows = case
    a = build(kind, cfg)
    n_cell = 1 if kind == "single" else cfg["n_cell"]
    for lo in range(0, len(rows["task"]), 7):
        add_rows(a, rows, lo, lo + 7)
        el = a.elites()
        for t in range(cfg["n_task"]):
            cells = el.cell[el.task == t]
            assert len(cells) <= n_cell
            assert len(set(cells.tolist())) == len(cells) and (cells < n_cell).all()
        assert a.num_elites == len(el) <= cfg["n_task"] * n_cell
        assert a.stats().coverage == len(el) / (cfg["n_task"] * n_cell)


@PROPS
@given(cases(), st.lists(st.integers(1, 20), min_size=1, max_size=8))
def test_batch_add_equals_sequential_add(case, chunks):
    kind, cfg, rows = case
    one, batched = build(kind, cfg), build(kind, cfg)
    n = len(rows["task"])
    seq = [add_rows(one, rows, i, i + 1) for i in range(n)]
    seq = np.concatenate(seq) if seq else np.empty(0, np.int8)
    parts, lo = [], 0
    for size in chunks * (n // max(sum(chunks), 1) + 1):
        parts.append(add_rows(batched, rows, lo, min(lo + size, n)))
        lo = min(lo + size, n)
    got = np.concatenate(parts)
    assert got.dtype == np.int8
    np.testing.assert_array_equal(got, seq)
    assert_same_elites(one, batched)
    assert_same_state(one.state(), batched.state())


@PROPS
@given(cases(), st.floats(0, 1))
def test_state_round_trip_then_more_adds_equals_uninterrupted(case, cut):
    kind, cfg, rows = case
    n = len(rows["task"])
    k = int(cut * n)
    whole, first = build(kind, cfg), build(kind, cfg)
    add_rows(whole, rows, 0, k)
    add_rows(first, rows, 0, k)
    state = first.state()
    del first
    resumed = build(kind, cfg)
    resumed.load_state(state)
    np.testing.assert_array_equal(add_rows(resumed, rows, k), add_rows(whole, rows, k))
    finish(whole)
    finish(resumed)
    assert_same_elites(whole, resumed)
    assert_same_state(whole.state(), resumed.state())


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(cases(kinds=("growing",), styles=("exact",)))
def test_growing_agrees_with_literal_reference_on_exact_data(case):
    _, cfg, rows = case
    check_against_reference(cfg, rows)


@pytest.mark.parametrize("metric", ["cosine", "euclidean"])
@pytest.mark.parametrize("seed", range(6))
def test_growing_agrees_with_literal_reference_on_random_data(metric, seed):
    rng = np.random.default_rng(seed)
    n_cell = int(rng.integers(2, 13))
    dim = int(rng.choice([3, 16]))
    n = 80
    rows = {
        "task": rng.integers(0, 2, n),
        "sid": np.arange(n, dtype=np.int64),
        "fitness": rng.random(n),
        "size": rng.integers(1, 3, n).astype(float),
        "behaviour": rng.standard_normal((n, dim)).astype(np.float32),
    }
    fitness = ["so", "mo", "diversity"][seed % 3]
    cfg = dict(n_task=2, n_cell=n_cell, dim=dim, metric=metric, fitness=fitness)
    check_against_reference(cfg, rows)


@pytest.mark.parametrize("metric", ["cosine", "euclidean"])
def test_growing_agrees_with_literal_reference_with_many_cells(metric):
    # more cells than the property tests use: many rescans of rows whose argmin was replaced,
    # a pool of non-backup elites that grows and shrinks, and ties everywhere (exact data)
    rng = np.random.default_rng(7)
    n = 400
    beh = exact_behaviours(rng, n, metric)
    rows = {
        "task": np.zeros(n, np.int64),
        "sid": np.arange(n, dtype=np.int64),
        "fitness": rng.integers(0, 5, n).astype(float),
        "size": rng.integers(1, 3, n).astype(float),
        "behaviour": beh,
    }
    cfg = dict(n_task=1, n_cell=40, dim=beh.shape[1], metric=metric, fitness="mo")
    check_against_reference(cfg, rows)


# ------------------------------------------------------------------------- distances
def test_distances_cosine_values():
    a = np.array([[1, 0], [0, 2], [-3, 0], [0, 0], [2, 2]], np.float32)
    D = distances("cosine", a, a)
    assert D.dtype == np.float32 and D.shape == (5, 5)
    np.testing.assert_allclose(D[0], [0, 1, 2, 1, 1 - math.sqrt(0.5)], atol=1e-6)
    assert D[3].tolist() == [1, 1, 1, 1, 1]  # a zero vector: cosine 0 with everything, itself too
    # scale does not matter, and equal directions are exactly 0 (snapped), never negative
    b = np.array([[4, 4], [0.1, 0.1]], np.float32)
    assert distances("cosine", a[4:], b).tolist() == [[0.0, 0.0]]


def test_distances_euclidean_values_and_symmetry():
    rng = np.random.default_rng(0)
    a = rng.standard_normal((7, 3)).astype(np.float32) * 100
    b = rng.standard_normal((4, 3)).astype(np.float32) * 100
    D = distances("euclidean", a, b)
    np.testing.assert_allclose(D, np.linalg.norm(a[:, None] - b[None], axis=2), rtol=1e-6)
    np.testing.assert_array_equal(D, distances("euclidean", b, a).T)  # exactly symmetric
    # close points far from the origin keep their precision
    far = np.array([[1000.0, 0.0], [1000.0, 0.001]], np.float32)
    assert distances("euclidean", far[:1], far[1:])[0, 0] == pytest.approx(0.001, rel=1e-3)


def test_distances_bad_input():
    with pytest.raises(ValueError, match="valid choices: cosine, euclidean"):
        distances("manhattan", np.zeros((1, 2)), np.zeros((1, 2)))
    with pytest.raises(ValueError, match="same dim"):
        distances("cosine", np.zeros((1, 2)), np.zeros((1, 3)))
    with pytest.raises(ValueError, match="2-D"):
        distances("cosine", np.zeros(2), np.zeros((1, 2)))


# ------------------------------------------------------------------------- growing: by hand
def grown(centroids, **kw):
    a = make("growing", n_cell=len(centroids), **kw)
    status = add(a, centroids, fitness=0.0, sid=np.arange(len(centroids)))
    assert status.tolist() == [NEW_CELL] * len(centroids)
    return a


def test_growth_drops_the_member_of_the_closest_pair_nearer_to_the_rest():
    # closest pair (0, 1) at distance 1; cell 1 is nearer the rest (4 < 5): cell 1 is dropped
    a = grown([[0, 0], [1, 0], [5, 0]])
    assert a.min_centroid_distance(0) == 1
    assert add(a, [10, 0], sid=7).tolist() == [NEW_CELL]
    assert a.centroids(0).tolist() == [[0, 0], [10, 0], [5, 0]]
    assert a.elites().solution_id.tolist() == [0, 7, 2]
    assert a.min_centroid_distance(0) == 5
    # mirrored: now cell 0 is the one nearer the rest, and it is cell 0 that goes
    b = grown([[1, 0], [0, 0], [5, 0]])
    add(b, [10, 0], sid=7)
    assert b.centroids(0).tolist() == [[10, 0], [0, 0], [5, 0]]


def test_growth_needs_a_strictly_larger_distance_than_the_closest_pair():
    a = grown([[0, 0], [2, 0], [10, 0]])  # dmin = 2
    assert add(a, [12, 0], fitness=5.0, sid=7).tolist() == [IMPROVED]  # d == 2: not new enough
    assert a.centroids(0).tolist() == [[0, 0], [2, 0], [10, 0]]
    assert add(a, [13, 0], fitness=1.0, sid=8).tolist() == [NEW_CELL]  # d == 3 > 2
    assert a.centroids(0).tolist() == [[0, 0], [13, 0], [10, 0]]


def test_hole_repair_restores_the_backup():
    a = grown([[0, 0], [4, 0], [10, 0]])  # dmin = 4
    assert add(a, [13.5, 0], fitness=2.0, sid=20).tolist() == [IMPROVED]  # elite of cell 2
    assert add(a, [2, 1], fitness=3.0, sid=21).tolist() == [IMPROVED]  # elite of cell 0
    # b is 5.5 from cell 2 (> dmin: growth) but only 2 from cell 2's elite, which is 3.5 from
    # its own centroid: that elite is stolen, cell 2 falls back to its founder (id 2, fitness 0)
    assert add(a, [15.5, 0], fitness=1.0, sid=22).tolist() == [NEW_CELL]
    assert a.centroids(0).tolist() == [[0, 0], [15.5, 0], [10, 0]]
    el = a.elites()
    assert el.solution_id.tolist() == [21, 22, 2]  # cell 0's elite is untouched
    assert el.fitness.tolist() == [3.0, 1.0, 0.0]
    assert el.behaviour.tolist() == [[2, 1], [15.5, 0], [10, 0]]


def test_hole_repair_is_strict():
    a = grown([[0, 0], [4, 0], [10, 0]])
    add(a, [13, 0], fitness=2.0, sid=20)  # 3 from its centroid
    add(a, [16, 0], fitness=1.0, sid=21)  # growth: the elite is exactly 3 from the new centroid
    assert a.centroids(0).tolist() == [[0, 0], [16, 0], [10, 0]]
    assert a.elites().solution_id.tolist() == [0, 21, 20]


def test_nearest_centroid_and_closest_pair_ties_go_to_the_lowest_index():
    a = grown([[0, 0], [2, 0]])  # n_cell 2, dmin 2
    assert add(a, [1, 0], fitness=1.0, sid=5).tolist() == [IMPROVED]
    assert a.elites().solution_id.tolist() == [5, 1]
    # two pairs at dmin (0,1) and (2,3): the pair (0, 1) is used; 0 and 1 tie on the rest:
    # drop 1, as the paper's pseudocode does (k <- j only if d_j < d_k)
    b = grown([[0, 0], [1, 0], [0, 10], [1, 10]])
    add(b, [20, 20], sid=9)
    assert b.centroids(0).tolist() == [[0, 0], [20, 20], [0, 10], [1, 10]]


def test_duplicates_found_cells_while_filling_and_never_grow_a_full_archive():
    a = make("growing", n_cell=3)
    assert add(a, [[1, 1], [1, 1], [1, 1]]).tolist() == [NEW_CELL] * 3
    assert a.min_centroid_distance(0) == 0
    assert add(a, [1, 1], fitness=1.0, sid=9).tolist() == [IMPROVED]  # d == dmin == 0
    assert a.elites().solution_id.tolist() == [9, 1, 2]
    assert add(a, [2, 1], sid=10).tolist() == [NEW_CELL]  # 1 > 0: grows, drops cell 1 (tie)
    assert a.centroids(0).tolist() == [[1, 1], [2, 1], [1, 1]]
    assert a.elites().solution_id.tolist() == [9, 10, 2]


def test_n_cell_1_never_grows():
    a = make("growing", n_cell=1)
    assert add(a, [[0, 0], [100, 0], [-5, 3]], fitness=[1.0, 0.5, 2.0]).tolist() == [
        NEW_CELL, REJECTED, IMPROVED,
    ]
    assert a.centroids(0).tolist() == [[0, 0]]
    assert a.elites().behaviour.tolist() == [[-5, 3]]
    assert a.min_centroid_distance(0) == math.inf


def test_n_cell_2_always_replaces_cell_1_on_growth():
    a = grown([[0, 0], [1, 0]])
    add(a, [5, 0], sid=7)  # 4 > 1
    assert a.centroids(0).tolist() == [[0, 0], [5, 0]]
    add(a, [-9, 0], sid=8)  # 9 > 5: the only pair ties again: cell 1 goes
    assert a.centroids(0).tolist() == [[0, 0], [-9, 0]]
    assert a.elites().solution_id.tolist() == [0, 8]


@pytest.mark.parametrize(
    ("rule", "expected"),
    [
        # rows (fitness, size): (1, 1) (1, 1) (1, 3) (5, 9), after an elite (1, 2)
        ("so", [REJECTED, REJECTED, REJECTED, IMPROVED]),
        ("mo", [IMPROVED, REJECTED, REJECTED, IMPROVED]),  # equal fitness: smaller size only
        ("diversity", [REJECTED, REJECTED, REJECTED, REJECTED]),
    ],
)
@pytest.mark.parametrize("kind", ["growing", "cvt", "cvt-data", "single"])
def test_fitness_rules(kind, rule, expected):
    a = make(kind, n_cell=1, fitness=rule, **({"fit_size": 1} if kind == "cvt-data" else {}))
    first = add(a, [0, 0], fitness=1.0, size=2.0, sid=0).tolist()
    # cvt-data: fitted on that row
    assert first == ([PENDING] if kind == "cvt-data" else [NEW_CELL])
    got = [
        int(add(a, [0.1, 0], fitness=f, size=s, sid=sid)[0])
        for f, s, sid in ((1.0, 1.0, 1), (1.0, 1.0, 2), (1.0, 3.0, 3), (5.0, 9.0, 4))
    ]
    assert got == expected
    winner = {"so": 4, "mo": 4, "diversity": 0}[rule]
    assert a.elites().solution_id.tolist() == [winner]


def test_diversity_still_grows():
    a = grown([[0, 0], [1, 0], [5, 0]], fitness="diversity")
    assert add(a, [0.2, 0], fitness=100.0).tolist() == [REJECTED]
    assert add(a, [10, 0], fitness=-100.0, sid=7).tolist() == [NEW_CELL]
    assert 7 in a.elites().solution_id.tolist()


def test_cosine_growing_keeps_raw_behaviour_and_ignores_scale():
    a = make("growing", n_cell=2, metric="cosine")
    add(a, [[3, 0], [0, 2]])
    # (5, 0.1) is nearest cell 0, within dmin (1): fitness replacement keeps the raw behaviour
    assert add(a, [50, 1], fitness=1.0, sid=5).tolist() == [IMPROVED]
    assert a.elites().behaviour.tolist() == [[50, 1], [0, 2]]
    assert a.centroids(0).tolist() == [[3, 0], [0, 2]]
    # nearly opposite both centroids: d about 1.14 > dmin = 1: growth
    assert add(a, [-7, -1], sid=6).tolist() == [NEW_CELL]


def test_multi_task_archives_are_independent():
    a = make("growing", n_task=2, n_cell=2)
    add(a, [[0, 0], [1, 0], [5, 5]], task=np.array([0, 0, 1]))
    el = a.elites()
    assert el.task.tolist() == [0, 0, 1] and el.cell.tolist() == [0, 1, 0]
    assert a.num_elites == 3 and a.stats().coverage == 0.75
    assert a.centroids(1).tolist() == [[5, 5]]


# ---------------------------------------------------------------------------------- cvt
def test_cvt_holds_rows_until_fit_size_then_inserts_them_in_order():
    a = make("cvt-data", n_cell=2, fit_size=4)
    beh = [[0, 0], [0.1, 0], [10, 0], [10.1, 0], [0.05, 0], [20, 0]]
    assert add(a, beh[:3], fitness=[1.0, 2.0, 3.0]).tolist() == [PENDING] * 3
    assert a.num_elites == 0 and not a.fitted and a.num_pending == 3
    assert np.isnan(a.stats().obj_max)
    # the 4th row completes the buffer; the 5th and 6th go straight in
    st_ = add(a, beh[3:], fitness=[0.5, 5.0, 0.1], sid=np.array([3, 4, 5]))
    assert st_.tolist() == [PENDING, IMPROVED, REJECTED]
    assert a.fitted and a.num_pending == 0
    c = a.centroids()
    assert sorted(c[:, 0].tolist()) == pytest.approx([0.05, 10.05], abs=1e-5)
    el = a.elites()
    assert sorted(el.solution_id.tolist()) == [2, 4]  # 4 beat 1 near 0; 2 beat 3 near 10


def test_cvt_flush_fits_on_what_arrived():
    a = make("cvt-data", n_cell=4, fit_size=100, seed=3)
    assert a.flush().tolist() == []  # nothing buffered: nothing to fit
    add(a, [[1, 1], [1, 1], [5, 5], [1, 1]], fitness=[1.0, 2.0, 0.0, 0.5])
    assert a.num_elites == 0
    # 2 distinct behaviours: 2 clusters although n_cell is 4
    assert a.flush().tolist() == [NEW_CELL, IMPROVED, NEW_CELL, REJECTED]
    assert len(a.centroids()) == 2 and a.num_elites == 2
    assert add(a, [5.1, 5], fitness=1.0, sid=9).tolist() == [IMPROVED]  # no longer pending
    assert a.flush().tolist() == []


def test_cvt_cosine_centroids_and_diversity_first_comer():
    a = make("cvt-data", n_cell=2, fit_size=4, metric="cosine", fitness="diversity")
    add(a, [[1, 0], [2, 0.01], [0, 3], [0.01, 5]], fitness=[0.0, 9.0, 0.0, 9.0])
    np.testing.assert_allclose(np.linalg.norm(a.centroids(), axis=1), 1, rtol=1e-6)
    assert sorted(a.elites().solution_id.tolist()) == [0, 2]


def test_cvt_fit_size_must_cover_n_cell():
    with pytest.raises(ValueError, match="fit_size must be >= n_cell"):
        make("cvt-data", n_cell=10, fit_size=5)
    assert make("cvt-data", n_cell=20).fit_size == 200
    assert make("cvt-data", n_cell=2).fit_size == 100


def test_cvt_same_seed_same_cells():
    rng = np.random.default_rng(1)
    beh = rng.standard_normal((50, 3)).astype(np.float32)
    x, y = (make("cvt-data", n_cell=5, dim=3, fit_size=50, seed=4) for _ in range(2))
    add(x, beh)
    add(y, beh)
    np.testing.assert_array_equal(x.centroids(), y.centroids())


def test_cvt_uniform_centroids_never_depend_on_the_behaviours():
    # the paper's GAME-CVT (the reference): k-means over 10 * n_cell uniform points of
    # [0, 1)^dim, made when the archive is made; inserting other behaviours changes nothing
    from sklearn.cluster import KMeans

    a, b = (make("cvt", n_task=2, n_cell=6, dim=3, seed=11) for _ in range(2))
    assert a.fitted and a.num_pending == 0 and a.centroid_mode == "uniform"
    before = a.centroids()
    rng = np.random.default_rng(0)
    assert (add(a, rng.random((40, 3)) * 100, task=np.array([0, 1] * 20)) != PENDING).all()
    add(b, -rng.random((25, 3)))
    np.testing.assert_array_equal(a.centroids(), before)
    np.testing.assert_array_equal(b.centroids(), before)
    points = np.random.default_rng(11).random((60, 3), dtype=np.float32)
    expected = KMeans(n_clusters=6, n_init=1, random_state=11).fit(points).cluster_centers_
    np.testing.assert_allclose(before, expected, rtol=1e-6)
    assert ((before >= 0) & (before < 1)).all()
    # another seed, other cells; cosine: the same cells, unit-normalised
    assert not np.array_equal(make("cvt", n_cell=6, dim=3, seed=12).centroids(), before)
    cos = make("cvt", n_cell=6, dim=3, seed=11, metric="cosine").centroids()
    np.testing.assert_allclose(cos, before / np.linalg.norm(before, axis=1, keepdims=True),
                               rtol=1e-5)
    with pytest.raises(ValueError, match="fit_size is an option of centroids='data' only"):
        make("cvt", fit_size=100)
    with pytest.raises(ValueError, match="centroids must be 'uniform' or 'data'"):
        make("cvt", centroids="grid")
    assert make("cvt", centroids="data").fit_size == 100


def test_cvt_data_centroids_follow_the_behaviours():
    # ours (cvt-data): fitted on the generation's first behaviours
    a, b = (make("cvt-data", n_cell=2, fit_size=4, seed=3) for _ in range(2))
    add(a, [[0, 0], [0, 1], [10, 0], [10, 1]])
    add(b, [[0, 0], [0, 1], [50, 0], [50, 1]])
    assert sorted(a.centroids()[:, 0].tolist()) == [0, 10]
    assert sorted(b.centroids()[:, 0].tolist()) == [0, 50]


# ---------------------------------------------------------------------------------- single
def test_single_archive_one_elite_per_task_keeps_behaviour():
    a = make("single", n_task=2, n_cell=25)
    assert a.n_cell == 1
    beh = [[0, 0], [9, 9], [1, 1], [2, 2]]
    st_ = add(a, beh, fitness=[1.0, 1.0, 3.0, 2.0], task=np.array([0, 1, 0, 0]))
    assert st_.tolist() == [NEW_CELL, NEW_CELL, IMPROVED, REJECTED]
    el = a.elites()
    assert el.cell.tolist() == [0, 0] and el.solution_id.tolist() == [2, 1]
    assert el.behaviour.tolist() == [[1, 1], [9, 9]]
    s = a.stats()
    assert (s.num_elites, s.coverage, s.obj_max, s.obj_mean) == (2, 1.0, 3.0, 2.0)


# ---------------------------------------------------------------------------------- errors
@pytest.mark.parametrize("kind", ["growing", "cvt", "single"])
def test_bad_input_raises_clear_value_errors(kind):
    a = make(kind, n_task=2, dim=2)
    ok = dict(task=[0], solution_id=[1], fitness=[0.0], size=[1.0], behaviour=[[0.0, 1.0]])
    assert a.add(**ok).shape == (1,)
    bad = [
        ({"behaviour": [[0.0, 1.0, 2.0]]}, r"behaviour must have shape \(1, 2\)"),
        ({"behaviour": [[0.0, np.nan]]}, "behaviour must be finite"),
        ({"behaviour": [[0.0, 1e39]]}, "finite as float32"),
        ({"fitness": [np.inf]}, "fitness must be finite"),
        ({"size": [np.nan]}, "size must be finite"),
        ({"fitness": [0.0, 1.0]}, r"fitness must have shape \(1,\)"),
        ({"task": [2]}, r"task must be in \[0, 2\)"),
        ({"task": [0.5]}, "task must be integers"),
        ({"task": [[0]]}, "task must be a 1-D array"),
        ({"solution_id": [1.5]}, "solution_id must be integers"),
    ]
    for change, message in bad:
        with pytest.raises(ValueError, match=message):
            a.add(**{**ok, **change})
    assert a.num_elites <= 1  # nothing half-inserted


def test_bad_construction_raises_clear_value_errors():
    base = dict(n_task=1, n_cell=3, dim=2, metric="cosine", fitness="so")
    with pytest.raises(ValueError, match="unknown metric 'cos'; valid choices: cosine, euclidean"):
        GrowingArchive(**{**base, "metric": "cos"})
    with pytest.raises(ValueError, match="valid choices: so, mo, diversity"):
        CVTArchive(**{**base, "fitness": "quality"})
    with pytest.raises(ValueError, match="n_cell must be an integer >= 1"):
        GrowingArchive(**{**base, "n_cell": 0})
    with pytest.raises(ValueError, match="unknown option"):
        GrowingArchive(**base, fit_size=3)
    with pytest.raises(ValueError, match="unknown option"):
        SingleArchive(**base, bogus=1)


def test_load_state_rejects_a_different_archive():
    a = make("growing", n_cell=3)
    add(a, [[0, 0], [1, 1]])
    with pytest.raises(ValueError, match="n_cell"):
        make("growing", n_cell=4).load_state(a.state())
    with pytest.raises(ValueError, match="does not match a cvt archive"):
        make("cvt", n_cell=3).load_state(a.state())
    b = make("growing", n_cell=3)
    b.load_state(a.state())
    assert_same_elites(a, b)


def test_state_is_a_copy():
    a = make("growing", n_cell=2)
    add(a, [[0, 0]])
    s = a.state()
    add(a, [[1, 1]])
    assert int(s["n_cells"][0]) == 1
    assert all(isinstance(v, np.ndarray) for v in s.values())


def test_empty_add_and_elite_ids():
    a = make("growing", n_task=2, n_cell=2)
    status = a.add([], [], [], [], np.zeros((0, 2)))
    assert status.dtype == np.int8 and status.shape == (0,)
    add(a, [[0, 0], [1, 0], [5, 5]], task=np.array([1, 0, 0]), sid=np.array([10, 11, 12]))
    assert a.elite_ids().tolist() == a.elites().solution_id.tolist() == [11, 12, 10]


def test_hole_repair_right_after_a_resume():
    a = grown([[0, 0], [4, 0], [10, 0]])
    add(a, [13.5, 0], fitness=2.0, sid=20)
    b = make("growing", n_cell=3)
    b.load_state(a.state())
    add(b, [15.5, 0], fitness=1.0, sid=22)  # steals the elite of cell 2 (see above)
    assert b.elites().solution_id.tolist() == [0, 22, 2]


@pytest.mark.parametrize(("metric", "n_cell"), [("cosine", 8), ("euclidean", 8)])
def test_resume_just_before_each_hole_repair_of_a_long_run(metric, n_cell):
    # an expanding cloud and rising fitness: elites sit near cell borders and get stolen
    rng = np.random.default_rng(2)
    n = 240
    task = rng.integers(0, 2, n)
    rows = {
        "task": task,
        "sid": np.arange(n, dtype=np.int64),
        "fitness": np.arange(n) / n,
        "size": np.ones(n),
        "behaviour": (rng.standard_normal((n, 2)) * (1 + np.arange(n) / 30)[:, None]).astype(
            np.float32
        ),
    }
    cfg = dict(n_task=2, n_cell=n_cell, dim=2, metric=metric, fitness="so")
    whole = GrowingArchive(**cfg)
    expected, steals = [], {}
    for i in range(n):
        t = int(task[i])
        el0, c0 = whole.elites(), whole.centroids(t)
        expected.append(add_rows(whole, rows, i, i + 1)[0])
        el1, c1 = whole.elites(), whole.centroids(t)
        if expected[-1] == NEW_CELL and len(c0) == len(c1) == n_cell:
            unchanged = (c0 == c1).all(axis=1)
            new_elite = el0.solution_id[el0.task == t] != el1.solution_id[el1.task == t]
            if (unchanged & new_elite).any():
                steals[i] = el1  # this growth stole the elite of another cell
    assert len(steals) >= 2
    for cut, elites_after in steals.items():
        first = GrowingArchive(**cfg)
        head = add_rows(first, rows, 0, cut)
        resumed = GrowingArchive(**cfg)
        resumed.load_state(first.state())
        at_cut = add_rows(resumed, rows, cut, cut + 1)
        np.testing.assert_array_equal(resumed.elites().solution_id, elites_after.solution_id)
        got = np.concatenate([head, at_cut, add_rows(resumed, rows, cut + 1)])
        np.testing.assert_array_equal(got, expected)
        assert_same_elites(whole, resumed)


# ------------------------------------------------- euclidean nearest centroid (issue #16)
# v and two centroids far from the origin, 0.0140 and 0.0100 from v: the |a|² + |b|² - 2ab
# expansion loses them: all float32, both 0 (a naive argmin takes the wrong one, 0); with the
# norms in float64 and the dot product in float32 (what the archives compute), centroid 0 is
# strictly nearer, by 0.065 in squared distance, more than both squared distances
NEAR_V = np.array([1000.0, 1000.0], np.float32)
NEAR_C = np.array([[1000.014, 1000.0], [1000.0, 1000.01]], np.float32)


def test_near_tie_defeats_a_naive_expansion():
    C, v = NEAR_C, NEAR_V
    naive = (C * C).sum(axis=1) + v @ v - 2 * (C @ v)
    assert naive.tolist() == [0.0, 0.0]
    C64 = C.astype(np.float64)
    q = (C64 * C64).sum(axis=1) + float(v.astype(np.float64) @ v) - 2 * (C @ v)
    assert q[0] < q[1] - 0.06  # the expansion's pick is wrong, far beyond the true gap
    assert distances("euclidean", v[None], C)[0].tolist() == pytest.approx([0.014, 0.010],
                                                                           rel=2e-3)


def test_cvt_nearest_centroid_on_a_near_tie_is_the_precise_one():
    a = make("cvt-data", n_cell=2, fit_size=2)
    a.add([0, 0], [0, 1], [0.0, 0.0], [1.0, 1.0], NEAR_C)  # the centroids are these two rows
    cent = a.centroids()
    right = int(np.flatnonzero((cent == NEAR_C[1]).all(axis=1))[0])
    assert a.add([0], [7], [1.0], [1.0], NEAR_V[None]).tolist() == [IMPROVED]
    el = a.elites()
    assert el.solution_id[el.cell == right].tolist() == [7]


def test_growing_nearest_centroid_on_a_near_tie_is_the_precise_one():
    a = make("growing", n_cell=2)
    a.add([0, 0], [0, 1], [0.0, 0.0], [1.0, 1.0], NEAR_C)
    # d = 0.0100 < dmin = |C0 - C1| = 0.0172: no growth, v improves its nearest cell (1)
    assert a.add([0], [7], [1.0], [1.0], NEAR_V[None]).tolist() == [IMPROVED]
    assert a.elites().solution_id.tolist() == [0, 7]
    precise = distances("euclidean", NEAR_V[None], NEAR_C)[0, 1]
    assert a.state()["elite_centroid_distance"][0, 1] == precise  # the stored value: precise


@pytest.mark.parametrize("kind", ["growing", "cvt-data"])
def test_exact_euclidean_tie_goes_to_the_lowest_index(kind):
    C = np.array([[1000.0, 1000.01], [1000.01, 1000.0]], np.float32)
    d = distances("euclidean", NEAR_V[None], C)[0]
    assert d[0] == d[1]  # a tie in the precise formula
    a = make(kind, n_cell=2, **({"fit_size": 2} if kind == "cvt-data" else {}))
    a.add([0, 0], [0, 1], [0.0, 0.0], [1.0, 1.0], C)
    assert a.add([0], [7], [1.0], [1.0], NEAR_V[None]).tolist() == [IMPROVED]
    el = a.elites()
    assert el.cell[el.solution_id == 7].tolist() == [0]


@settings(PROPS, suppress_health_check=[HealthCheck.too_slow])
@given(
    dim=st.sampled_from([1, 2, 3, 17, 300]),
    n=st.integers(1, 40),
    offset=st.sampled_from([0.0, 1.0, 1e3, 1e6]),
    spread=st.sampled_from([1e-6, 1e-3, 1.0]),
    seed=st.integers(0, 2**31),
)
def test_nearest_is_exactly_argmin_and_min_of_the_precise_distances(dim, n, offset, spread,
                                                                     seed):
    rng = np.random.default_rng(seed)
    v = (offset + rng.standard_normal(dim)).astype(np.float32)
    # rows near v, some duplicated (exact ties) and some mirrored through v (near ties)
    Y = (v + spread * rng.standard_normal((n, dim))).astype(np.float32)
    Y[rng.integers(n, size=n // 3)] = Y[0]
    Y[n // 2:] = np.where(rng.random((n - n // 2, 1)) < 0.5, 2 * v - Y[: n - n // 2],
                          Y[n // 2:])
    rd = RowDistance("euclidean", n, dim)
    r = distances("euclidean", v[None], Y)[0]
    c, d = rd.nearest(Y, v, row_sq_norms(Y))
    assert (c, d) == (int(r.argmin()), r[r.argmin()])
