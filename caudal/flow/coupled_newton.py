"""The coupled march of free joints in Python: each step's Newton iteration of the joint
equations with the flow's load at the same instant (the readable twin of
:mod:`caudal.flow.compiled_coupled`; method in :mod:`caudal.flow.coupled`).

Per step: the free coordinates predicted by extrapolation (:func:`_predict`), the wake convected
to the predicted pose and merged there, the position-dependent part of the step at that pose
(:func:`caudal.flow.march.step_geometry`), then :func:`_newton`: the iteration
(:func:`_converge`) on trials of the free coordinates (:func:`_trial`: Kutta strength, impulse,
loads and residual, the body's velocity exact), its Jacobian the exact added-mass one
(:func:`_base_jacobian`) plus a correction measured by finite differences (:func:`_fd_jacobian`)
and kept current by Broyden's update, and the geometry again at the converged pose when it moved
by more than :data:`GEOMETRY_TOLERANCE`; :func:`_commit` stores the step and sheds its vortex.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from caudal.errors import DivergenceError
from caudal.flow.geometry import outline
from caudal.flow.joints import SWAY, YAW, CoupledSettings, FoilInertia, FreeJoint
from caudal.flow.kinematics import Motion, Pose, to_inertial
from caudal.flow.leading_edge import lesp
from caudal.flow.march import (
    FlowSettings,
    Foil,
    StepGeometry,
    WakeState,
    advance,
    check_finite,
    geometry_impulse,
    kutta_basis,
    merge,
    shed_strength,
    step_geometry,
    trailing_edge_slip,
)
from caudal.flow.solver import Observer, WakeSnapshot

__all__ = ["GEOMETRY_TOLERANCE", "added_mass_matrix", "march_python", "initial_joints",
           "step_pose", "not_converged", "yaw_diverged"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(slots=True)
class _Trial:
    """Everything one step computes for one trial value of the free coordinates (a private
    record, not frozen: it is built several times per step)."""

    x: FloatArray
    v: FloatArray
    a: FloatArray
    pose: Pose
    geometry: StepGeometry
    g_new: float
    p: complex
    lp: float
    force_y: float
    moment: float
    residual: FloatArray


@dataclass
class _March:
    """Mutable state of the time marching (private to :func:`simulate_coupled`)."""

    foil: Foil
    settings: FlowSettings
    coupled: CoupledSettings
    time: FloatArray
    x: FloatArray
    v: FloatArray
    a: FloatArray
    wake: WakeState
    p_hist: ComplexArray
    l_hist: FloatArray
    fy: FloatArray
    mom: FloatArray
    res: FloatArray
    shed: FloatArray
    drive_x: FloatArray
    slip: float
    kutta_basis: tuple[complex, complex, complex]
    free: list[int] = field(default_factory=list)
    joints: list[FreeJoint] = field(default_factory=list)
    scales: FloatArray | None = None
    added: list[list[float]] = field(default_factory=list)
    p_offset: complex = 0j
    l_offset: float = 0.0
    jacobian: FloatArray | None = None
    observer: Observer | None = None
    geometry_updates: int = 0
    snaps: list[WakeSnapshot] = field(default_factory=list)
    suction: FloatArray = field(default_factory=lambda: np.zeros(0))  # LESP per step


def _ddt(hist: NDArray[np.generic], i: int, new: complex | float, dt: float) -> complex:
    """Backward-difference rate at step i: BDF2, first order at step 1."""
    if i >= 2:
        return complex((3.0 * new - 4.0 * hist[i - 1] + hist[i - 2]) / (2.0 * dt))
    return complex((new - hist[i - 1]) / dt)


def _kinematics(mr: _March, i: int, y: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Coordinates, rates and accelerations at step i for free coordinates ``y``."""
    x, v, a = mr.x[i].copy(), mr.v[i].copy(), mr.a[i].copy()
    if i == 0:  # the initial state is given
        return x, v, a
    dt = mr.settings.time_step
    for k, j in enumerate(mr.free):
        yk = float(y[k])
        if i >= 2:  # BDF2
            vk = (3.0 * yk - 4.0 * mr.x[i - 1, j] + mr.x[i - 2, j]) / (2.0 * dt)
            ak = (3.0 * vk - 4.0 * mr.v[i - 1, j] + mr.v[i - 2, j]) / (2.0 * dt)
        else:  # first order at step 1
            vk = (yk - mr.x[0, j]) / dt
            ak = (vk - mr.v[0, j]) / dt
        x[j], v[j], a[j] = yk, vk, ak
    return x, v, a


