"""The free-swimming march to its periodic state, the body's mean surge speed extrapolated.

The body's mean forward speed relaxes towards its periodic value with the surge's time constant
(the body's mass over the slope of its net force, many beats for a heavy robot), while the
recoil and the wake settle within a few beats. Marched as it is, the march spends most of its
cycles on the slow surge. Here it runs cycle by cycle, and every :data:`EVERY` cycles, from the
last three cycle means ``m0, m1, m2`` of the surge speed, the mean speed's limit is extrapolated
geometrically (Aitken's step, the surge's own relaxation measured by the ratio ``r`` of the
cycle-to-cycle changes: the secant of the mean net force against the mean speed) and the body is
set at it: its forward velocity is raised by ``du = (m2 - m1) r / (1 - r)`` along its axis, its
past positions moved as if it had swum at that speed (the rates the march differences), and the
whole system's momentum record changed by the body's, its added mass' and the fin's share of it.

The change is a new initial condition, not a change of the equations: the march goes on with
the same equations until the caller's test of the periodic state passes on cycles after the last
change (``docs/theory.md`` section 12), so the periodic state and its test are those of the
plain march.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from caudal.flow import compiled, compiled_free
from caudal.flow import free_body as fb
from caudal.flow.kinematics import Motion
from caudal.flow.march import FlowSettings, Foil

__all__ = ["settle_free_swimming", "EVERY", "SMALLEST", "LARGEST"]

EVERY = 3
"""Cycles between two changes of the mean speed (three cycle means after a change)."""
SMALLEST = 1e-3
"""Least change worth making, relative to the mean speed [-]."""
LARGEST = 0.1
"""Largest change at once, relative to the mean speed [-]."""


def settle_free_swimming(foil: Foil, motion: Motion, settings: FlowSettings, body: fb.FreeBody,
                         steps_per_cycle: int,
                         settled: Callable[[fb.FreeSwimResult], bool],
                         compiled_march: bool = True) -> fb.FreeSwimResult:
    """:func:`caudal.flow.free_body.simulate_free_swimming`, stopped at the first cycle end
    where ``settled`` accepts the march so far (at most ``settings.n_steps``), the mean surge
    speed extrapolated every :data:`EVERY` cycles (module notes).

    ``settled`` is asked only when the last :data:`EVERY` cycles are free of a change and
    Aitken's step from them is below :data:`SMALLEST` (or the means do not relax
    geometrically, which ``settled`` is then left to judge).
    """
    spc = int(steps_per_cycle)
    if spc < 1 or settings.n_steps % spc:
        raise ValueError("the march's steps must be whole cycles of steps_per_cycle")
    mr = fb._start(foil, motion, settings, body)
    fm = (compiled_free.start(mr) if compiled_march and compiled.compilable(foil, settings)
          else None)
    if fm is not None and not compiled_free.march_range(fm, mr, 0, 0):
        fm = None
    if fm is None:
        mr = fb._start(foil, motion, settings, body)
        fb._commit(mr, 0, fb._trial(mr, 0, mr.y[0],
                                     fb._geometry(mr, fb._pose(mr, 0, mr.y[0], mr.v[0]))))
    iterations = np.zeros(settings.n_steps + 1, dtype=np.int64)
    changed = 0
    for end in range(spc, settings.n_steps + 1, spc):
        if fm is not None and not compiled_free.march_range(fm, mr, end - spc + 1, end):
            return settle_free_swimming(foil, motion, settings, body, spc, settled, False)
        if fm is None:
            for i in range(end - spc + 1, end + 1):
                iterations[i] = fb._step(mr, i)
        cycles = end // spc
        if cycles - changed < EVERY:
            continue
        done = fm.iterations if fm is not None else iterations
        du = _extrapolated(mr.v, mr.y, end, spc)
        if end == settings.n_steps or (du is None and settled(_truncated(mr, done, end))):
            return _truncated(mr, done, end)
        if du is not None:
            _set_speed(mr, end, du)
            changed = cycles
    return fb._finish(mr, fm.iterations if fm is not None else iterations)


def _truncated(mr: fb._March, iterations: np.ndarray, end: int) -> fb.FreeSwimResult:
    """The march's result over its first ``end`` steps."""
    keep = slice(0, end + 1)
    return fb._finish(dataclasses.replace(
        mr, time=mr.time[keep], rel=mr.rel[keep], y=mr.y[keep], v=mr.v[keep],
        momentum=mr.momentum[keep], external=mr.external[keep], p_hist=mr.p_hist[keep],
        l_hist=mr.l_hist[keep], shed=mr.shed[keep]), iterations[keep].copy())


def _extrapolated(v: np.ndarray, y: np.ndarray, end: int, spc: int) -> float | None:
    """Aitken's step of the last three cycle means of the surge speed [m/s], or None where the
    means do not relax geometrically or the step is below :data:`SMALLEST`."""
    e = np.exp(-1j * y[end - 3 * spc + 1:end + 1, 2])
    surge = np.real((v[end - 3 * spc + 1:end + 1, 0] + 1j * v[end - 3 * spc + 1:end + 1, 1]) * e)
    m0, m1, m2 = surge.reshape(3, spc).mean(axis=1)
    d1, d2 = m1 - m0, m2 - m1
    if d1 == 0 or not 0 < d2 / d1 < 1:
        return None
    r = d2 / d1
    du = d2 * r / (1 - r)
    if abs(du) < SMALLEST * abs(m2):
        return None
    return float(math.copysign(min(abs(du), LARGEST * abs(m2)), du))


def _set_speed(mr: fb._March, i: int, du: float) -> None:
    """Raise the body's forward speed at step ``i`` by ``du`` [m/s] along its axis: the past
    positions moved back (``k`` steps by ``k dt du``), the velocity at ``i`` raised, and the
    momentum records of steps ``i`` and ``i - 1`` (those the next step differences) changed by
    the body's, its added mass' and the fin's momentum change (module notes)."""
    dt = mr.settings.time_step
    e = complex(math.cos(mr.y[i, 2]), math.sin(mr.y[i, 2])) * du
    before = [_own_momentum(mr, j, mr.v[j]) for j in (i - 1, i)]
    for k in range(1, min(i, 5) + 1):
        mr.y[i - k, 0] -= k * dt * e.real
        mr.y[i - k, 1] -= k * dt * e.imag
    mr.v[i, 0] += e.real
    mr.v[i, 1] += e.imag
    raised = mr.v[i - 1].copy()
    raised[:2] += (e.real, e.imag)
    for j, v, old in ((i - 1, raised, before[0]), (i, mr.v[i], before[1])):
        mr.momentum[j] += _own_momentum(mr, j, v) - old


def _own_momentum(mr: fb._March, j: int, v: np.ndarray) -> np.ndarray:
    """The body's, its added mass' and the fin's own momentum at step ``j`` moving at ``v``,
    with the water impulse's moment arm about the origin (its pivot's position)."""
    pose = fb._pose(mr, j, mr.y[j], v)
    s = mr.body.span
    p_water = mr.p_hist[j] - mr.p_offset
    arm = np.array([0.0, 0.0, s * (pose.pivot.conjugate() * p_water).imag])
    return fb._body_momentum(mr.body, mr.y[j], v) + fb._fin_momentum(mr.body.fin, s, pose) + arm
