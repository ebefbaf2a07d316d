"""The scheduled springs' linear programme (caudal.drive.lp) through SciPy's HiGHS binding
against the same programme through scipy.optimize.linprog, and against its optimality."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from caudal.drive import lp
from caudal.errors import CaudalError


def _programme(n: int = 64, seed: int = 3) -> tuple[lp.Epigraph, lp.Epigraph]:
    rng = np.random.default_rng(seed)
    work = lp.Epigraph(rng.normal(size=n), rng.normal(size=n), rng.normal(size=n))
    tuning = lp.Epigraph(rng.normal(size=n), rng.normal(size=n))
    return work, tuning


@pytest.mark.parametrize("charged", [False, True])
def test_the_binding_and_linprog_give_the_same_answer(charged: bool,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    if lp._CORE is None:
        pytest.skip("this SciPy has no HiGHS binding: linprog is the only route")
    work, tuning = _programme()
    bounds = [(-2.0, 2.0)] * work.this.size
    fast = lp.least_positive_work(work, tuning if charged else None, bounds, "test")
    monkeypatch.setattr(lp, "_CORE", None)
    slow = lp.least_positive_work(work, tuning if charged else None, bounds, "test")
    assert np.array_equal(fast.schedule, slow.schedule)
    assert fast.objective == slow.objective


def test_the_optimum_is_the_least_charged_work() -> None:
    """A schedule's charged work evaluated directly equals the optimum, and no feasible
    perturbation of it does better (the programme is solved, not just answered)."""
    work, _ = _programme(n=32, seed=5)
    bounds = [(-1.0, 1.0)] * work.this.size
    sol = lp.least_positive_work(work, None, bounds, "test")

    def charged(s: np.ndarray) -> float:
        offset = work.offset if work.offset is not None else 0.0
        return float(np.sum(np.maximum(work.this * s + work.next * np.roll(s, -1) - offset,
                                       0.0)))

    assert charged(sol.schedule) == pytest.approx(sol.objective, rel=1e-9, abs=1e-12)
    rng = np.random.default_rng(0)
    for _ in range(200):
        trial = np.clip(sol.schedule + 0.05 * rng.normal(size=sol.schedule.size), -1.0, 1.0)
        assert charged(trial) >= sol.objective - 1e-9
    # the same programme written densely for linprog
    n = work.this.size
    a = np.zeros((n, 2 * n))
    a[np.arange(n), np.arange(n)] = work.this
    a[np.arange(n), (np.arange(n) + 1) % n] += work.next
    a[np.arange(n), n + np.arange(n)] = -1.0
    ref = linprog(np.r_[np.zeros(n), np.ones(n)], A_ub=a, b_ub=work.offset,
                  bounds=bounds + [(0.0, None)] * n, method="highs")
    assert sol.objective == pytest.approx(ref.fun, rel=1e-9, abs=1e-12)



def test_a_programme_without_solution_is_refused() -> None:
    work, _ = _programme(n=8)
    with pytest.raises(CaudalError, match="test linear programme failed"):
        lp.least_positive_work(work, None, [(1.0, -1.0)] * 8, "test")
