"""A fin of finite span with free joints: the lifting line's strips and the fin's joints stepped
together (docs/theory.md, sections 7 and 10).

A free sway or yaw of a fin is one rigid-body degree of freedom of the whole fin: every strip
of :mod:`caudal.flow.lifting_line` moves with the same ``h`` and ``theta``, and the joint obeys

    F_i(h, theta) = sum_j w_j Y_j + F_a,     M_i(h, theta) = sum_j w_j M_j + M_a

with the whole fin's mass and moment of inertia about the pivot, the strips' loads per unit span
``Y_j``, ``M_j`` (their 3-D correction and its Froude-Krylov force included) summed with the span
weights ``w_j`` (:class:`caudal.flow.lifting_line.Stations`), and the drive load of
:class:`caudal.flow.coupled.FreeJoint` (its springs and damper the whole fin's).

The coupling is strong, as in 2-D (:mod:`caudal.flow.coupled`): each step solves the joint
equations together with the flow at the same instant by Newton iteration on the free
coordinates (BDF2 rates and loads). For trial coordinates the strips' wake geometries are held
(computed at the predicted pose); each strip's bound circulation is affine in its onset ``w_j``
(:func:`caudal.flow.lifting_line.bound_affine`) with the body's velocity entering exactly, so
the newest ring's N x N system gives the onsets, and from them the new vortices, the impulses
and the loads. The Jacobian is the whole fin's mass plus the strips' added mass summed over the
span, plus a finite-difference correction kept current by Broyden's update.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from caudal.errors import DivergenceError
from caudal.flow.coupled import (
    _EXTRAPOLATION,
    GEOMETRY_TOLERANCE,
    SWAY,
    YAW,
    CoupledSettings,
    _inertial,
    _solve,
    added_mass_matrix,
)
from caudal.flow.joints import joint_records
from caudal.flow.kinematics import MotionState, Pose, relative_pose
from caudal.flow.lifting_line import (
    SpanResult,
    _assemble,
    _commit,
    _control_geometry,
    _extrapolate,
    _start,
    _Strip,
    bound_affine,
)
from caudal.flow.march import (
    FlowSettings,
    Foil,
    StepGeometry,
    advance,
    geometry_impulse,
    merge,
    shed_strength,
    step_geometry,
)
from caudal.flow.outer_wake import SpanSettings, Stations, outer_kernel, stations
from caudal.flow.planform import Planform
from caudal.flow.solver import Observer

__all__ = ["FinCoupledResult", "simulate_span_coupled", "fin_pose"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FinCoupledResult:
    """A fin's run with free joints.

    Attributes
    ----------
    span : SpanResult
        The lifting line's record with the realised motion (loads by central differences).
    force_y, moment : ndarray, shape (n + 1,)
        The whole fin's Y [N] and M [N m] as the marching balanced them (backward differences).
    drive_load, series_load, actuator_position, actuator_velocity : ndarray, shape (2, n + 1)
        As in :class:`caudal.flow.coupled.CoupledResult`, the whole fin's [N, N m] (0 if
        prescribed).
    iterations : ndarray of int
        Newton iterations of each step.
    residual : float
        Largest converged residual relative to the RMS of the fluid load on the joint [-].
    """

    span: SpanResult
    force_y: FloatArray
    moment: FloatArray
    drive_load: FloatArray
    series_load: FloatArray
    actuator_position: FloatArray
    actuator_velocity: FloatArray
    iterations: NDArray[np.int64]
    residual: float

    def actuator_power(self) -> FloatArray:
        """Power each actuator delivers through its series spring [W], shape (2, n + 1)."""
        return self.series_load * self.actuator_velocity


def fin_pose(t: float, x: FloatArray, v: FloatArray, pivot_x: float, speed: float,
             origin: complex) -> Pose:
    """Pose of a strip at time ``t`` [s] for (h, theta) ``x`` [m, rad] and rates ``v``; the
    strip's pivot at body abscissa ``pivot_x`` [m], the fin moving at ``speed`` [m/s] from
    ``origin`` [m] (as :func:`caudal.flow.kinematics.pose_at`)."""
    theta, omega = float(x[YAW]), float(v[YAW])
    rot = complex(math.cos(theta), math.sin(theta))
    pivot = origin + complex(speed * t, float(x[SWAY]))
    pivot_vel = complex(speed, float(v[SWAY]))
    arm = rot * pivot_x
    return Pose(pivot - arm, rot, (pivot_vel - 1j * omega * arm) / rot, omega, pivot, pivot_vel)


def _ddt(hist: NDArray[Any], i: int, new: Any, dt: float) -> NDArray[Any]:
    """Backward-difference rate at step i of a history (rows are steps): BDF2, BDF1 at step 1."""
    if i >= 2:
        return np.asarray((3.0 * new - 4.0 * hist[i - 1] + hist[i - 2]) / (2.0 * dt))
    return np.asarray((new - hist[i - 1]) / dt)


@dataclass
class _Fin:
    """Mutable state of the marching (private to :func:`simulate_span_coupled`)."""

    strips: list[_Strip]
    q: FloatArray
    weight: FloatArray
    time: FloatArray
    x: FloatArray
    v: FloatArray
    a: FloatArray
    gamma: FloatArray
    onset: FloatArray
    fy: FloatArray
    mom: FloatArray
    res: FloatArray
    drive_x: FloatArray
    coupled: CoupledSettings
    free: list[int]
    scales: FloatArray
    jacobian: FloatArray | None = None

    @property
    def settings(self) -> FlowSettings:
        return self.strips[0].settings


@dataclass(frozen=True)
class _Trial:
    x: FloatArray
    v: FloatArray
    a: FloatArray
    poses: tuple[Pose, ...]
    onset: FloatArray
    force_y: float
    moment: float
    residual: FloatArray


def _kinematics(fm: _Fin, i: int, y: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(h, theta), rates and accelerations at step i for free coordinates ``y`` (BDF2)."""
    x, v, a = fm.x[i].copy(), fm.v[i].copy(), fm.a[i].copy()
    if i == 0:
        return x, v, a
    dt = fm.settings.time_step
    for k, j in enumerate(fm.free):
        x[j] = float(y[k])
        v[j] = float(_ddt(fm.x[:, j], i, x[j], dt))
        a[j] = float(_ddt(fm.v[:, j], i, v[j], dt))
    return x, v, a


