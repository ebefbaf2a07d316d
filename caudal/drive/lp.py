"""The one linear programme of the scheduled springs: least charged positive work over a cycle.

Both schedules (a series compliance, :mod:`caudal.drive.optimal`; a parallel stiffness,
:mod:`caudal.drive.parallel`) have the same form on a closed cycle grid of ``n`` intervals: a
periodic schedule ``s_0 .. s_{n-1}`` (``s_n = s_0``) whose interval works are affine in the
schedule values at the two ends of the interval. The positive part of each interval's work is
an epigraph variable ``p_j``, and so, when the tuning mechanism is charged, is the positive part
of its work ``q_j``:

    minimise   sum_j p_j (+ sum_j q_j)
    subject to a_j s_j + b_j s_{j+1} - p_j <= r_j,
               c_j s_j + d_j s_{j+1} - q_j <= 0,     p, q >= 0,   bounds on s.

It is solved with HiGHS, the solver behind :func:`scipy.optimize.linprog` (``method="highs"``),
called through SciPy's own HiGHS binding without linprog's input checks and conversions: the
same solver, options and answer to the last bit (``tests/test_drive_lp.py``), at about two
thirds of the time on the default case's four programmes. Where that binding is missing (another
SciPy), :func:`~scipy.optimize.linprog` is called.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, cast

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linprog
from scipy.sparse import coo_array, csc_array

from caudal.errors import CaudalError

__all__ = ["Epigraph", "Solution", "least_positive_work"]

FloatArray = NDArray[np.float64]
Bounds = Sequence[tuple[float | None, float | None]]


@dataclass(frozen=True)
class Epigraph:
    """Interval works ``this[j] s_j + next[j] s_{j+1}`` (minus ``offset[j]``) of one cycle.

    Attributes
    ----------
    this, next : ndarray, shape (n,)
        Coefficients of the schedule value at the start and at the end of interval j.
    offset : ndarray, shape (n,) or None
        ``r_j``: the schedule-independent part, moved to the right-hand side (None: zero).
    """

    this: FloatArray
    next: FloatArray
    offset: FloatArray | None = None


@dataclass(frozen=True)
class Solution:
    """The optimal schedule ``s_0 .. s_{n-1}`` (scaled as given), the objective and HiGHS's
    message."""

    schedule: FloatArray
    objective: float
    message: str


def _rows(part: Epigraph, first_row: int, slack_column: int, n: int) -> tuple[list[Any], ...]:
    j = np.arange(n)
    rows = [first_row + j] * 3
    cols = [j, (j + 1) % n, slack_column + j]
    return rows, cols, [part.this, part.next, -np.ones(n)]


def least_positive_work(work: Epigraph, tuning: Epigraph | None, bounds: Bounds,
                        what: str) -> Solution:
    """Solve the programme of the module notes.

    Parameters
    ----------
    work : Epigraph
        The actuator's interval works (with their offset ``r_j``).
    tuning : Epigraph or None
        The tuning mechanism's interval works when they are charged, else None.
    bounds : sequence of (low, high)
        Bounds of each schedule value (None: unbounded).
    what : str
        Names the programme in the error message.

    Raises
    ------
    caudal.errors.CaudalError
        If HiGHS does not report an optimal solution.
    """
    n = work.this.size
    parts = [work] + ([tuning] if tuning is not None else [])
    rows, cols, vals = [], [], []
    for k, part in enumerate(parts):
        r, c, v = _rows(part, k * n, (k + 1) * n, n)
        rows += r
        cols += c
        vals += v
    shape = (len(parts) * n, (len(parts) + 1) * n)
    matrix = csc_array(coo_array((np.concatenate(vals),
                                  (np.concatenate(rows), np.concatenate(cols))), shape=shape))
    offset = work.offset if work.offset is not None else np.zeros(n)
    rhs = np.concatenate([offset] + [np.zeros(n)] * (len(parts) - 1))
    cost = np.concatenate([np.zeros(n), np.ones(len(parts) * n)])
    all_bounds = list(bounds) + [(0.0, None)] * (len(parts) * n)
    found = _highs(cost, matrix, rhs, all_bounds) if _CORE else None
    if found is None:
        # scipy-stubs do not list sparse A_ub, which linprog accepts
        result = linprog(cost, A_ub=cast(Any, matrix), b_ub=rhs, bounds=all_bounds,
                         method="highs")
        if result.status != 0 or result.x is None or result.fun is None:
            raise CaudalError(f"{what} linear programme failed: {result.message}")
        found = (np.asarray(result.x), float(result.fun), str(result.message))
    x, objective, message = found
    if x is None:
        raise CaudalError(f"{what} linear programme failed: {message}")
    return Solution(np.asarray(x[:n]), objective, message)


def _highs_core() -> Any:
    """SciPy's HiGHS binding (the module :func:`scipy.optimize.linprog` calls), or None."""
    try:
        from scipy.optimize._highspy import _core  # type: ignore[import-not-found]
    except ImportError:
        return None
    needed = ("HighsLp", "_Highs", "HighsOptions", "MatrixFormat", "HighsModelStatus",
              "HighsStatus", "kHighsInf", "simplex_constants")
    return _core if all(hasattr(_core, name) for name in needed) else None


_CORE = _highs_core()


def _highs(cost: FloatArray, matrix: csc_array, rhs: FloatArray, bounds: Bounds
           ) -> tuple[FloatArray | None, float, str] | None:
    """``min cost x`` subject to ``matrix x <= rhs`` and ``bounds``, solved by HiGHS with
    linprog's default options (presolve on, silent) through SciPy's binding: (x or None when not
    optimal, objective, status message); None when the binding refuses the model (the caller then
    calls linprog)."""
    core = _CORE
    lp = core.HighsLp()
    n_rows, n_cols = matrix.shape
    lp.num_col_ = n_cols
    lp.num_row_ = n_rows
    lp.a_matrix_.num_col_ = n_cols
    lp.a_matrix_.num_row_ = n_rows
    lp.a_matrix_.format_ = core.MatrixFormat.kColwise
    lp.a_matrix_.start_ = matrix.indptr
    lp.a_matrix_.index_ = matrix.indices
    lp.a_matrix_.value_ = matrix.data
    lp.col_cost_ = cost
    inf = core.kHighsInf  # linprog's infinite bounds
    lp.col_lower_ = np.array([-inf if lo is None else lo for lo, _ in bounds], dtype=float)
    lp.col_upper_ = np.array([inf if hi is None else hi for _, hi in bounds], dtype=float)
    lp.row_lower_ = np.full(n_rows, -inf)
    lp.row_upper_ = np.asarray(rhs, dtype=float)
    highs = core._Highs()
    options = core.HighsOptions()  # linprog's: silent, dual simplex after presolve
    options.log_to_console = False
    options.output_flag = False
    options.simplex_strategy = core.simplex_constants.SimplexStrategy.kSimplexStrategyDual
    if highs.passOptions(options) == core.HighsStatus.kError or \
            highs.passModel(lp) == core.HighsStatus.kError:
        return None
    if highs.run() == core.HighsStatus.kError:
        return None
    status = highs.getModelStatus()
    message = f"HiGHS: {highs.modelStatusToString(status)}"
    if status != core.HighsModelStatus.kOptimal:
        return None, float("nan"), message
    objective = float(highs.getInfo().objective_function_value)
    return np.array(highs.getSolution().col_value), objective, message
