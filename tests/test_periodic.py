"""The periodic stop (caudal.flow.periodic, numerics.periodic_tolerance): what a stopped run
holds, against runs of fixed length."""

from __future__ import annotations

import numpy as np
import pytest

from caudal.config.paper import paper_case
from caudal.flow.periodic import PeriodicStop
from caudal.simulation import simulate


@pytest.mark.parametrize("span", [None, 0.15])
def test_a_stopped_run_is_the_start_of_a_longer_one(span: float | None) -> None:
    """A run that stopped after k cycles holds exactly the first k cycles of the fixed run (the
    same march, cut): loads equal to the last bit, snapshots of its own last cycle."""
    extra = {} if span is None else {"foil.span": span}
    stopped = simulate(paper_case(0.2, extra | {"numerics.steps_per_cycle": 64}))
    k = stopped.summary()["numerics"]["cycles_run"]
    assert 3 <= k < 6 and k == int(k)
    fixed = simulate(paper_case(0.2, extra | {"numerics.steps_per_cycle": 64,
                                              "numerics.cycles": int(k),
                                              "numerics.periodic_tolerance": 0.0}))
    n = stopped.flow.time.size
    assert fixed.flow.time.size == n
    for name in ("force_x", "force_y", "moment"):
        assert np.array_equal(getattr(stopped.flow, name)[:-1], getattr(fixed.flow, name)[:-1])
    period = 1.0 / stopped.case.motion.frequency  # type: ignore[union-attr]
    times = [s.time for s in stopped.flow.snapshots]
    assert times and min(times) >= stopped.flow.time[-1] - period * (1 + 1e-9)


@pytest.mark.parametrize("st_te", [0.2, 0.4])
def test_the_default_tolerance_keeps_the_six_cycle_result(st_te: float) -> None:
    """C_T, C_P and efficiency within 0.2 % of the 6 fixed cycles (the key's promise).

    At St_TE = 0.2 the run stops at cycle 4 on either march. At 0.4 the fifth cycle's change
    is within a few 1e-4 of the tolerance, so whether the run stops there or runs all six is
    decided by round-off (the Python march stops at 5, the compiled one at 6); the promise
    holds either way."""
    stopped = simulate(paper_case(st_te)).summary()
    fixed = simulate(paper_case(st_te, {"numerics.periodic_tolerance": 0.0})).summary()
    assert fixed["numerics"]["cycles_run"] == 6
    assert stopped["numerics"]["cycles_run"] < 6 if st_te == 0.2 else \
        stopped["numerics"]["cycles_run"] <= 6
    for q in ("C_T", "C_P", "efficiency"):
        assert stopped[q] == pytest.approx(fixed[q], rel=2e-3)


def test_the_rule() -> None:
    """It may stop only at cycle ends from min_cycles on, and only once both means have
    settled: a steady record stops at min_cycles, one whose thrust keeps drifting never."""
    spc, speed = 8, 0.5
    stop = PeriodicStop(spc, 1e-3, 3, speed)
    n = 6 * spc
    time = np.arange(n + 1) * 0.1
    hv = np.cos(2 * np.pi * time / (spc * 0.1))  # sway velocity; Y = -hv: power hv^2 > 0
    impulse = np.cumsum(hv) * 0.1 * 1j  # dp/dt = i hv: Y = -hv, X = 0
    zero = np.zeros(n + 1)
    pivot = np.full(n + 1, speed + 0j)
    ends = [i for i in range(n + 1) if stop.done(i, time, impulse, zero, pivot, hv, zero)]
    assert ends and ends[0] == 3 * spc and all(i % spc == 0 for i in ends)
    drifting = impulse - 0.05 * time**2  # X = 0.1 t: the mean thrust grows every cycle
    assert not any(stop.done(i, time, drifting, zero, pivot, hv, zero) for i in range(n + 1))
    with pytest.raises(ValueError):
        PeriodicStop(spc, 0.0, 3, speed)
    with pytest.raises(ValueError):
        PeriodicStop(spc, 1e-3, 1, speed)