def strip_loads(strip: _Strip, i: int, geo: StepGeometry, pose: Pose, w: float, dw: float,
                dt: float) -> tuple[float, float]:
    """Y [N/m] and M about the pivot [N m/m] of a strip at step i (BDF2 of its impulse, the
    Froude-Krylov force ``rho A dw/dt`` of its onset included) for the body at ``pose``
    (relative to fluid at rest) in the onset ``i w`` [m/s] accelerating at ``dw`` [m/s^2]."""
    force, mom = strip_force(strip, i, geo, pose, w, dw, dt)
    return force.imag, mom


def strip_force(strip: _Strip, i: int, geo: StepGeometry, pose: Pose, w: float, dw: float,
                dt: float) -> tuple[complex, float]:
    """:func:`strip_loads` with the whole force: ``X + i Y`` [N/m] (complex, water's frame)
    and M about the pivot [N m/m]."""
    rel = relative_pose(pose, 1j * w)
    g_new = shed_strength(strip.foil, geo, strip.basis, rel.velocity, rel.yaw_rate)
    p, lp = geometry_impulse(strip.foil, geo, strip.added, rel, g_new)
    p += strip.p_offset
    lp += strip.l_offset - float(np.imag(np.conj(pose.pivot) * strip.p_offset))
    body = strip.foil.body
    fk = 1j * strip.settings.density * body.area * dw
    arm = pose.rotation * (body.centroid - strip.foil.pivot_x)
    force = -complex(_ddt(strip.p, i, p, dt)) + fk
    mom = (-float(_ddt(strip.lp, i, lp, dt).real) - (rel.pivot_velocity.conjugate() * p).imag
           + float(np.imag(np.conj(arm) * fk)))
    return force, mom