def _pose(mr: _March, i: int, x: FloatArray, v: FloatArray) -> Pose:
    """Pose at step i from (h, theta) and their rates."""
    return step_pose(mr.foil, mr.settings, float(mr.time[i]), x, v)


def step_pose(foil: Foil, settings: FlowSettings, t: float, x: FloatArray,
              v: FloatArray) -> Pose:
    """Pose at time ``t`` [s] from (h, theta) [m, rad] and their rates (as :func:`caudal.flow.
    kinematics.pose_at`, on scalars)."""
    theta, omega = float(x[YAW]), float(v[YAW])
    rot = complex(math.cos(theta), math.sin(theta))
    pivot = settings.origin + complex(settings.speed * t, float(x[SWAY]))
    pivot_vel = complex(settings.speed, float(v[SWAY]))
    arm = rot * foil.pivot_x
    vel_inertial = pivot_vel - 1j * omega * arm
    return Pose(pivot - arm, rot, vel_inertial / rot, omega, pivot, pivot_vel)


def _solve(jac: FloatArray, rhs: FloatArray) -> FloatArray:
    """``jac^-1 rhs`` for the 1 x 1 or 2 x 2 joint system (closed form)."""
    if rhs.size == 1:
        return rhs / jac[0, 0]
    det = jac[0, 0] * jac[1, 1] - jac[0, 1] * jac[1, 0]
    return np.array([jac[1, 1] * rhs[0] - jac[0, 1] * rhs[1],
                     jac[0, 0] * rhs[1] - jac[1, 0] * rhs[0]]) / det


def _inertial(inertia: FoilInertia, x: FloatArray, v: FloatArray,
              a: FloatArray) -> tuple[float, float]:
    """F_i and M_i at the pivot (closed form of Eqs. 12-17, 20; see caudal.drive.inertia)."""
    m, xg = inertia.mass, inertia.x_cg
    cos, sin = math.cos(x[YAW]), math.sin(x[YAW])
    f_i = m * a[SWAY] + m * xg * (a[YAW] * cos - v[YAW] ** 2 * sin)  # Eq. (20)
    m_i = inertia.inertia * a[YAW] + m * xg * a[SWAY] * cos  # Eq. (14)
    return f_i, m_i


def _trial(mr: _March, i: int, y: FloatArray, geo: StepGeometry) -> _Trial:
    """Kutta strength, impulse, loads and joint residual at step i for trial ``y``.

    The wake enters through ``geo`` (computed at a pose within the geometry tolerance of the
    trial's); the body's velocity enters exactly.
    """
    foil, st = mr.foil, mr.settings
    x, v, a = _kinematics(mr, i, y)
    pose = _pose(mr, i, x, v)
    g_new = shed_strength(foil, geo, mr.kutta_basis, pose.velocity, pose.yaw_rate)
    p, lp = geometry_impulse(foil, geo, mr.added, pose, g_new)
    p += mr.p_offset
    lp += mr.l_offset - (pose.pivot.conjugate() * mr.p_offset).imag
    fy, mom = 0.0, 0.0
    if i > 0:
        fy = -_ddt(mr.p_hist, i, p, st.time_step).imag
        mom = (-_ddt(mr.l_hist, i, lp, st.time_step).real
               - (pose.pivot_velocity.conjugate() * p).imag)
    inertial = _inertial(mr.coupled.inertia, x, v, a)
    fluid = (fy, mom)
    res = np.empty(len(mr.free))
    for k, j in enumerate(mr.free):
        joint = mr.joints[k]
        drive = (-joint.parallel_stiffness * x[j] - joint.damping * v[j]
                 + joint.series_stiffness * (mr.drive_x[j, i] - x[j]))
        res[k] = inertial[j] - fluid[j] - drive
    return _Trial(x, v, a, pose, geo, g_new, p, lp, fy, mom, res)


def _geometry_at(mr: _March, pose: Pose) -> StepGeometry:
    """The position-dependent part of step at ``pose`` (:func:`caudal.flow.march.step_geometry`)."""
    return step_geometry(mr.foil, mr.wake, pose, mr.slip, mr.settings)


