"""The foil moved by its drive: coupled foil-spring-water time marching of free joints.

A joint (sway h or yaw theta) in mode *free* is not prescribed: its coordinate obeys the foil's
equation of motion (the inertia of the founding paper's Eqs. 12-17, 20-21) under the water's load,
a parallel spring ``k`` and damper ``c`` to the body, and a series spring ``k_s`` to an actuator
whose position ``x_a(t)`` is prescribed:

    F_i(h, theta) = Y + F_a,    F_a = -k h - c hdot + k_s (h_a - h)                (sway)
    M_i(h, theta) = M + M_a,    M_a = -k theta - c thetadot + k_s (theta_a - theta)  (yaw)

The water's added mass is about ten times the foil's own (``rho pi c^2/4`` against ``m``), so an
explicit, loosely coupled scheme is unstable.  Here the coupling is strong (monolithic): each step
solves the joint equations *together with* the flow's load at the same instant, by Newton
iteration to a tolerance of ``1e-9`` (chord or rad) on the free coordinates.  The unknowns are
the free coordinates at the new step; their velocity and acceleration follow by second-order
backward differences (BDF2), and so does the fluid load from the impulse history, ``Y = -dP/dt``,
``M = -dL_p/dt - Im(conj(V_p) P)`` (``docs/theory.md`` section 7).  Every residual evaluation
takes the body's velocity exactly: the Kutta strength of the newly shed vortex, the body-motion
impulse through the exact added-mass matrix of the conformal map.  The Jacobian is that
added-mass one, recomputed every step at the current yaw, plus a correction measured by finite
differences and kept current by Broyden's rank-one update.

The wake is convected to the pose extrapolated from the five previous steps; the part of the step
that depends on the foil's position (body-frame wake, release point, the wake's share of the Kutta
condition and of the impulse) is computed at that pose, and again at the converged pose when the
two differ by more than :data:`GEOMETRY_TOLERANCE`.  With every joint prescribed this
module is not used: prescribed runs go through :func:`caudal.flow.solver.simulate_flow` unchanged.

The joints' records are in :mod:`caudal.flow.joints`; the march runs in compiled code
(:mod:`caudal.flow.compiled_coupled`) wherever the prescribed compiled march covers the foil and
the settings, else in Python (:mod:`caudal.flow.coupled_newton`, its readable twin).
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from caudal.errors import DivergenceError
from caudal.flow import compiled, compiled_coupled
from caudal.flow.coupled_newton import (
    _EXTRAPOLATION,
    GEOMETRY_TOLERANCE,
    _inertial,
    _solve,
    added_mass_matrix,
    initial_joints,
    march_python,
    not_converged,
    step_pose,
    yaw_diverged,
)
from caudal.flow.geometry import outline
from caudal.flow.joints import (
    JOINT_NAMES,
    SWAY,
    YAW,
    ActuatorMotion,
    CoupledSettings,
    FoilInertia,
    FreeJoint,
    joint_records,
)
from caudal.flow.kinematics import Motion, to_inertial
from caudal.flow.march import FlowSettings, Foil, check_finite, kutta_basis, loads_from_impulse
from caudal.flow.solver import FlowResult, Observer, WakeSnapshot

__all__ = ["SWAY", "YAW", "JOINT_NAMES", "ActuatorMotion", "FreeJoint", "FoilInertia",
           "CoupledSettings", "CoupledResult", "GEOMETRY_TOLERANCE", "added_mass_matrix",
           "simulate_coupled", "cycle_change", "check_settled", "SETTLE_TOLERANCE",
           "SETTLE_FLOOR", "_EXTRAPOLATION", "_inertial", "_solve"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True)
class CoupledResult:
    """A coupled run: the flow result (with the realised motion) and the drive's histories.

    Attributes
    ----------
    flow : FlowResult
        Motion and loads as :func:`caudal.flow.solver.simulate_flow` reports them (loads by
        central differences of the impulse).
    force_y, moment : ndarray
        Y [N/m] and M [N m/m] as the time marching used them (backward differences).
    actuator_position, actuator_velocity : ndarray, shape (2, n + 1)
        x_a and dx_a/dt of the sway [m, m/s] and yaw [rad, rad/s] actuators (0 if prescribed).
    series_load : ndarray, shape (2, n + 1)
        Load of each series spring on the foil [N/m, N m/m] (0 if prescribed).
    drive_load : ndarray, shape (2, n + 1)
        F_a and M_a of Eqs. 20-21 (springs, damper and actuator together) [N/m, N m/m].
    iterations : ndarray of int
        Newton iterations of each step.
    residual : float
        Largest converged residual of the joint equations over the run, relative to the RMS of
        the fluid load on the same joint [-].
    """

    flow: FlowResult
    force_y: FloatArray
    moment: FloatArray
    actuator_position: FloatArray
    actuator_velocity: FloatArray
    series_load: FloatArray
    drive_load: FloatArray
    iterations: NDArray[np.int64]
    residual: float

    def actuator_power(self) -> FloatArray:
        """Power each actuator delivers through its series spring, ``k_s (x_a - x) dx_a/dt``."""
        return self.series_load * self.actuator_velocity


def simulate_coupled(foil: Foil, motion: Motion, settings: FlowSettings,
                     coupled: CoupledSettings,
                     progress: Callable[[float], None] | None = None,
                     observer: Observer | None = None, *,
                     observe_steps: Collection[int] | None = None,
                     compiled_march: bool = True) -> CoupledResult:
    """Simulate the foil with free joints moved by their drives through springs.

    Parameters
    ----------
    foil : Foil
        Section, body model and pivot.
    motion : Motion
        Gives the prescribed coordinates (those whose joint in ``coupled`` is None).
    settings : FlowSettings
        Physics and numerics of the flow.
    coupled : CoupledSettings
        Foil inertia and the free joints.
    progress : callable, optional
        Called with the completed fraction in [0, 1] now and then.
    observer : callable, optional
        Sees the flow state after every step, as in :func:`caudal.flow.solver.simulate_flow`.
    observe_steps : collection of int, optional
        The steps at which ``observer`` needs the flow; None: every step.
    compiled_march : bool
        March in compiled code (:mod:`caudal.flow.compiled_coupled`) where the compiled
        prescribed march covers the foil and the settings
        (:func:`caudal.flow.compiled.compilable`) and the observer is called at given steps
        only; False: the Python march (:mod:`caudal.flow.coupled_newton`) in every case.

    Returns
    -------
    CoupledResult

    Raises
    ------
    caudal.errors.DivergenceError
        Non-finite state, a yaw beyond 90 deg, or a step whose iteration does not converge.
    """
    if settings.release_rule != "local":
        raise ValueError('the coupled scheme supports release_rule = "local" only')
    if not coupled.free:
        raise ValueError("no free joint: use caudal.flow.solver.simulate_flow")
    if settings.leading_edge is not None:
        raise ValueError("leading-edge shedding is not available with free joints: the coupled "
                         "scheme sheds at the trailing edge only")
    record = None
    if (compiled_march and compiled.compilable(foil, settings)
            and (observer is None or observe_steps is not None)):
        record = _march_compiled(foil, motion, settings, coupled, progress, observer,
                                 set(observe_steps or ()))
    if record is None:
        mr, iterations = march_python(foil, motion, settings, coupled, progress, observer)
        record = _Record(mr.time, (mr.x, mr.v, mr.a), (mr.p_hist, mr.l_hist, mr.shed, mr.suction),
                         (mr.fy, mr.mom, mr.res), tuple(mr.snaps),
                         (mr.wake.hits, int(mr.wake.gamma.size), mr.wake.merged), iterations)
    n = settings.n_steps
    a = record.joints[2]
    for j in coupled.free:
        a[0, j] = a[1, j] if n else 0.0
    return _finish(foil, settings, coupled, record)


@dataclass(frozen=True)
class _Record:
    """What a march leaves for :func:`_finish`: time [s]; coordinates, rates and accelerations
    (n + 1, 2); impulse, angular impulse, shed circulation and LESP; Y, M and the residuals;
    snapshots; push-outs, vortices and merged; Newton iterations per step."""

    time: FloatArray
    joints: tuple[FloatArray, FloatArray, FloatArray]
    histories: tuple[ComplexArray, FloatArray, FloatArray, FloatArray]
    loads: tuple[FloatArray, FloatArray, FloatArray]
    snaps: tuple[WakeSnapshot, ...]
    counts: tuple[int, int, int]
    iterations: NDArray[np.int64]


def _march_compiled(foil: Foil, motion: Motion, settings: FlowSettings, coupled: CoupledSettings,
                    progress: Callable[[float], None] | None, observer: Observer | None,
                    observed: set[int]) -> _Record | None:
    """The coupled march compiled: Python runs only at the steps where it has work (the
    observer's, snapshots, progress, errors); None when the wake outgrows the direct sums (the
    caller then runs the Python march)."""
    n = settings.n_steps
    time = settings.time_step * np.arange(n + 1, dtype=np.float64)
    x, v, a, drive_x = initial_joints(motion, coupled, time)
    wake = compiled.new_state(n, settings.speed)
    joints = compiled_coupled.new_joints(x, v, a, len(coupled.free))
    body = compiled.body_arrays(foil, settings)
    scalars = compiled_coupled.coupled_scalars(foil, settings, coupled, kutta_basis(foil))
    observed = observed if observer is not None else set()
    snap_steps = set(settings.snapshot_steps)
    stops, _ = compiled.pauses(n, observed | snap_steps, None, progress is not None)
    body_outline = outline(foil.cmap)
    snaps: list[WakeSnapshot] = []
    seen: list[tuple[Any, ...]] = []  # given to the observer once the march has not fallen back
    first = 0
    for i in stops:
        status = compiled_coupled.coupled_range(wake, joints, body, scalars, time, drive_x,
                                                first, i)
        if status == compiled_coupled.NEEDS_TREE:
            return None
        if status != compiled_coupled.OK:
            _raise(status, int(wake.ints[4]), time, joints, coupled)
        first = i + 1
        if i in observed or i in snap_steps:
            pose = step_pose(foil, settings, float(time[i]), joints.x[i], joints.v[i])
            count = wake.count
            if i in observed and observer is not None:
                seen.append((i, pose, wake.zeta[:count].copy(), wake.gamma[:count].copy(),
                             np.zeros(count, bool)))
            if i in snap_steps:
                snaps.append(WakeSnapshot(float(time[i]), wake.z[:count].copy(),
                                          wake.gamma[:count].copy(),
                                          to_inertial(body_outline, pose)))
        if progress is not None:
            progress(i / n if n else 1.0)
    if observer is not None:  # a run handed to the Python march is observed there, once
        for args in seen:
            observer(*args)
    return _Record(time, (joints.x, joints.v, joints.a),
                   (wake.impulse, wake.angular_impulse, wake.shed, wake.suction),
                   (joints.fy, joints.mom, joints.res), tuple(snaps),
                   (int(wake.ints[1]), wake.count, int(wake.ints[2])), joints.iterations)


def _raise(status: int, step: int, time: FloatArray, joints: compiled_coupled.JointState,
           coupled: CoupledSettings) -> None:
    """The error of the compiled march's ``status`` at ``step``, as the Python march raises it."""
    t = float(time[step])
    if status == compiled_coupled.YAW_LIMIT:
        raise yaw_diverged(step, t, float(joints.x[step, YAW]))
    if status == compiled_coupled.NO_CONVERGENCE:
        raise not_converged(step, t, coupled.max_iterations, float(joints.reals[0]))
    check_finite(step, t, np.nan)
    raise DivergenceError(f"the coupled march stopped at step {step} with status {status}")


