"""Benchmark: GrowingArchive inserts against a baseline that recomputes all pairwise distances.

    python benchmarks/archive.py [--quick]
    python benchmarks/archive.py --cvt [--quick]   # CVT, euclidean, beside pyribs (issue #16)

For n_cell in (25, 100, 1000) and dim in (2, 2560), cosine, float32, one task: fill the archive
with random behaviours (untimed), then time inserts of further random behaviours (Gaussian, so
that growth is frequent at first, at high dimension almost every insert grows the archive) with
random fitness. ``us/insert`` adds them in batches of 64 (as the core does), ``B=1`` one row per
``add`` call (validation overhead included). The baseline is the straightforward implementation of
Algorithm 3 that the paper's O(n_cell²) statement describes: at each insert it recomputes all
centroid-centroid distances and, on growth, all elite-centroid distances (hole repair), with the
same :func:`game.archives.distances`. Both run in this process on the same inputs from the same
filled state; the ratio compares them on the same inserts (the first ``base n`` of the stream), and
``agree`` says whether both returned the same statuses there. ``floor`` is the time of the one
product no insert can avoid (b against all centroids, float32 matrix-vector, memory-bound at
n_cell 1000 x dim 2560 = 10 MB). Times are medians of repeats, on one BLAS thread (the targets,
for dim 2560, are per core).

``--cvt``: the CVT archive (``cvt``, its uniform K-means centroids) with 1,000 cells at dim 2560
under euclidean, side by side in this process on the same centroids and the same uniform
behaviours of [0, 1)^dim, batches of 64: ours (nearest centroid through BLAS, the few rows within
the expansion's rounding bound recomputed from the differences), today's formula (every distance
from the differences, the archive as it was before issue #16) and pyribs' ``CVTArchive`` (its
default scipy k-d tree, and brute force), if ``ribs`` is installed (skipped with a note otherwise).
``agree`` compares the cells chosen with today's formula's, row by row; ``cand`` is the median
number of centroids recomputed exactly per insert.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
from threadpoolctl import threadpool_limits  # noqa: E402

try:
    from game.archives import (
        IMPROVED,
        NEW_CELL,
        REJECTED,
        CVTArchive,
        GrowingArchive,
        distances,
    )
except ImportError:  # running from a checkout without game-core installed
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "core" / "src"))
    from game.archives import (
        IMPROVED,
        NEW_CELL,
        REJECTED,
        CVTArchive,
        GrowingArchive,
        distances,
    )

METRIC = "cosine"
BATCH = 64


class BaselineGrowing:
    """One task of Algorithm 3, recomputing every distance it needs at each insert."""

    def __init__(self, archive: GrowingArchive):
        """Start from the (full) state of task 0 of a fast archive."""
        self.n = archive.n_cell
        el = archive.elites()
        self.C = archive.centroids(0).copy()
        self.E = el.behaviour.copy()
        self.efit = el.fitness.copy()
        self.esid = el.solution_id.copy()
        st = archive.state()
        self.bsid = st["backup_solution_id"][0].copy()
        self.bfit = st["backup_fitness"][0].copy()

    def insert(self, sid: int, f: float, b: np.ndarray) -> int:
        C = self.C
        D = distances(METRIC, C, C)  # all pairs: O(n_cell² · dim)
        np.fill_diagonal(D, np.inf)
        dmin = D.min()
        r = distances(METRIC, b[None], C)[0]
        c = int(r.argmin())
        if r[c] > dmin:
            j, k = divmod(int(D.argmin()), self.n)  # row-major: the lexicographically first pair
            dj = np.delete(D[j], k).min()
            dk = np.delete(D[k], j).min()
            s = k if dk < dj else j
            C[s] = b
            # hole repair: every elite against every centroid, O(n_cell² · dim)
            DE = distances(METRIC, self.E, C)
            own = DE[np.arange(self.n), np.arange(self.n)]
            stolen = np.flatnonzero(DE[:, s] < own)
            stolen = stolen[stolen != s]
            self.E[stolen] = C[stolen]
            self.efit[stolen] = self.bfit[stolen]
            self.esid[stolen] = self.bsid[stolen]
            self.E[s] = b
            self.efit[s] = self.bfit[s] = f
            self.esid[s] = self.bsid[s] = sid
            return NEW_CELL
        if f > self.efit[c]:
            self.E[c] = b
            self.efit[c] = f
            self.esid[c] = sid
            return IMPROVED
        return REJECTED


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def run_case(n_cell: int, dim: int, n_fast: int, n_base: int, repeats: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    fill = rng.standard_normal((n_cell, dim)).astype(np.float32)
    beh = rng.standard_normal((n_fast, dim)).astype(np.float32)
    fit = rng.random(n_fast)
    sid = np.arange(n_cell, n_cell + n_fast, dtype=np.int64)
    zeros, ones = np.zeros(n_fast, np.int64), np.ones(n_fast)

    def fresh() -> GrowingArchive:
        return GrowingArchive(n_task=1, n_cell=n_cell, dim=dim, metric=METRIC, fitness="so")

    full = fresh()
    full.add(np.zeros(n_cell, np.int64), np.arange(n_cell), rng.random(n_cell), np.ones(n_cell),
             fill)
    s0 = full.state()
    a = fresh()

    def fast(lo: int, hi: int, batch: int):
        def go():
            for i in range(lo, hi, batch):
                j = min(i + batch, hi)
                a.add(zeros[i:j], sid[i:j], fit[i:j], ones[i:j], beh[i:j])
        return go

    def timed_fast(lo, hi, batch, reps):
        times = []
        for _ in range(reps):
            a.load_state(s0)
            t0 = time.perf_counter()
            fast(lo, hi, batch)()
            times.append(time.perf_counter() - t0)
        return statistics.median(times) / (hi - lo)

    t_fast = timed_fast(0, n_fast, BATCH, repeats)
    t_one = timed_fast(0, n_fast, 1, repeats)
    a.load_state(s0)
    status = a.add(zeros, sid, fit, ones, beh)
    grow = float(np.mean(status == NEW_CELL))
    t_fast_head = timed_fast(0, n_base, BATCH, max(repeats, 5))
    # the floor: the one product an insert cannot avoid, b against all centroids
    C = full.centroids(0)
    C /= np.linalg.norm(C, axis=1, keepdims=True)
    u = beh[0] / np.linalg.norm(beh[0])
    out = np.empty(n_cell, np.float32)
    t_floor = median_time(lambda: [np.dot(C, u, out=out) for _ in range(50)], repeats) / 50

    base_times, base_status = [], None
    for _ in range(max(1, repeats // 2) if n_base < 10 else repeats):
        base = BaselineGrowing(full)
        t0 = time.perf_counter()
        got = [base.insert(int(sid[i]), float(fit[i]), beh[i]) for i in range(n_base)]
        base_times.append((time.perf_counter() - t0) / n_base)
        base_status = got
    t_base = statistics.median(base_times)
    agree = base_status == status[:n_base].tolist()
    return {
        "n_cell": n_cell, "dim": dim, "fast": t_fast, "one": t_one, "grow": grow,
        "n_fast": n_fast, "n_base": n_base, "base": t_base, "head": t_fast_head, "floor": t_floor,
        "ratio": t_base / t_fast_head, "agree": agree,
    }


def target(row) -> str:
    """The targets are for dim 2560 (cosine, float32, one core)."""
    if row["dim"] != 2560:
        return "-"
    if row["n_cell"] <= 100:
        ok = row["fast"] <= 50e-6
    else:
        ok = row["fast"] <= 0.5e-3 and row["ratio"] >= 100
    return "met" if ok else "MISSED"


def _todays_nearest(archive: CVTArchive) -> None:
    """Make ``archive`` find the nearest centroid as before issue #16: all distances, argmin."""
    rd = archive._dist

    def nearest(Y, v, y_sq):
        r = rd(Y, v)
        c = int(r.argmin())
        return c, r[c]

    rd.nearest = nearest


