"""Optimal one-to-one assignment of rows to columns of a cost matrix (mode pairing everywhere).

What it is.  :func:`optimal_assignment` has the contract of ``scipy.optimize.linear_sum_assignment``
(minimal total cost, every row of a matrix with no more rows than columns assigned to its own column).
Pairing modes by shape is almost always unambiguous: each row's cheapest column is a different column.
Then that choice is optimal, because no assignment can cost less than the sum of the row minima, and it is
found in one ``argmin`` (the Hungarian method is not needed, nor ``scipy.optimize``, which takes 0.15-0.3 s
to import: a third of ``locodrive modal``'s start-up).  Only when two rows prefer the same column does it
call ``linear_sum_assignment``.

Who uses it: the pairing of damped roots with conservative modes (:mod:`locodrive.analysis.modal`,
:mod:`locodrive.studies.reduced`), the Campbell tracking (:mod:`locodrive.studies.campbell`), resonance
ownership (:mod:`locodrive.analysis.resonance`) and the calibration's target pairing
(:mod:`locodrive.calibration.pairing`).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray


def optimal_assignment(cost: ArrayLike) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Rows and their assigned columns minimizing the total cost (``linear_sum_assignment``'s contract).

    Parameters
    ----------
    cost : array_like (r, c)
        Finite costs.

    Returns
    -------
    rows, cols : ndarray of int
        ``cost[rows, cols].sum()`` is minimal over all one-to-one assignments; rows ascending.
    """
    cost = np.asarray(cost, dtype=float)
    n_rows, n_cols = cost.shape
    if n_rows == 0 or n_cols == 0:
        return np.zeros(0, dtype=np.intp), np.zeros(0, dtype=np.intp)
    if n_rows <= n_cols and np.all(np.isfinite(cost)):
        cheapest = np.argmin(cost, axis=1)
        if np.unique(cheapest).size == n_rows:  # each row's minimum in its own column: the lower bound
            return np.arange(n_rows, dtype=np.intp), cheapest.astype(np.intp)
    from scipy.optimize import linear_sum_assignment  # slow to import: only when rows compete

    rows, cols = linear_sum_assignment(cost)
    return rows.astype(np.intp), cols.astype(np.intp)