def _trial(fm: _Fin, i: int, y: FloatArray, geos: Sequence[StepGeometry],
           history: FloatArray) -> _Trial:
    """Onsets, whole-fin loads and the joint residual at step i for trial coordinates ``y``."""
    st = fm.settings
    x, v, a = _kinematics(fm, i, y)
    t = float(fm.time[i])
    poses = tuple(fin_pose(t, x, v, s.foil.pivot_x, st.speed, st.origin) for s in fm.strips)
    cd = np.array([bound_affine(s, g, p) for s, g, p in zip(fm.strips, geos, poses,
                                                             strict=True)])
    q0 = fm.q[0]
    w = np.linalg.solve(np.eye(len(poses)) - q0 * cd[None, :, 1], history + q0 @ cd[:, 0])
    fy = mom = 0.0
    if i > 0:
        dw = _ddt(fm.onset, i, w, st.time_step)
        loads = np.array([strip_loads(s, i, g, p, float(wj), float(dj), st.time_step)
                          for s, g, p, wj, dj in zip(fm.strips, geos, poses, w, dw,
                                                     strict=True)])
        fy, mom = float(fm.weight @ loads[:, 0]), float(fm.weight @ loads[:, 1])
    inertial = _inertial(fm.coupled.inertia, x, v, a)
    fluid = (fy, mom)
    res = np.empty(len(fm.free))
    for k, j in enumerate(fm.free):
        joint = fm.coupled.joints[j]
        assert joint is not None
        drive = (-joint.parallel_stiffness * x[j] - joint.damping * v[j]
                 + joint.series_stiffness * (fm.drive_x[j, i] - x[j]))
        res[k] = inertial[j] - fluid[j] - drive
    return _Trial(x, v, a, poses, w, fy, mom, res)


def _base_jacobian(fm: _Fin, i: int, theta: float) -> FloatArray:
    """The fin's mass, the strips' added mass summed over the span, damper and springs (as
    :func:`caudal.flow.coupled_newton._base_jacobian`)."""
    dt = fm.settings.time_step
    c2, c1 = ((2.25 / dt**2, 1.5 / dt) if i >= 2 else (1.0 / dt**2, 1.0 / dt))
    inert = fm.coupled.inertia
    coupling = inert.mass * inert.x_cg * math.cos(theta)
    added = sum(wj * added_mass_matrix(s.added, s.foil.pivot_x, theta)
                for wj, s in zip(fm.weight, fm.strips, strict=True))
    full = c2 * (np.array([[inert.mass, coupling], [coupling, inert.inertia]]) + added)
    jac = np.asarray(full[fm.free][:, fm.free])
    for k, j in enumerate(fm.free):
        joint = fm.coupled.joints[j]
        assert joint is not None
        jac[k, k] += c1 * joint.damping + joint.parallel_stiffness + joint.series_stiffness
    return jac


def _fd_jacobian(fm: _Fin, i: int, y: FloatArray, tr: _Trial, geos: Sequence[StepGeometry],
                 history: FloatArray) -> FloatArray:
    jac = np.empty((y.size, y.size))
    for k in range(y.size):
        yk = y.copy()
        yk[k] += 1e-6 * fm.scales[k]
        jac[:, k] = ((_trial(fm, i, yk, geos, history).residual - tr.residual)
                     / (1e-6 * fm.scales[k]))
    return jac


def _converge(fm: _Fin, i: int, y: FloatArray, geos: Sequence[StepGeometry],
              history: FloatArray) -> tuple[_Trial, int]:
    """Newton iteration of the joint equations at step i with the strips' geometries held."""
    tr = _trial(fm, i, y, geos, history)
    base = _base_jacobian(fm, i, float(tr.x[YAW]))
    if fm.jacobian is None or i <= 2:
        fm.jacobian = _fd_jacobian(fm, i, y, tr, geos, history) - base
    last = math.inf
    for it in range(1, fm.coupled.max_iterations + 1):
        jac = base + fm.jacobian
        dy = _solve(jac, -tr.residual)
        size = float(np.max(np.abs(dy) / fm.scales))
        if size < fm.coupled.tolerance:
            return tr, it
        if size > 0.1 * last:
            fm.jacobian = _fd_jacobian(fm, i, y, tr, geos, history) - base
            jac = base + fm.jacobian
            dy = _solve(jac, -tr.residual)
        new = _trial(fm, i, y + dy, geos, history)
        dr = new.residual - tr.residual
        fm.jacobian = fm.jacobian + np.outer(dr - jac @ dy, dy) / float(dy @ dy)
        y, tr, last = y + dy, new, size
    raise DivergenceError(
        f"the coupled fin-spring-water step {i} (t = {fm.time[i]:.6g} s) did not converge in "
        f"{fm.coupled.max_iterations} iterations (last update {last:.3g}): the free joint's "
        "response is violent or unstable")