def run_cvt(n_cell: int, dim: int, n: int, repeats: int, seed: int = 0) -> int:
    """Ours, today's formula and pyribs on the same CVT inserts; prints one line each."""
    try:
        from ribs.archives import CVTArchive as RibsCVT
    except ImportError:
        RibsCVT = None
    t0 = time.perf_counter()
    ours = CVTArchive(n_task=1, n_cell=n_cell, dim=dim, metric="euclidean", fitness="so",
                      seed=seed)
    print(f"cvt, euclidean, n_cell {n_cell}, dim {dim}: centroids in "
          f"{time.perf_counter() - t0:.1f} s; {n} inserts in batches of {BATCH}, "
          f"median of {repeats}")
    today = CVTArchive(n_task=1, n_cell=n_cell, dim=dim, metric="euclidean", fitness="so",
                       seed=seed)
    _todays_nearest(today)
    cent = ours.centroids()
    rng = np.random.default_rng(seed + 1)
    beh = rng.random((n, dim), dtype=np.float32)
    fit = rng.random(n)
    sid = np.arange(n, dtype=np.int64)
    zeros, ones = np.zeros(n, np.int64), np.ones(n)
    s0 = ours.state()

    def timed(add, reset) -> float:
        times = []
        for _ in range(repeats):
            reset()
            t1 = time.perf_counter()
            for i in range(0, n, BATCH):
                add(slice(i, min(i + BATCH, n)))
            times.append(time.perf_counter() - t1)
        return statistics.median(times) / n

    def add_ours(a):
        def go(sl):
            a.add(zeros[sl], sid[sl], fit[sl], ones[sl], beh[sl])
        return go

    rows = []
    for name, a in (("ours", ours), ("today's formula", today)):
        cand = []
        rd = a._dist
        inner = rd.nearest

        def counting(Y, v, y_sq, inner=inner, rd=rd, cand=cand):
            out = inner(Y, v, y_sq)
            cand.append(rd.candidates)
            return out

        rd.nearest = counting
        a.load_state(s0)
        a.add(zeros, sid, fit, ones, beh)
        cells = a.elites().cell.tolist()
        rd.nearest = inner
        rows.append((name, timed(add_ours(a), lambda a=a: a.load_state(s0)), cells,
                     f"{statistics.median(cand):.0f}" if a is ours else "all"))
    ribs_rows = []
    if RibsCVT is None:
        print("  pyribs: skipped (ribs is not installed: pip install ribs)")
    else:
        for nn in ("scipy_kd_tree", "brute_force"):
            def fresh(nn=nn):
                return RibsCVT(solution_dim=1, centroids=cent, ranges=[(0.0, 1.0)] * dim,
                               nearest_neighbors=nn, dtype=np.float32)
            r = fresh()
            r.add(np.zeros((n, 1)), fit, beh)
            ribs_cells = sorted(r.data("index").tolist())

            def go(sl, r=r):
                r.add(np.zeros((sl.stop - sl.start, 1)), fit[sl], beh[sl])
            ribs_rows.append((f"pyribs {nn}", timed(go, r.clear), ribs_cells))
    ref = rows[1][2]
    print(f"  {'':<22} {'ms/insert':>9} {'inserts/s':>9} {'cand':>5} {'agree':>5}")
    for name, t, cells, c in rows:
        print(f"  {name:<22} {t * 1e3:>9.3f} {1 / t:>9.0f} {c:>5} "
              f"{'yes' if cells == ref else 'NO':>5}")
    for name, t, cells in ribs_rows:
        print(f"  {name:<22} {t * 1e3:>9.3f} {1 / t:>9.0f} {'-':>5} "
              f"{'yes' if cells == sorted(ref) else 'NO':>5}")
    if ribs_rows:
        best = min(t for _, t, _ in ribs_rows)
        print(f"  ours vs pyribs (its faster mode): {best / rows[0][1]:.2f}x; vs today's "
              f"formula: {rows[1][1] / rows[0][1]:.2f}x (target: >= 2x pyribs)")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer inserts and repeats (~20 s)")
    parser.add_argument("--cvt", action="store_true",
                        help="the CVT archive under euclidean beside pyribs (issue #16)")
    args = parser.parse_args(argv)
    q = args.quick
    if args.cvt:
        with threadpool_limits(1):
            return run_cvt(1000, 2560, 640 if q else 1920, 3 if q else 7)
    # (n_cell, dim): (timed fast inserts, timed baseline inserts)
    plan = {
        (25, 2): (2000, 300), (100, 2): (2000, 100), (1000, 2): (2000, 10 if q else 20),
        (25, 2560): (1000 if q else 2000, 100 if q else 200),
        (100, 2560): (500 if q else 1000, 20 if q else 40),
        (1000, 2560): (100 if q else 300, 1 if q else 3),
    }
    repeats = 3 if q else 7
    print("targets (dim 2560, cosine, one core): <= 50 us/insert at n_cell <= 100, "
          "<= 0.5 ms at n_cell 1000; >= 100x the baseline at n_cell 1000")
    header = (f"{'n_cell':>6} {'dim':>5} {'inserts/s':>10} {'us/insert':>10} {'B=1 us':>8} "
              f"{'floor us':>8} {'grow%':>6} {'base us':>11} {'base n':>6} {'ratio':>8} "
              f"{'agree':>5} {'target':>7}")
    print(header)
    print("-" * len(header))
    t_all = time.perf_counter()
    with threadpool_limits(1):
        for (n_cell, dim), (n_fast, n_base) in plan.items():
            r = run_case(n_cell, dim, n_fast, n_base, repeats)
            print(f"{n_cell:>6} {dim:>5} {1 / r['fast']:>10.0f} {r['fast'] * 1e6:>10.1f} "
                  f"{r['one'] * 1e6:>8.1f} {r['floor'] * 1e6:>8.1f} {100 * r['grow']:>6.1f} "
                  f"{r['base'] * 1e6:>11.0f} "
                  f"{n_base:>6} {r['ratio']:>7.0f}x {'yes' if r['agree'] else 'NO':>5} "
                  f"{target(r):>7}", flush=True)
    print(f"total {time.perf_counter() - t_all:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
