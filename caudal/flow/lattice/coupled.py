"""Free joints on a vortex-lattice fin: the lattice and the fin's joints stepped together
(docs/theory.md, sections 7 and 11).

A free sway or yaw is one rigid-body degree of freedom of the whole fin; the joint obeys

    F_i(h, theta) = Y + F_a,     M_i(h, theta) = M + M_a

(the founding paper's Eqs. 14 and 20 for the fin's inertia) with the whole fin's mass and moment
of inertia about the pivot, the lattice's whole-fin loads ``Y`` and ``M`` and the drive load of
:class:`caudal.flow.coupled.FreeJoint` (its springs and damper the whole fin's).

The coupling is the lifting line's (:mod:`caudal.flow.coupled_span`): each step solves the joint
equations together with the lattice at the same instant, by Newton iteration on the free
coordinates, their rates and accelerations by second-order backward differences (BDF2) as the
lattice's ``dGamma/dt``. For trial coordinates the wake's geometry is held (the newest wake row
placed, and the wake's velocity at the fin's points taken, at the pose extrapolated from the
previous steps); given it, the rings' circulations are linear in the fin's velocity, but the
loads are not (the Kutta-Joukowski force is a circulation times a relative velocity, and a yaw
turns the fin in the held wake), hence Newton's iteration rather than one linear solve. A trial
costs a small fraction of the wake's sum (:func:`_step_loads`, the step of
:func:`caudal.flow.lattice.kernels.march`), so the Jacobian is measured by finite differences
at each step and kept current by Broyden's update within it. When the converged pose differs
from the extrapolated one by more than :data:`caudal.flow.coupled.GEOMETRY_TOLERANCE`, the
wake's velocity is taken again at the converged pose and the step converged again. With every
joint prescribed this module is not used (:func:`caudal.flow.lattice.unsteady.simulate_lattice`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numba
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
)
from caudal.flow.joints import joint_records
from caudal.flow.kinematics import MotionState
from caudal.flow.lattice.kernels import (
    _area_vector,
    _bound_velocity,
    _motion_velocity,
    _place,
    _rotate,
    wake_velocity,
)
from caudal.flow.lattice.mesh import Lattice, with_wake_start
from caudal.flow.lattice.unsteady import SHED_FRACTION, LatticeRun

__all__ = ["LatticeCoupledResult", "simulate_lattice_coupled"]

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class LatticeCoupledResult:
    """A lattice fin's run with free joints.

    Attributes
    ----------
    run : LatticeRun
        The lattice's record with the realised motion; its loads are those the joint equations
        balanced (BDF2 of the circulations, as the prescribed march's).
    drive_load, series_load, actuator_position, actuator_velocity : ndarray, shape (2, n)
        As in :class:`caudal.flow.coupled.CoupledResult`, the whole fin's [N, N m, m, rad, m/s,
        rad/s] (0 for a prescribed coordinate).
    iterations : ndarray of int, shape (n,)
        Newton iterations of each step.
    residual : float
        Largest converged residual relative to the RMS of the water's load on the joint [-].
    """

    run: LatticeRun
    drive_load: FloatArray
    series_load: FloatArray
    actuator_position: FloatArray
    actuator_velocity: FloatArray
    iterations: IntArray
    residual: float

    def actuator_power(self) -> FloatArray:
        """Power each actuator delivers through its series spring [W], shape (2, n)."""
        return self.series_load * self.actuator_velocity


@numba.njit(cache=True)
def _step_wake(collocation: FloatArray, mids: FloatArray, shed: FloatArray, wake: FloatArray,
               wake_gamma: FloatArray, n: int, theta: float, x0: float, y0: float
               ) -> FloatArray:
    """Place the newest wake row ``wake[n]`` at the trailing edge of the fin at pivot
    ``(x0, y0)`` [m] and yaw ``theta`` [rad]; return the wake's velocity [m/s] at its
    collocation points and its bound segments' midpoints, ``(rings + segments, 3)``."""
    c, s = math.cos(theta), math.sin(theta)
    wake[n] = _place(shed, c, s, x0, y0)
    points = np.concatenate((_place(collocation, c, s, x0, y0), _place(mids, c, s, x0, y0)))
    return wake_velocity(points, wake, wake_gamma, n)