def _finish(foil: Foil, settings: FlowSettings, coupled: CoupledSettings,
            record: _Record) -> CoupledResult:
    """The :class:`CoupledResult` of a march's record."""
    t = record.time
    x, v, a = record.joints
    p_hist, l_hist, shed, suction = record.histories
    fy_used, mom_used, res = record.loads
    pivot_vel = (settings.speed + 1j * v[:, SWAY]).astype(np.complex128)
    fx, fy, mom = loads_from_impulse(t, p_hist, l_hist, pivot_vel)
    arm = foil.pivot_x - float(np.real(foil.cmap.z(np.array([foil.cmap.zeta_trailing_edge]))[0]))
    h, th = x[:, SWAY].copy(), x[:, YAW].copy()
    flow = FlowResult(t, h, v[:, SWAY].copy(), a[:, SWAY].copy(), th, v[:, YAW].copy(),
                      a[:, YAW].copy(), fx, fy, mom, h - arm * np.sin(th), p_hist, l_hist,
                      shed.copy(), record.snaps, *record.counts, suction)
    xa, va, series, drive, rel = joint_records(coupled, t, x, v, fy_used, mom_used, res)
    return CoupledResult(flow, fy_used.copy(), mom_used.copy(), xa, va, series, drive,
                         record.iterations, rel)