def _predict(fm: _Fin, i: int) -> FloatArray:
    if i == 1:
        return np.asarray(fm.x[0, fm.free] + fm.settings.time_step * fm.v[0, fm.free])
    weights = _EXTRAPOLATION[min(i, 5)]
    rows = fm.x[i - len(weights):i, fm.free]
    return np.asarray(np.asarray(weights[::-1]) @ rows)


def _geometries(fm: _Fin, poses: Sequence[Pose], guess: FloatArray) -> list[StepGeometry]:
    return [step_geometry(s.foil, s.wake, relative_pose(p, 1j * float(g)), s.slip, s.settings)
            for s, p, g in zip(fm.strips, poses, guess, strict=True)]


def _step(fm: _Fin, i: int, observers: Sequence[Observer | None], snapshot: bool) -> int:
    """Advance the strips' wakes to step i, solve the joints with the flow there, shed."""
    st = fm.settings
    t = float(fm.time[i])
    guess = _extrapolate(fm.onset, i)
    y0 = fm.x[0, fm.free] if i == 0 else _predict(fm, i)
    x, v, _ = _kinematics(fm, i, y0)
    predicted = [fin_pose(t, x, v, s.foil.pivot_x, st.speed, st.origin) for s in fm.strips]
    if i > 0:
        xp, vp = fm.x[i - 1], fm.v[i - 1]
        for j, s in enumerate(fm.strips):
            before = fin_pose(float(fm.time[i - 1]), xp, vp, s.foil.pivot_x, st.speed, st.origin)
            advance(s.foil, s.wake, (relative_pose(before, 1j * fm.onset[i - 1, j]),
                                     relative_pose(predicted[j], 1j * guess[j])), s.settings,
                    (1j * fm.onset[i - 1, j], 1j * complex(guess[j])))
            if s.settings.merge is not None:
                jump = merge(s.foil, s.wake, predicted[j], s.settings)
                s.p_offset += jump[0]
                s.l_offset += jump[1] + float(np.imag(np.conj(predicted[j].pivot) * jump[0]))
    history = (np.einsum("lij,lj->i", fm.q[1:i + 1], fm.gamma[i - 1::-1]) if i > 0
               else np.zeros(len(fm.strips)))
    geos = _geometries(fm, predicted, guess)
    if i == 0:  # the initial state is given
        _accept(fm, 0, _trial(fm, 0, y0, geos, history), geos, observers, snapshot)
        return 0
    tr, iterations = _converge(fm, i, y0, geos, history)
    if float(np.max(np.abs(tr.x[fm.free] - y0) / fm.scales)) > GEOMETRY_TOLERANCE:
        geos = _geometries(fm, tr.poses, guess)
        tr, more = _converge(fm, i, tr.x[fm.free], geos, history)
        iterations += more
    _accept(fm, i, tr, geos, observers, snapshot)
    return iterations


def _accept(fm: _Fin, i: int, tr: _Trial, geos: Sequence[StepGeometry],
            observers: Sequence[Observer | None], snapshot: bool) -> None:
    """Store the converged step and shed each strip's vortex."""
    fm.x[i], fm.v[i], fm.a[i] = tr.x, tr.v, tr.a
    fm.onset[i] = tr.onset
    fm.fy[i], fm.mom[i] = tr.force_y, tr.moment
    fm.res[i] = np.abs(tr.residual)
    t = float(fm.time[i])
    for j, s in enumerate(fm.strips):
        c, d = bound_affine(s, geos[j], tr.poses[j])
        fm.gamma[i, j] = c + d * tr.onset[j]
        _commit(s, i, geos[j], relative_pose(tr.poses[j], 1j * tr.onset[j]), t, observers[j],
                snapshot and j == 0)
    if abs(tr.x[YAW]) >= 0.5 * math.pi:
        raise DivergenceError(f"the fin's yaw reached {math.degrees(tr.x[YAW]):.1f} deg at "
                              f"step {i} (t = {t:.6g} s): the free joint's response diverged")