@numba.njit(cache=True)
def _step_loads(collocation: FloatArray, normal: FloatArray, area: FloatArray,
                center: FloatArray, mids: FloatArray, vectors: FloatArray, leg_plus: IntArray,
                leg_minus: IntArray, leg_te: IntArray, leg_bound: FloatArray,
                inverse: FloatArray, induced: FloatArray, te_gamma: FloatArray,
                previous: FloatArray, order: int, dt: float, pose: FloatArray, speed: float,
                density: float) -> tuple[FloatArray, FloatArray, float]:
    """The rings' circulations [m^2/s], the force [N] (inertial axes) and the z-moment about
    the pivot [N m] of the fin at ``pose = (x0, y0, theta, dh/dt, dtheta/dt)`` [m, m, rad,
    m/s, rad/s] in the wake's velocity ``induced`` (:func:`_step_wake`); ``te_gamma`` the
    newest wake ring's circulations, ``previous`` the two last steps' circulations (newest
    first), ``order`` that of the backward difference of ``dGamma/dt`` (0: none). The step of
    :func:`caudal.flow.lattice.kernels.march` (its notes give the loads)."""
    rings = collocation.shape[0]
    x0, y0, theta, hdot, omega = pose[0], pose[1], pose[2], pose[3], pose[4]
    c, s = math.cos(theta), math.sin(theta)
    pivot = np.array([x0, y0, 0.0])
    points, at = _place(collocation, c, s, x0, y0), _place(mids, c, s, x0, y0)
    kinematic = _motion_velocity(points - pivot, speed, hdot, omega)
    g = inverse @ np.sum((kinematic - induced[:rings]) * _rotate(normal, c, s), axis=1)
    rel = (_rotate(_bound_velocity(leg_bound, g), c, s) + induced[rings:]
           - _motion_velocity(at - pivot, speed, hdot, omega))
    dl = _rotate(vectors, c, s)
    f = np.zeros(3)
    m = 0.0
    for k in range(leg_plus.size):
        st = (g[leg_plus[k]] if leg_plus[k] >= 0 else 0.0) - (
            g[leg_minus[k]] if leg_minus[k] >= 0 else 0.0)
        if leg_te[k] >= 0:
            st -= te_gamma[leg_te[k]]
        fk = density * st * np.cross(rel[k], dl[k])
        f += fk
        m += (at[k, 0] - x0) * fk[1] - (at[k, 1] - y0) * fk[0]
    if order > 0:
        if order == 2:
            rate = (3.0 * g - 4.0 * previous[0] + previous[1]) / (2.0 * dt)
        else:
            rate = (g - previous[0]) / dt
        areas, centres = _rotate(area, c, s), _place(center, c, s, x0, y0)
        for k in range(rings):
            fk = -density * rate[k] * areas[k]
            f += fk
            m += (centres[k, 0] - x0) * fk[1] - (centres[k, 1] - y0) * fk[0]
    return g, f, m


@numba.njit(cache=True)
def _impulse(wake: FloatArray, wake_gamma: FloatArray, n: int, g: FloatArray,
             area: FloatArray, theta: float, density: float, wake_impulse: FloatArray
             ) -> FloatArray:
    """Add the ring shed last step (rows ``n - 1 .. n``) to ``wake_impulse`` [N s] and return
    the fluid's impulse ``rho sum Gamma A`` over the wake and the bound rings [N s]."""
    if n > 0:
        for j in range(wake.shape[1] - 1):
            a = _area_vector(wake[n, j], wake[n - 1, j], wake[n - 1, j + 1], wake[n, j + 1])
            wake_impulse += density * wake_gamma[n - 1, j] * a
    out = wake_impulse.copy()
    areas = _rotate(area, math.cos(theta), math.sin(theta))
    for k in range(g.size):
        out += density * g[k] * areas[k]
    return out


@dataclass
class _March:
    """Mutable state of the marching (private to :func:`simulate_lattice_coupled`)."""

    lattice: Lattice
    inverse: FloatArray
    mids: FloatArray
    vectors: FloatArray
    leg_bound: FloatArray
    speed: float
    density: float
    time: FloatArray
    x: FloatArray
    v: FloatArray
    a: FloatArray
    gamma: FloatArray
    force: FloatArray
    moment: FloatArray
    impulse: FloatArray
    wake: FloatArray
    wake_gamma: FloatArray
    wake_impulse: FloatArray
    res: FloatArray
    drive_x: FloatArray
    coupled: CoupledSettings
    free: list[int]
    scales: FloatArray

    @property
    def dt(self) -> float:
        return float(self.time[1] - self.time[0])