def cycle_change(time: FloatArray, values: FloatArray, period: float,
                 floor: float = 0.0) -> float:
    """Change of a record's mean and first harmonic from the last cycle but one to the last.

    ``max(|c1_last - c1_prev|, |mean_last - mean_prev|) / max(|c1_last|, floor)``, with ``c1`` the
    complex first-harmonic amplitude over one cycle [-]; 0 for an exactly periodic record, ``nan``
    if the record is shorter than two periods. ``floor`` [units of ``values``] keeps the wake's
    cycle-to-cycle noise on a joint that hardly moves from counting as unsettled.
    """
    t_end = float(time[-1])
    if t_end - float(time[0]) < 2.0 * period * (1 - 1e-9):
        return float("nan")
    w = 2.0 * np.pi / period
    parts = []
    for start in (t_end - 2.0 * period, t_end - period):
        t = start + period * (np.arange(256) + 0.5) / 256  # midpoint rule on one cycle
        x = np.interp(t, time, values)
        parts.append((float(np.mean(x)), complex(2.0 * np.mean(x * np.exp(-1j * w * t)))))
    (m0, c0), (m1, c1) = parts
    scale = max(abs(c1), floor) or 1.0
    return float(max(abs(c1 - c0), abs(m1 - m0)) / scale)