def _initial(fm: _Fin, state: MotionState) -> None:
    """Prescribed coordinates from the motion; free ones from their joints' initial state."""
    fm.x[:] = np.column_stack([state.heave, state.pitch])
    fm.v[:] = np.column_stack([state.heave_velocity, state.pitch_velocity])
    fm.a[:] = np.column_stack([state.heave_acceleration, state.pitch_acceleration])
    for j in fm.free:
        joint = fm.coupled.joints[j]
        assert joint is not None
        fm.x[:, j] = fm.v[:, j] = fm.a[:, j] = 0.0
        fm.x[0, j], fm.v[0, j] = joint.initial_position, joint.initial_velocity
        fm.drive_x[j] = joint.actuator_position(fm.time)


def simulate_span_coupled(foils: Sequence[Foil], planform: Planform, span: SpanSettings,
                          state: MotionState, settings: Sequence[FlowSettings],
                          coupled: CoupledSettings,
                          progress: Callable[[float], None] | None = None,
                          observers: Sequence[Observer | None] | None = None
                          ) -> FinCoupledResult:
    """Simulate a fin of finite span whose free joints move with the flow (module notes).

    Parameters
    ----------
    foils, planform, span, settings :
        As for :func:`caudal.flow.lifting_line.simulate_span` (release rule "local").
    state : MotionState
        The prescribed coordinates at the steps ``k dt``, ``k = 0 .. n`` (those of free joints
        are ignored).
    coupled : CoupledSettings
        The whole fin's inertia (:class:`caudal.flow.coupled.FoilInertia` in [kg], [kg m^2]
        about the pivot, [m]) and its free joints, springs and damper the whole fin's.
    progress, observers :
        As for :func:`caudal.flow.lifting_line.simulate_span`.

    Raises
    ------
    caudal.errors.DivergenceError
        Non-finite state, a yaw beyond 90 deg, or a step whose iteration does not converge.
    ValueError
        No free joint, mismatched strips, or an option the coupling does not support.
    """
    st = stations(planform, span)
    first = settings[0]
    if not coupled.free:
        raise ValueError("no free joint: use caudal.flow.lifting_line.simulate_span")
    if len(foils) != st.z.size or len(settings) != st.z.size:
        raise ValueError(f"one foil and one settings per station ({st.z.size}) are needed")
    if any(s.leading_edge is not None or s.release_rule != "local" for s in settings):
        raise ValueError('free joints on a fin take release_rule = "local" and no leading-edge '
                         "shedding")
    n = first.n_steps
    time = first.time_step * np.arange(n + 1, dtype=np.float64)
    u_dt = first.speed * first.time_step
    q = outer_kernel(planform, span, n + 1, first.release_fraction * u_dt, u_dt,
                     *_control_geometry(planform, span))
    count = st.z.size
    fm = _Fin([_start(f, s, n) for f, s in zip(foils, settings, strict=True)], q, st.weight,
              time, np.zeros((n + 1, 2)), np.zeros((n + 1, 2)), np.zeros((n + 1, 2)),
              np.zeros((n + 1, count)), np.zeros((n + 1, count)), np.zeros(n + 1),
              np.zeros(n + 1), np.zeros((n + 1, len(coupled.free))), np.zeros((2, n + 1)),
              coupled, list(coupled.free),
              np.array([foils[0].chord if j == SWAY else 1.0 for j in coupled.free]))
    _initial(fm, state)
    obs = list(observers or [None] * count)
    iterations = np.zeros(n + 1, dtype=np.int64)
    every = max(1, n // 100)
    for i in range(n + 1):
        iterations[i] = _step(fm, i, obs, i in first.snapshot_steps)
        if progress is not None and (i % every == 0 or i == n):
            progress(i / n if n else 1.0)
    for j in fm.free:
        fm.a[0, j] = fm.a[1, j] if n else 0.0
    return _finish(fm, st, iterations)


def _finish(fm: _Fin, st: Stations, iterations: NDArray[np.int64]) -> FinCoupledResult:
    x, v, a = fm.x, fm.v, fm.a
    realised = MotionState(x[:, SWAY].copy(), v[:, SWAY].copy(), a[:, SWAY].copy(),
                           x[:, YAW].copy(), v[:, YAW].copy(), a[:, YAW].copy())
    span = _assemble(fm.strips, st, realised, fm.time, fm.gamma, fm.onset)
    t = fm.time
    xa, va, series, drive, rel = joint_records(fm.coupled, t, x, v, fm.fy, fm.mom, fm.res)
    return FinCoupledResult(span, fm.fy.copy(), fm.mom.copy(), drive, series, xa, va,
                            iterations, rel)


def energy_balance(time: FloatArray, motion: tuple[FloatArray, FloatArray, FloatArray],
                   fluid: FloatArray, coupled: CoupledSettings,
                   actuator: tuple[FloatArray, FloatArray]) -> dict[str, float]:
    """The fin's energy over a window of a run with free joints (all arrays over the window).

    Parameters
    ----------
    time : ndarray, shape (n,)
        [s].
    motion : tuple of ndarray, each shape (2, n)
        (h, theta), their rates and accelerations [m, rad, m/s, rad/s, m/s^2, rad/s^2].
    fluid : ndarray, shape (2, n)
        The water's Y [N] and M [N m] on the joints as the marching balanced them.
    coupled : CoupledSettings
        The whole fin's inertia and free joints.
    actuator : tuple of ndarray, each shape (2, n)
        The actuators' positions and rates (0 for a prescribed joint).

    Returns
    -------
    dict
        Over the window (trapezoidal rule) [J]: ``water`` the water's work on the free joints,
        ``actuator`` the actuators' work through their series springs, ``prescribed`` the work
        of the prescribed joints' drives into the fin's inertia, ``damper`` the dampers'
        dissipation, ``stored`` the change of the springs' and the fin's kinetic energy
        ``m hdot^2 / 2 + I thetadot^2 / 2 + m x_G hdot thetadot cos(theta)``; ``balance`` =
        water + actuator + prescribed - damper - stored (0 exactly for the joint equations, to
        the time step's error), and ``absolute`` the absolute work of the water and the
        actuators on the free joints (the scale to judge ``balance`` by).
    """
    x, v, a = motion

    def work(power: FloatArray) -> float:
        return float(np.sum(0.5 * (power[1:] + power[:-1]) * np.diff(time)))

    inert = coupled.inertia
    f_i = inert.mass * a[SWAY] + inert.mass * inert.x_cg * (a[YAW] * np.cos(x[YAW])
                                                             - v[YAW] ** 2 * np.sin(x[YAW]))
    m_i = inert.inertia * a[YAW] + inert.mass * inert.x_cg * a[SWAY] * np.cos(x[YAW])
    kinetic = (0.5 * inert.mass * v[SWAY] ** 2 + 0.5 * inert.inertia * v[YAW] ** 2
               + inert.mass * inert.x_cg * v[SWAY] * v[YAW] * np.cos(x[YAW]))
    out = {"water": 0.0, "actuator": 0.0, "prescribed": 0.0, "damper": 0.0,
           "stored": float(kinetic[-1] - kinetic[0]), "absolute": 0.0}
    for j, joint in enumerate(coupled.joints):
        if joint is None:
            out["prescribed"] += work((f_i, m_i)[j] * v[j])
            continue
        stretch = actuator[0][j] - x[j]
        spring = 0.5 * joint.parallel_stiffness * x[j] ** 2 + 0.5 * joint.series_stiffness \
            * stretch**2
        act = joint.series_stiffness * stretch * actuator[1][j]
        out["water"] += work(fluid[j] * v[j])
        out["actuator"] += work(act)
        out["damper"] += work(joint.damping * v[j] ** 2)
        out["stored"] += float(spring[-1] - spring[0])
        out["absolute"] += work(np.abs(fluid[j] * v[j])) + work(np.abs(act))
    out["balance"] = (out["water"] + out["actuator"] + out["prescribed"] - out["damper"]
                      - out["stored"])
    return out