@dataclass(frozen=True)
class _Trial:
    x: FloatArray
    v: FloatArray
    a: FloatArray
    gamma: FloatArray
    force: FloatArray
    moment: float
    residual: FloatArray


def _ddt(hist: FloatArray, i: int, new: float, dt: float) -> float:
    """Backward-difference rate at step i (BDF2; BDF1 at step 1)."""
    if i >= 2:
        return float((3.0 * new - 4.0 * hist[i - 1] + hist[i - 2]) / (2.0 * dt))
    return float((new - hist[i - 1]) / dt)


def _kinematics(mr: _March, i: int, y: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(h, theta), rates and accelerations at step i for free coordinates ``y`` (BDF2)."""
    x, v, a = mr.x[i].copy(), mr.v[i].copy(), mr.a[i].copy()
    if i == 0:
        return x, v, a
    for k, j in enumerate(mr.free):
        x[j] = float(y[k])
        v[j] = _ddt(mr.x[:, j], i, x[j], mr.dt)
        a[j] = _ddt(mr.v[:, j], i, v[j], mr.dt)
    return x, v, a


def _trial(mr: _March, i: int, y: FloatArray, induced: FloatArray) -> _Trial:
    """Circulations, loads and the joint residual at step i for trial coordinates ``y`` in
    the held wake velocity ``induced``."""
    lat = mr.lattice
    x, v, a = _kinematics(mr, i, y)
    pose = np.array([mr.speed * mr.time[i], x[SWAY], x[YAW], v[SWAY], v[YAW]])
    te = mr.wake_gamma[i - 1] if i > 0 else np.zeros(lat.spanwise)
    previous = mr.gamma[[max(i - 1, 0), max(i - 2, 0)]]
    g, f, m = _step_loads(lat.collocation, lat.normal, lat.area, lat.center, mr.mids,
                          mr.vectors, lat.leg_plus, lat.leg_minus, lat.leg_te, mr.leg_bound,
                          mr.inverse, induced, te, previous, min(i, 2), mr.dt, pose,
                          mr.speed, mr.density)
    inertial = _inertial(mr.coupled.inertia, x, v, a)
    fluid = (float(f[1]), float(m))
    res = np.empty(len(mr.free))
    for k, j in enumerate(mr.free):
        joint = mr.coupled.joints[j]
        assert joint is not None
        drive = (-joint.parallel_stiffness * x[j] - joint.damping * v[j]
                 + joint.series_stiffness * (mr.drive_x[j, i] - x[j]))
        res[k] = inertial[j] - fluid[j] - drive
    return _Trial(x, v, a, g, f, float(m), res)


def _geometry(mr: _March, i: int, x: FloatArray) -> FloatArray:
    """Place the newest wake row for the pose ``x`` = (h, theta) and take the wake's velocity
    at the fin's points there."""
    lat = mr.lattice
    return _step_wake(lat.collocation, mr.mids, lat.shed, mr.wake, mr.wake_gamma, i,
                      float(x[YAW]), mr.speed * float(mr.time[i]), float(x[SWAY]))


def _fd_jacobian(mr: _March, i: int, y: FloatArray, tr: _Trial,
                 induced: FloatArray) -> FloatArray:
    jac = np.empty((y.size, y.size))
    for k in range(y.size):
        yk = y.copy()
        yk[k] += 1e-6 * mr.scales[k]
        jac[:, k] = (_trial(mr, i, yk, induced).residual - tr.residual) / (1e-6 * mr.scales[k])
    return jac


def _converge(mr: _March, i: int, y: FloatArray, induced: FloatArray) -> tuple[_Trial, int]:
    """Newton iteration of the joint equations at step i with the wake's velocity held."""
    tr = _trial(mr, i, y, induced)
    jac = _fd_jacobian(mr, i, y, tr, induced)
    last = math.inf
    for it in range(1, mr.coupled.max_iterations + 1):
        dy = _solve(jac, -tr.residual)
        size = float(np.max(np.abs(dy) / mr.scales))
        if size < mr.coupled.tolerance:
            return tr, it
        if size > 0.1 * last:  # not converging fast: measure the Jacobian again
            jac = _fd_jacobian(mr, i, y, tr, induced)
            dy = _solve(jac, -tr.residual)
        new = _trial(mr, i, y + dy, induced)
        jac = jac + np.outer(new.residual - tr.residual - jac @ dy, dy) / float(dy @ dy)
        y, tr, last = y + dy, new, size
    raise DivergenceError(
        f"the coupled fin-spring-water step {i} (t = {mr.time[i]:.6g} s) of the vortex lattice "
        f"did not converge in {mr.coupled.max_iterations} iterations (last update "
        f"{last:.3g}): the free joint's response is violent or unstable")


def _predict(mr: _March, i: int) -> FloatArray:
    """Free coordinates at step i extrapolated from up to five previous steps."""
    if i == 1:
        return np.asarray(mr.x[0, mr.free] + mr.dt * mr.v[0, mr.free])
    weights = _EXTRAPOLATION[min(i, 5)]
    rows = mr.x[i - len(weights):i, mr.free]
    return np.asarray(np.asarray(weights[::-1]) @ rows)


def _step(mr: _March, i: int) -> int:
    """Solve the joints with the lattice at step i and shed the wake's newest ring."""
    if i == 0:  # the initial state is given
        y = mr.x[0, mr.free]
        _accept(mr, 0, _trial(mr, 0, y, _geometry(mr, 0, mr.x[0])))
        return 0
    y0 = _predict(mr, i)
    x, _, _ = _kinematics(mr, i, y0)
    tr, iterations = _converge(mr, i, y0, _geometry(mr, i, x))
    if float(np.max(np.abs(tr.x[mr.free] - y0) / mr.scales)) > GEOMETRY_TOLERANCE:
        tr, more = _converge(mr, i, tr.x[mr.free], _geometry(mr, i, tr.x))
        iterations += more
    _accept(mr, i, tr)
    return iterations


def _accept(mr: _March, i: int, tr: _Trial) -> None:
    """Store the converged step and shed the wake ring of its trailing-edge circulations."""
    mr.x[i], mr.v[i], mr.a[i] = tr.x, tr.v, tr.a
    mr.gamma[i], mr.force[i], mr.moment[i] = tr.gamma, tr.force, tr.moment
    mr.res[i] = np.abs(tr.residual)
    mr.impulse[i] = _impulse(mr.wake, mr.wake_gamma, i, tr.gamma, mr.lattice.area,
                             float(tr.x[YAW]), mr.density, mr.wake_impulse)
    mr.wake_gamma[i] = tr.gamma[mr.lattice.rings - mr.lattice.spanwise:]
    t = float(mr.time[i])
    if not (np.all(np.isfinite(tr.x)) and np.all(np.isfinite(tr.force))):
        raise DivergenceError(f"the vortex lattice's state is not finite at step {i} "
                              f"(t = {t:.6g} s): the free joint's response diverged")
    if abs(tr.x[YAW]) >= 0.5 * math.pi:
        raise DivergenceError(f"the fin's yaw reached {math.degrees(tr.x[YAW]):.1f} deg at "
                              f"step {i} (t = {t:.6g} s): the free joint's response diverged")


def _start(lattice: Lattice, state: MotionState, speed: float, density: float,
           time_step: float, coupled: CoupledSettings) -> _March:
    """The marching's state: prescribed coordinates from the motion, free ones from their
    joints' initial state."""
    n, rings, cols = state.heave.size, lattice.rings, lattice.spanwise
    time = time_step * np.arange(n, dtype=np.float64)
    legs = lattice.legs
    mr = _March(lattice, np.asarray(np.linalg.inv(lattice.influence()), dtype=np.float64),
                np.ascontiguousarray(0.5 * (legs[:, 0] + legs[:, 1])),
                np.ascontiguousarray(legs[:, 1] - legs[:, 0]), lattice.leg_velocities(),
                float(speed), float(density), time,
                np.column_stack([state.heave, state.pitch]),
                np.column_stack([state.heave_velocity, state.pitch_velocity]),
                np.column_stack([state.heave_acceleration, state.pitch_acceleration]),
                np.zeros((n, rings)), np.zeros((n, 3)), np.zeros(n), np.zeros((n, 3)),
                np.zeros((n + 1, cols + 1, 3)), np.zeros((n, cols)), np.zeros(3),
                np.zeros((n, len(coupled.free))), np.zeros((2, n)), coupled,
                list(coupled.free),
                np.array([lattice.planform.root_chord if j == SWAY else 1.0
                          for j in coupled.free]))
    for j in mr.free:
        joint = coupled.joints[j]
        assert joint is not None
        mr.x[:, j] = mr.v[:, j] = mr.a[:, j] = 0.0
        mr.x[0, j], mr.v[0, j] = joint.initial_position, joint.initial_velocity
        mr.drive_x[j] = joint.actuator_position(time)
    return mr


def simulate_lattice_coupled(lattice: Lattice, state: MotionState, speed: float,
                             density: float, time_step: float, coupled: CoupledSettings,
                             progress: Callable[[float], None] | None = None,
                             shed_fraction: float | None = SHED_FRACTION
                             ) -> LatticeCoupledResult:
    """March the fin of ``lattice`` whose free joints move with the flow (module notes).

    Parameters
    ----------
    lattice : Lattice
    state : MotionState
        The prescribed coordinates at the instants ``k dt``, ``k = 0 .. n - 1`` (those of free
        joints are ignored); n >= 2.
    speed, density : float
        U [m/s] (> 0), rho [kg/m^3] (> 0).
    time_step : float
        dt [s] (> 0).
    coupled : CoupledSettings
        The whole fin's inertia (:class:`caudal.flow.coupled.FoilInertia` in [kg], [kg m^2]
        about the pivot, [m]) and its free joints, springs and damper the whole fin's.
    progress : callable, optional
        Called with the fraction of steps done.
    shed_fraction : float or None
        Where the wake starts behind the trailing edge, as a fraction of ``U dt``, as in
        :func:`caudal.flow.lattice.unsteady.simulate_lattice` (None keeps ``lattice`` as
        built).

    Raises
    ------
    caudal.errors.DivergenceError
        Non-finite state, a yaw beyond 90 deg, or a step whose iteration does not converge.
    ValueError
        No free joint, or bad speed, density, time step or number of instants.
    """
    if not coupled.free:
        raise ValueError("no free joint: use caudal.flow.lattice.unsteady.simulate_lattice")
    n = state.heave.size
    if not (speed > 0 and density > 0 and time_step > 0 and n >= 2):
        raise ValueError("speed, density and time step must be > 0 and the instants >= 2")
    if shed_fraction is not None and not 0 < shed_fraction <= 1:
        raise ValueError(f"shed_fraction must be in (0, 1], not {shed_fraction!r}")
    if shed_fraction is not None:
        lattice = with_wake_start(lattice, shed_fraction * speed * time_step)
    mr = _start(lattice, state, speed, density, time_step, coupled)
    iterations = np.zeros(n, dtype=np.int64)
    every = max(1, n // 100)
    for i in range(n):
        iterations[i] = _step(mr, i)
        if progress is not None and (i % every == 0 or i == n - 1):
            progress((i + 1) / n)
    for j in mr.free:
        mr.a[0, j] = mr.a[1, j]
    return _finish(mr, iterations)


def _finish(mr: _March, iterations: IntArray) -> LatticeCoupledResult:
    x, v, a, t = mr.x, mr.v, mr.a, mr.time
    run = LatticeRun(mr.lattice, t, x[:, SWAY].copy(), v[:, SWAY].copy(), a[:, SWAY].copy(),
                     x[:, YAW].copy(), v[:, YAW].copy(), a[:, YAW].copy(), mr.force[:, 0].copy(),
                     mr.force[:, 1].copy(), mr.moment.copy(),
                     mr.impulse[:, 0] + 1j * mr.impulse[:, 1], mr.gamma)
    xa, va, series, drive, rel = joint_records(mr.coupled, t, x, v, mr.force[:, 1], mr.moment,
                                               mr.res)
    return LatticeCoupledResult(run, drive, series, xa, va, iterations, rel)
