"""The shortcut of :func:`locodrive.assignment.optimal_assignment` against the Hungarian method.

Reference: ``scipy.optimize.linear_sum_assignment`` (Crouse 2016, shortest augmenting paths); the two
must give the same minimal total cost on every matrix, whichever branch the shortcut takes.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linear_sum_assignment

from locodrive.assignment import optimal_assignment


def _total(cost, rows, cols):
    assert np.unique(cols).size == cols.size  # one-to-one
    return float(cost[rows, cols].sum())


@pytest.mark.parametrize("shape", [(6, 6), (5, 9), (40, 40), (12, 30)])
def test_minimal_total_cost_as_the_hungarian_method(shape):
    rng = np.random.default_rng(7)
    for _ in range(200):
        cost = rng.random(shape)
        if rng.random() < 0.5:  # mode pairing: a dominant diagonal, the shortcut's case
            cost[np.arange(shape[0]), rng.permutation(shape[1])[: shape[0]]] -= 1.0
        rows, cols = optimal_assignment(cost)
        ref_rows, ref_cols = linear_sum_assignment(cost)
        assert rows.tolist() == list(range(shape[0]))
        assert _total(cost, rows, cols) == pytest.approx(_total(cost, ref_rows, ref_cols), abs=1e-12)


def test_competing_rows_are_resolved_optimally():
    # both rows prefer column 0; the optimum gives it to row 1 (cost 0.1 + 0.2 < 0.0 + 0.9)
    cost = np.array([[0.0, 0.1, 5.0], [0.2, 0.9, 5.0]])
    _, cols = optimal_assignment(cost)
    assert cols.tolist() == [1, 0]


def test_more_rows_than_columns_and_empty():
    cost = np.array([[1.0], [0.0], [2.0]])
    rows, cols = optimal_assignment(cost)
    assert rows.tolist() == [1]
    assert cols.tolist() == [0]
    rows, cols = optimal_assignment(np.zeros((0, 3)))
    assert rows.size == cols.size == 0