SETTLE_TOLERANCE = 0.01
"""Largest cycle-to-cycle change (:func:`cycle_change`) of a free coordinate that counts as
settled."""
SETTLE_FLOOR = (0.01, 0.01)
"""Amplitude floors of :func:`cycle_change` for sway [chords] and yaw [rad]."""


def check_settled(result: CoupledResult | FlowResult, coupled: CoupledSettings, period: float,
                  chord: float, tolerance: float = SETTLE_TOLERANCE) -> dict[str, float]:
    """Cycle-to-cycle change of each free coordinate; raise if one has not settled.

    ``result``: the coupled run or its (a fin's) flow record; ``period`` [s] of the motion,
    ``chord`` [m] (scales the sway's amplitude floor,
    :data:`SETTLE_FLOOR`). Returns ``{"sway": change, "yaw": change}`` for the free joints (see
    :func:`cycle_change`).

    Raises
    ------
    caudal.errors.DivergenceError
        If a change exceeds ``tolerance`` (or the record is shorter than two periods): the
        response is not periodic and must not be averaged as if it were.
    """
    f = result.flow if isinstance(result, CoupledResult) else result
    floors = (SETTLE_FLOOR[SWAY] * chord, SETTLE_FLOOR[YAW])
    changes = {JOINT_NAMES[j]: cycle_change(f.time, (f.heave, f.pitch)[j], period, floors[j])
               for j in coupled.free}
    for name, change in changes.items():
        if not change <= tolerance:
            raise DivergenceError(
                f"the free {name} joint did not settle into a periodic state: its mean and "
                f"first harmonic changed by {100 * change:.3g} % of its amplitude between the "
                f"last two cycles (allowed {100 * tolerance:g} %)")
    return changes
