"""game.studies.binning: the re-binning and Table 2's measures on hand-computed planes."""

import math

import numpy as np
import pytest
from game.studies import (
    grid_table,
    normalise,
    plane_cells,
    rebin_best,
    top_by_fitness,
    union_bounds,
)

# Seven points whose union spans x in [0, 2] and y in [0, 4]; binned at 0.5 (2 x 2 cells,
# cell = i * 2 + j for the x cell i and the y cell j):
#   p0 (0, 0)     -> (0, 0)        cell 0, fitness 3
#   p1 (2, 4)     -> (1, 1)        cell 3 (the upper edge: the last cell), fitness -1
#   p2 (0.5, 3)   -> (0.25, 0.75)  cell 1, fitness 5
#   p3 (0.9, 0.2) -> (0.45, 0.05)  cell 0, fitness 4 (beats p0)
#   p4 (1, 1)     -> (0.5, 0.25)   cell 2 (0.5 starts the second x cell), fitness 2
#   p5 (1.5, 0)   -> (0.75, 0)     cell 2, fitness 2 (a tie with p4: p4, given first, stays)
#   p6 (0.1, 0.1) -> (0.05, 0.025) cell 0, NaN (invalid: takes no part)
POINTS = np.array([[0, 0], [2, 4], [0.5, 3], [0.9, 0.2], [1, 1], [1.5, 0], [0.1, 0.1]])
FITNESS = np.array([3, -1, 5, 4, 2, 2, np.nan])


def test_the_union_bounds_and_the_normalised_plane():
    lo, hi = union_bounds(POINTS[:3], POINTS[3:], np.array([[np.nan, 9.0]]))
    assert lo.tolist() == [0, 0] and hi.tolist() == [2, 4]  # the NaN row is ignored
    xy = normalise(POINTS, lo, hi)
    assert xy[1].tolist() == [1.0, 1.0]
    assert xy[2].tolist() == [0.25, 0.75] and xy[4].tolist() == [0.5, 0.25]
    # an axis without spread maps to 0, never to NaN
    flat = normalise([[1, 5], [3, 5]], *union_bounds([[1, 5], [3, 5]]))
    assert flat.tolist() == [[0, 0], [1, 0]]


def test_the_cells_with_the_upper_edge_in_the_last_cell():
    lo, hi = union_bounds(POINTS)
    c, n = plane_cells(POINTS, 0.5, lo, hi)
    assert n == 4
    assert c.tolist() == [0, 3, 1, 0, 2, 2, 0]
    # bin 0.1: (1, 1) is cell 9 * 10 + 9 = 99, the last of 100, not outside the grid
    c, n = plane_cells([[0.1, 0.1], [0.7, 0.7], [0.4, 0.1]], 0.1, [0.1, 0.1], [0.7, 0.7])
    assert n == 100 and c.tolist() == [0, 99, 50]  # (0.4 - 0.1) / 0.6 = 0.5 -> x cell 5


def test_rebin_best_keeps_the_fittest_of_each_cell_and_the_first_of_a_tie():
    lo, hi = union_bounds(POINTS)
    # cell 0: p3 (4 > 3), cell 1: p2, cell 2: p4 (the tie with p5), cell 3: p1
    assert rebin_best(POINTS, FITNESS, 0.5, lo, hi).tolist() == [3, 2, 4, 1]
    # the tie goes to whichever is given first: with p5 before p4, p5 stays
    order = [0, 1, 2, 3, 5, 4, 6]
    kept = rebin_best(POINTS[order], FITNESS[order], 0.5, lo, hi)
    assert [order[i] for i in kept] == [3, 2, 5, 1]
    with pytest.raises(ValueError):
        rebin_best(POINTS, FITNESS[:3], 0.5, lo, hi)


def test_grid_table_on_a_hand_computed_case():
    lo, hi = union_bounds(POINTS)
    t = grid_table(POINTS, FITNESS, 0.5, lo, hi)
    # 4 cells filled of 4; QD = (4 + 5 + 2 - 1) / 4 = 2.5; best 5
    assert (t.filled, t.cells) == (4, 4)
    assert t.coverage == 1.0 and t.qd_score == pytest.approx(2.5) and t.best == 5.0


def test_table_2s_bin_of_0_05_has_400_cells_and_a_qd_score_of_the_cell_maxima_x_0_0025():
    # two sets normalised over their union [0, 1]^2
    a = np.array([[0.0, 0.0], [0.02, 0.04], [0.5, 0.5]])  # cells (0,0), (0,0), (10,10)
    fa = np.array([10.0, 12.0, -4.0])
    b = np.array([[1.0, 1.0]])  # the upper corner: cell (19, 19), the last of 400
    fb = np.array([20.0])
    lo, hi = union_bounds(a, b)
    ta = grid_table(a, fa, 0.05, lo, hi)
    # cells (0,0) best 12 and (10,10) best -4: coverage 2/400, QD (12 - 4) x 0.0025 = 0.02
    assert (ta.filled, ta.cells) == (2, 400)
    assert ta.coverage == pytest.approx(0.005) and ta.qd_score == pytest.approx(0.02)
    assert ta.best == 12.0
    tb = grid_table(b, fb, 0.05, lo, hi)
    assert tb.filled == 1 and tb.qd_score == pytest.approx(0.05) and tb.best == 20.0
    assert plane_cells(b, 0.05, lo, hi)[0].tolist() == [399]


def test_empty_sets_and_all_invalid_points():
    lo, hi = union_bounds()
    assert lo.tolist() == [0, 0] and hi.tolist() == [1, 1]
    t = grid_table(np.zeros((0, 2)), [], 0.1, lo, hi)
    assert (t.coverage, t.qd_score, t.filled, t.cells) == (0.0, 0.0, 0, 100)
    assert math.isnan(t.best)
    t = grid_table([[0.2, 0.2]], [np.nan], 0.1, lo, hi)
    assert t.filled == 0 and math.isnan(t.best)
    with pytest.raises(ValueError):
        plane_cells([[0, 0]], 0.0, lo, hi)


def test_top_by_fitness_best_first_ties_in_the_given_order():
    # of the re-binned [3, 2, 4, 1] (fitness 4, 5, 2, -1) the best two are p2 then p3
    assert top_by_fitness([3, 2, 4, 1], FITNESS, 2) == [2, 3]
    # p4 and p5 tie at 2: the order given decides; NaN (p6) is never picked
    assert top_by_fitness([5, 4, 6], FITNESS, 3) == [5, 4]
    assert top_by_fitness([4, 5], FITNESS, 0) == []