def _scales(mr: _March) -> FloatArray:
    """Length scale of each free coordinate: the chord [m] for sway, 1 rad for yaw."""
    if mr.scales is None:
        mr.scales = np.array([mr.foil.chord if j == SWAY else 1.0 for j in mr.free])
    return mr.scales


def _fd_jacobian(mr: _March, i: int, y: FloatArray, tr: _Trial) -> FloatArray:
    """Forward-difference Jacobian of the residual [N/m per m, ...] (wake geometry held)."""
    scale = _scales(mr)
    jac = np.empty((y.size, y.size))
    for k in range(y.size):
        yk = y.copy()
        yk[k] += 1e-6 * scale[k]
        jac[:, k] = (_trial(mr, i, yk, tr.geometry).residual - tr.residual) / (1e-6 * scale[k])
    return jac


def _predict(mr: _March, i: int) -> FloatArray:
    """Free coordinates at step i extrapolated from up to five previous steps (error O(dt^5))."""
    free = mr.free
    if i == 1:
        return np.asarray(mr.x[0, free] + mr.settings.time_step * mr.v[0, free])
    weights = _EXTRAPOLATION[min(i, 5)]
    rows = mr.x[i - len(weights):i, free]  # oldest first
    return np.asarray(np.asarray(weights[::-1]) @ rows)


_EXTRAPOLATION = {2: (2.0, -1.0), 3: (3.0, -3.0, 1.0), 4: (4.0, -6.0, 4.0, -1.0),
                  5: (5.0, -10.0, 10.0, -5.0, 1.0)}
"""Weights of the polynomial extrapolation through the last 2..5 values (binomial rows)."""


def _added_mass(mr: _March, theta: float) -> FloatArray:
    """:func:`added_mass_matrix` of the marching's foil at yaw ``theta``."""
    return added_mass_matrix(mr.added, mr.foil.pivot_x, theta)


def added_mass_matrix(added: list[list[float]], pivot_x: float, theta: float) -> FloatArray:
    """d(P_Y, L_p)/d(hdot, thetadot): the exact added-mass matrix in the joint coordinates.

    From the conformal map's generalised added-mass matrix ``added`` (rho times it, body axes,
    body-frame origin, as rows), ``P = e^{i theta} rho (A q)_{x,y}``,
    ``L_p = rho (A q)_Omega + Im(conj(Z_o - Z_p) P)`` with ``dq/dhdot = (sin theta, cos theta,
    0)`` and ``dq/dthetadot = (0, -x_p, 1)``; ``pivot_x`` [m] is the pivot's body-frame
    abscissa, ``theta`` [rad] the yaw [kg/m, ...].
    """
    rot = complex(math.cos(theta), math.sin(theta))
    arm = -rot * pivot_x
    out = np.empty((2, 2))
    for k, dq in enumerate(((rot.imag, rot.real, 0.0), (0.0, -pivot_x, 1.0))):
        pm = [row[0] * dq[0] + row[1] * dq[1] + row[2] * dq[2] for row in added]
        p = rot * complex(pm[0], pm[1])
        out[0, k] = p.imag
        out[1, k] = pm[2] + (arm.conjugate() * p).imag
    return out


def _base_jacobian(mr: _March, i: int, theta: float) -> FloatArray:
    """Jacobian of the joint equations from the foil's mass, the added mass and the springs.

    ``(9/(4 dt^2)) (M_foil + M_added) + (3/(2 dt)) c + (k + k_s)`` (BDF2; first order at step 1).
    """
    dt = mr.settings.time_step
    c2, c1 = ((2.25 / dt**2, 1.5 / dt) if i >= 2 else (1.0 / dt**2, 1.0 / dt))
    inert = mr.coupled.inertia
    coupling = inert.mass * inert.x_cg * math.cos(theta)
    full = c2 * (np.array([[inert.mass, coupling], [coupling, inert.inertia]])
                 + _added_mass(mr, theta))
    free = mr.free
    jac = full[free][:, free] if len(free) < 2 else full
    for k, joint in enumerate(mr.joints):
        jac[k, k] += c1 * joint.damping + joint.parallel_stiffness + joint.series_stiffness
    return jac


GEOMETRY_TOLERANCE = 1e-7
"""The wake's body-frame geometry of a step is recomputed when the converged free coordinates
differ from those it was computed at by more than this many chords (sway) or radians (yaw)."""


def _converge(mr: _March, i: int, y: FloatArray, geo: StepGeometry) -> tuple[_Trial, int]:
    """Newton iteration of the joint equations at step i with the wake geometry ``geo``.

    The Jacobian is the exact added-mass one of :func:`_base_jacobian` at the trial yaw plus a
    correction (new vortex's Kutta strength, velocity-dependent terms) measured by finite
    differences at the first steps and kept current by Broyden's rank-one update.
    """
    scale = _scales(mr)
    tr = _trial(mr, i, y, geo)
    base = _base_jacobian(mr, i, float(tr.x[YAW]))
    if mr.jacobian is None or i <= 2:  # BDF1 at step 1, BDF2 from step 2
        mr.jacobian = _fd_jacobian(mr, i, y, tr) - base
    last = math.inf
    for it in range(1, mr.coupled.max_iterations + 1):
        jac = base + mr.jacobian
        dy = _solve(jac, -tr.residual)
        size = max(abs(float(d)) / sc for d, sc in zip(dy, scale, strict=True))
        if size < mr.coupled.tolerance:
            return tr, it
        if size > 0.1 * last:  # slow: measure the correction again here
            mr.jacobian = _fd_jacobian(mr, i, y, tr) - base
            jac = base + mr.jacobian
            dy = _solve(jac, -tr.residual)
        new = _trial(mr, i, y + dy, geo)
        dr = new.residual - tr.residual
        mr.jacobian = mr.jacobian + np.outer(dr - jac @ dy, dy) / float(dy @ dy)  # Broyden
        y, tr, last = y + dy, new, size
    raise not_converged(i, float(mr.time[i]), mr.coupled.max_iterations, last)


def not_converged(step: int, time: float, iterations: int, last: float) -> DivergenceError:
    """The error of a step ``step`` at ``time`` [s] whose iteration did not converge in
    ``iterations``, its last update ``last`` [chords or rad]."""
    return DivergenceError(
        f"the coupled foil-spring-water step {step} (t = {time:.6g} s) did not converge in "
        f"{iterations} iterations (last update {last:.3g}): the free joint's response is "
        "violent or unstable")


def yaw_diverged(step: int, time: float, yaw: float) -> DivergenceError:
    """The error of a step ``step`` at ``time`` [s] whose yaw [rad] reached 90 deg."""
    return DivergenceError(f"the foil's yaw reached {math.degrees(yaw):.1f} deg at step {step} "
                           f"(t = {time:.6g} s): the free joint's response diverged")


def _newton(mr: _March, i: int, y: FloatArray, pose: Pose) -> tuple[_Trial, int]:
    """Solve step i from the prediction ``y`` (at ``pose``); return the trial and iterations.

    The wake geometry is computed at the predicted pose, and once more at the converged one if
    that moved by more than :data:`GEOMETRY_TOLERANCE`.
    """
    tr, iterations = _converge(mr, i, y, _geometry_at(mr, pose))
    free = mr.free
    moved = np.abs(tr.x[free] - y) / _scales(mr)
    if float(np.max(moved)) > GEOMETRY_TOLERANCE:
        mr.geometry_updates += 1
        tr, more = _converge(mr, i, tr.x[free], _geometry_at(mr, tr.pose))
        iterations += more
    return tr, iterations


def _commit(mr: _March, i: int, tr: _Trial) -> None:
    """Store the converged step and shed its vortex."""
    foil, wake, geo = mr.foil, mr.wake, tr.geometry
    mr.x[i], mr.v[i], mr.a[i] = tr.x, tr.v, tr.a
    if geo.hits:
        wake.hits += geo.hits
        wake.z = to_inertial(geo.z_body, geo.pose)
    wake.z = np.append(wake.z, to_inertial(np.array([geo.z_new]), tr.pose))
    wake.gamma = np.append(wake.gamma, tr.g_new)
    wake.leading = np.append(wake.leading, False)
    zeta = np.append(geo.zeta, geo.zeta_new)
    mr.p_hist[i], mr.l_hist[i] = tr.p, tr.lp
    mr.fy[i], mr.mom[i] = tr.force_y, tr.moment
    mr.shed[i] = tr.g_new
    mr.res[i] = np.abs(tr.residual)
    mr.slip = trailing_edge_slip(foil, zeta, wake.gamma, tr.pose)
    mr.suction[i] = lesp(foil, zeta, wake.gamma, tr.pose, mr.settings.speed)
    check_finite(i, float(mr.time[i]), wake.z, tr.p, tr.lp, mr.slip, tr.x)
    if abs(tr.x[YAW]) >= 0.5 * math.pi:
        raise yaw_diverged(i, float(mr.time[i]), float(tr.x[YAW]))
    if mr.observer is not None:
        mr.observer(i, tr.pose, zeta, wake.gamma, np.zeros(wake.gamma.size, bool))
    if i in mr.settings.snapshot_steps:
        mr.snaps.append(WakeSnapshot(float(mr.time[i]), wake.z.copy(), wake.gamma.copy(),
                                     to_inertial(outline(foil.cmap), tr.pose)))


def _step(mr: _March, i: int) -> int:
    """Advance the wake to step i and solve the coupled equations there; return iterations."""
    st = mr.settings
    y0 = _predict(mr, i)
    x, v, _ = _kinematics(mr, i, y0)
    predicted = _pose(mr, i, x, v)
    previous = _pose(mr, i - 1, mr.x[i - 1], mr.v[i - 1])
    advance(mr.foil, mr.wake, (previous, predicted), st)
    if st.merge is not None:
        jump = merge(mr.foil, mr.wake, predicted, st)
        mr.p_offset += jump[0]
        mr.l_offset += jump[1] + float(np.imag(np.conj(predicted.pivot) * jump[0]))
    tr, iterations = _newton(mr, i, y0, predicted)
    _commit(mr, i, tr)
    return iterations


def initial_joints(motion: Motion, coupled: CoupledSettings,
                   time: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Coordinates, rates and accelerations, shape (n + 1, 2), before the march: the prescribed
    ones from ``motion``, the free ones zero but their initial state; and the actuators'
    positions, shape (2, n + 1) [m, rad]."""
    s = motion.state(time)
    x = np.column_stack([s.heave, s.pitch])
    v = np.column_stack([s.heave_velocity, s.pitch_velocity])
    a = np.column_stack([s.heave_acceleration, s.pitch_acceleration])
    drive_x = np.zeros((2, time.size))
    for j in coupled.free:
        joint = coupled.joints[j]
        assert joint is not None
        x[:, j], v[:, j], a[:, j] = 0.0, 0.0, 0.0
        x[0, j], v[0, j] = joint.initial_position, joint.initial_velocity
        drive_x[j] = joint.actuator_position(time)
    return x, v, a, drive_x


def _start(foil: Foil, motion: Motion, settings: FlowSettings,
           coupled: CoupledSettings) -> _March:
    n = settings.n_steps
    time = settings.time_step * np.arange(n + 1, dtype=np.float64)
    x, v, a, drive_x = initial_joints(motion, coupled, time)
    return _March(foil, settings, coupled, time, x, v, a, WakeState.empty(),
                  np.zeros(n + 1, complex), np.zeros(n + 1), np.zeros(n + 1), np.zeros(n + 1),
                  np.zeros((n + 1, len(coupled.free))), np.zeros(n + 1), drive_x,
                  settings.speed, kutta_basis(foil), suction=np.zeros(n + 1))


def march_python(foil: Foil, motion: Motion, settings: FlowSettings, coupled: CoupledSettings,
                 progress: Callable[[float], None] | None,
                 observer: Observer | None) -> tuple[_March, NDArray[np.int64]]:
    """The coupled march in Python over every step; its state and each step's iterations.

    Raises
    ------
    caudal.errors.DivergenceError
        Non-finite state, a yaw beyond 90 deg, or a step whose iteration does not converge.
    """
    mr = _start(foil, motion, settings, coupled)
    mr.observer = observer
    mr.free = list(coupled.free)
    mr.joints = [j for j in coupled.joints if j is not None]
    mr.added = (settings.density * foil.body.added_impulse).tolist()
    n = settings.n_steps
    iterations = np.zeros(n + 1, dtype=np.int64)
    y0 = mr.x[0, list(coupled.free)]
    _commit(mr, 0, _trial(mr, 0, y0, _geometry_at(mr, _pose(mr, 0, mr.x[0], mr.v[0]))))
    every = max(1, n // 100)
    for i in range(1, n + 1):
        iterations[i] = _step(mr, i)
        if progress is not None and (i % every == 0 or i == n):
            progress(i / n)
    return mr, iterations
