"""The coupled march of free joints compiled: every step of :func:`caudal.flow.coupled.
simulate_coupled`, its Newton iteration included, in one numba loop over plain arrays.

Same algorithm and order of operations as the Python march (:mod:`caudal.flow.coupled_newton`,
its readable twin): the prediction of the free coordinates by extrapolation from the last five
steps, the wake's Heun step to the predicted pose and its far-wake merging there, the
position-dependent part of the step at that pose (:func:`caudal.flow.march.step_geometry`), the
Newton iteration of the joint equations (Eqs. 12-17, 20-21 with the fluid load from the BDF2
difference of the impulse) with the exact added-mass Jacobian plus a correction measured by
finite differences at the first steps and kept current by Broyden's update, and the geometry
again at the converged pose when it moved by more than ``GEOMETRY_TOLERANCE``. The step's pieces
(maps, the wake's velocities, merging, the impulse's series) are the inline ones of
:mod:`caudal.flow.compiled`.

The wake is a :class:`caudal.flow.compiled.MarchState`; the joints' state is a
:class:`JointState`. One call advances both over a range of steps (:func:`coupled_range`); the
Python level runs between ranges only (observer, snapshots, progress, errors). What the
prescribed compiled march does not cover (:func:`caudal.flow.compiled.compilable`) stays on the
Python march.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numba
import numpy as np
from numpy.typing import NDArray

from caudal.flow import compiled
from caudal.flow.compiled import (
    _circle_dw,
    _d2z,
    _dz,
    _finite,
    _laurent,
    _locate,
    _merge_step,
    _motion,
    _point_sum,
    _velocity,
    _weighted,
    _z,
    _zeta,
)
from caudal.flow.march import FlowSettings, Foil

if TYPE_CHECKING:
    from caudal.flow.coupled import CoupledSettings

__all__ = ["JointState", "new_joints", "coupled_scalars", "coupled_range", "OK", "DIVERGED",
           "NEEDS_TREE", "YAW_LIMIT", "NO_CONVERGENCE"]

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

OK, DIVERGED, NEEDS_TREE = compiled.OK, compiled.DIVERGED, compiled.NEEDS_TREE
YAW_LIMIT, NO_CONVERGENCE = 3, 4
"""Status of :func:`coupled_range` beyond :mod:`caudal.flow.compiled`'s: the yaw reached 90 deg
at step ``bad_step``, or its Newton iteration did not converge (``reals[4]``: the last update)."""

_TWO_PI_I = 2j * np.pi
_SWAY, _YAW = 0, 1
# the layout of a trial (one evaluation of the joint equations) in a float array
_X, _V, _A = 0, 2, 4  # coordinates, rates, accelerations (sway, yaw)
_ORIGIN, _ROT, _VEL, _OMEGA, _PIVOT, _PIVOT_VEL = 6, 8, 10, 12, 13, 15  # the pose
_G, _P, _LP, _FY, _MOM, _RES = 17, 18, 20, 21, 22, 23  # Kutta strength, impulse, loads, residual
_TRIAL = 25
# the layout of a step's geometry (caudal.flow.march.StepGeometry) in a complex array: the pose
# it was computed at, the new vortex, the wake's share of the impulse and the new vortex's per
# unit circulation; then reals stored as complex: the Kutta condition's wake and unit terms, the
# angular impulse's, the vortices pushed out
_G_ORIGIN, _G_ROT, _G_ZETA_NEW, _G_Z_NEW, _G_P_WAKE, _G_P_UNIT = 0, 1, 2, 3, 4, 5
_G_KUTTA_WAKE, _G_KUTTA_UNIT, _G_L_WAKE, _G_L_UNIT, _G_HITS = 6, 7, 8, 9, 10
_GEOMETRY = 11
GEOMETRY_TOLERANCE = 1e-7
"""As :data:`caudal.flow.coupled_newton.GEOMETRY_TOLERANCE` (chords or radians)."""


@dataclass
class JointState:
    """The joints' histories of a compiled coupled march (mutated in place by the march).

    ``x``, ``v``, ``a``: sway and yaw [m, rad], their rates and accelerations per step, shape
    (n + 1, 2), the prescribed coordinates filled in beforehand; ``fy``, ``mom``: Y [N/m] and M
    [N m/m] as the march used them; ``res``: each free joint's converged residual [N/m, N m/m],
    shape (n + 1, free); ``iterations`` per step; ``jacobian``: the Broyden correction of the
    Jacobian kept from step to step; ``reals``: the last update of a step that did not converge;
    ``geometry_updates``: steps whose geometry was computed again (``ints[0]``).
    """

    x: FloatArray
    v: FloatArray
    a: FloatArray
    fy: FloatArray
    mom: FloatArray
    res: FloatArray
    iterations: IntArray
    jacobian: FloatArray
    reals: FloatArray
    ints: IntArray


def new_joints(x: FloatArray, v: FloatArray, a: FloatArray, n_free: int) -> JointState:
    """The joint state before step 0 from the coordinates' initial histories (copied)."""
    n = x.shape[0]
    return JointState(np.ascontiguousarray(x, np.float64).copy(),
                      np.ascontiguousarray(v, np.float64).copy(),
                      np.ascontiguousarray(a, np.float64).copy(), np.zeros(n), np.zeros(n),
                      np.zeros((n, n_free)), np.zeros(n, np.int64), np.zeros((2, 2)),
                      np.zeros(1), np.zeros(1, np.int64))


def coupled_scalars(foil: Foil, settings: FlowSettings, coupled: CoupledSettings,
                    basis: tuple[complex, complex, complex]) -> tuple[FloatArray, IntArray,
                                                                      FloatArray, ComplexArray]:
    """The joints as the compiled march takes them: the scalars (mass [kg/m], inertia about the
    pivot [kg m^2/m], x_G [m], tolerance, chord [m], inertial origin re, im [m]), the free
    joints' indices, their parallel stiffness, damping and series stiffness (rows), and the Kutta
    condition's body-motion basis (:func:`caudal.flow.march.kutta_basis`)."""
    inert = coupled.inertia
    scalars = np.array([inert.mass, inert.inertia, inert.x_cg, coupled.tolerance, foil.chord,
                        settings.origin.real, settings.origin.imag, float(coupled.max_iterations)])
    free = np.array(coupled.free, np.int64)
    springs = np.array([[j.parallel_stiffness, j.damping, j.series_stiffness]
                        for j in coupled.joints if j is not None], dtype=np.float64)
    return scalars, free, springs, np.array(basis, np.complex128)


def coupled_range(state: compiled.MarchState, joints: JointState,
                  body: tuple[FloatArray, ComplexArray, ComplexArray, FloatArray],
                  scalars: tuple[FloatArray, IntArray, FloatArray, ComplexArray],
                  time: FloatArray, drive_x: FloatArray, first: int, last: int) -> int:
    """Advance the coupled march over steps ``first .. last`` (inclusive); return the status.

    ``time`` [s] of every step; ``drive_x``: the actuators' positions, shape (2, n + 1).
    """
    compiled._load_shared_kernels()
    sc, c, h, added = body
    _coupled(state.z, state.gamma, state.zeta, state.ints, state.reals, state.impulse,
             state.angular_impulse, state.shed, state.suction, sc, c, h, added, joints.x,
             joints.v, joints.a, joints.fy, joints.mom, joints.res, joints.iterations,
             joints.jacobian, joints.reals, joints.ints, *scalars, time, drive_x, first, last)
    return int(state.ints[3])


# ------------------------------------------------------------------------------------------------
# one trial of the free coordinates (caudal.flow.coupled_newton._trial)
# ------------------------------------------------------------------------------------------------


@numba.njit(inline="always")
def _put(tr: FloatArray, k: int, value: complex) -> None:  # pragma: no cover - compiled
    tr[k], tr[k + 1] = value.real, value.imag


@numba.njit(inline="always")
def _get(tr: FloatArray, k: int) -> complex:  # pragma: no cover - compiled
    return complex(tr[k], tr[k + 1])


@numba.njit(inline="always")
def _kinematics(x: FloatArray, v: FloatArray, a: FloatArray, free: IntArray, i: int,
                y: FloatArray, dt: float, tr: FloatArray) -> None:  # pragma: no cover - compiled
    """Coordinates, rates and accelerations at step i for free coordinates ``y`` into the trial
    ``tr`` (BDF2, first order at step 1; step 0 takes the initial state)."""
    for j in range(2):
        tr[_X + j], tr[_V + j], tr[_A + j] = x[i, j], v[i, j], a[i, j]
    if i == 0:
        return
    for k in range(free.size):
        j = free[k]
        yk = y[k]
        if i >= 2:
            vk = (3.0 * yk - 4.0 * x[i - 1, j] + x[i - 2, j]) / (2.0 * dt)
            ak = (3.0 * vk - 4.0 * v[i - 1, j] + v[i - 2, j]) / (2.0 * dt)
        else:
            vk = (yk - x[0, j]) / dt
            ak = (vk - v[0, j]) / dt
        tr[_X + j], tr[_V + j], tr[_A + j] = yk, vk, ak


@numba.njit(inline="always")
def _pose(tr: FloatArray, t: float, speed: float, origin: complex,
          pivot_x: float) -> None:  # pragma: no cover - compiled
    """The pose of the trial's coordinates and rates at time ``t`` [s] (coupled_newton._pose)."""
    theta, omega = tr[_X + _YAW], tr[_V + _YAW]
    rot = complex(math.cos(theta), math.sin(theta))
    pivot = origin + complex(speed * t, tr[_X + _SWAY])
    pivot_vel = complex(speed, tr[_V + _SWAY])
    arm = rot * pivot_x
    vel_inertial = pivot_vel - 1j * omega * arm
    _put(tr, _ORIGIN, pivot - arm)
    _put(tr, _ROT, rot)
    _put(tr, _VEL, vel_inertial / rot)
    tr[_OMEGA] = omega
    _put(tr, _PIVOT, pivot)
    _put(tr, _PIVOT_VEL, pivot_vel)


@numba.njit(cache=True)
def _trial(i: int, y: FloatArray, geo: ComplexArray, x: FloatArray, v: FloatArray,
           a: FloatArray, free: IntArray, springs: FloatArray, cs: FloatArray,
           basis: ComplexArray, added: FloatArray, sc: FloatArray, t: float, reals: FloatArray,
           p_hist: ComplexArray, l_hist: FloatArray, drive: FloatArray,
           tr: FloatArray) -> None:  # pragma: no cover - compiled
    """Kutta strength, impulse, loads and joint residual at step i for trial ``y`` into ``tr``
    (coupled_newton._trial): the wake through the geometry ``geo``, the body's velocity exact;
    ``added`` is rho times the added-impulse matrix, ``drive`` the actuators' positions."""
    a_r, pivot_x, dt, speed = sc[2], sc[3], sc[4], sc[7]
    _kinematics(x, v, a, free, i, y, dt, tr)
    _pose(tr, t, speed, complex(cs[5], cs[6]), pivot_x)
    vel, omega, rot = _get(tr, _VEL), tr[_OMEGA], _get(tr, _ROT)
    zte = complex(-a_r, 0.0)
    # march.shed_strength: the Kutta condition, affine in the body's velocity
    motion = vel.conjugate() * basis[0] + vel * basis[1] + omega * basis[2]
    g_new = -((1j * zte * motion).real + geo[_G_KUTTA_WAKE].real) / geo[_G_KUTTA_UNIT].real
    # march.geometry_impulse
    q0, q1, q2 = vel.real, vel.imag, omega
    pm0 = added[0, 0] * q0 + added[0, 1] * q1 + added[0, 2] * q2
    pm1 = added[1, 0] * q0 + added[1, 1] * q1 + added[1, 2] * q2
    pm2 = added[2, 0] * q0 + added[2, 1] * q1 + added[2, 2] * q2
    p = rot * (complex(pm0, pm1) + geo[_G_P_WAKE] + g_new * geo[_G_P_UNIT])
    arm = -rot * pivot_x
    lp = pm2 + geo[_G_L_WAKE].real + g_new * geo[_G_L_UNIT].real + (arm.conjugate() * p).imag
    p_off = complex(reals[1], reals[2])
    p += p_off
    lp += reals[3] - (_get(tr, _PIVOT).conjugate() * p_off).imag
    fy, mom = 0.0, 0.0
    if i > 0:  # the fluid's load, Y = -dP/dt, M = -dL_p/dt - Im(conj(V_p) P), backward differences
        if i >= 2:
            dp = (3.0 * p - 4.0 * p_hist[i - 1] + p_hist[i - 2]) / (2.0 * dt)
            dl = (3.0 * lp - 4.0 * l_hist[i - 1] + l_hist[i - 2]) / (2.0 * dt)
        else:
            dp = (p - p_hist[i - 1]) / dt
            dl = (lp - l_hist[i - 1]) / dt
        fy = -dp.imag
        mom = -dl - (_get(tr, _PIVOT_VEL).conjugate() * p).imag
    tr[_G], tr[_LP], tr[_FY], tr[_MOM] = g_new, lp, fy, mom
    _put(tr, _P, p)
    # the foil's inertia, Eqs. (14), (20), and the drive, Eqs. (20)-(21)
    m, inertia, xg = cs[0], cs[1], cs[2]
    cos, sin = math.cos(tr[_X + _YAW]), math.sin(tr[_X + _YAW])
    f_i = m * tr[_A + _SWAY] + m * xg * (tr[_A + _YAW] * cos - tr[_V + _YAW] ** 2 * sin)
    m_i = inertia * tr[_A + _YAW] + m * xg * tr[_A + _SWAY] * cos
    for k in range(free.size):
        j = free[k]
        xj, vj = tr[_X + j], tr[_V + j]
        load = -springs[k, 0] * xj - springs[k, 1] * vj + springs[k, 2] * (drive[j] - xj)
        tr[_RES + k] = (f_i - fy - load) if j == _SWAY else (m_i - mom - load)


@numba.njit(cache=True)
def _geometry(z: ComplexArray, gamma: FloatArray, n: int, origin: complex, rot: complex,
              slip: float, sc: FloatArray, h: ComplexArray, zeta: ComplexArray,
              z_body: ComplexArray, geo: ComplexArray) -> None:  # pragma: no cover - compiled
    """march.step_geometry at the pose (``origin``, ``rot``) into ``zeta``, ``z_body`` and
    ``geo``; ``slip`` [m/s] of the step before (the "local" release rule); ``z`` unchanged."""
    lam, off, a, dt, rf, speed, rho = sc[0], sc[1], sc[2], sc[4], sc[6], sc[7], sc[8]
    hits = _locate(z, n, origin, rot, lam, off, a, zeta, z_body, False)
    zte = complex(-a, 0.0)
    z_new = _z(zte, lam, off) - rf * max(slip, 0.05 * speed) * dt
    zeta_new = _zeta(z_new, lam, off)
    image_new = a**2 / zeta_new.conjugate()
    b_term = (1.0 / (zte - zeta_new) - 1.0 / (zte - image_new)) / _TWO_PI_I
    kutta_wake, p_wake, l_wake = 0.0, 0j, 0.0
    if n:
        a_wake = _point_sum(zte, zeta, gamma, n, a, 1) / _TWO_PI_I
        kutta_wake = (1j * zte * a_wake).real
        for k in range(n):
            zk = zeta[k]
            p_wake += -1j * rho * gamma[k] * (zk - a**2 / zk.conjugate())
            hk = h[0].real + 2.0 * _laurent(h, zk).real
            l_wake += -0.5 * rho * gamma[k] * (abs(z_body[k]) ** 2 - hk)
    h_new = h[0].real + 2.0 * _laurent(h, zeta_new).real
    geo[_G_ORIGIN], geo[_G_ROT], geo[_G_ZETA_NEW], geo[_G_Z_NEW] = origin, rot, zeta_new, z_new
    geo[_G_P_WAKE], geo[_G_P_UNIT] = p_wake, -1j * rho * (zeta_new - image_new)
    geo[_G_KUTTA_WAKE], geo[_G_KUTTA_UNIT] = kutta_wake, (1j * zte * b_term).real
    geo[_G_L_WAKE], geo[_G_L_UNIT] = l_wake, -0.5 * rho * (abs(z_new) ** 2 - h_new)
    geo[_G_HITS] = float(hits)


# ------------------------------------------------------------------------------------------------
# the Newton iteration (caudal.flow.coupled_newton._converge)
# ------------------------------------------------------------------------------------------------


@numba.njit(inline="always")
def _base_jacobian(i: int, theta: float, dt: float, cs: FloatArray, added: FloatArray,
                   pivot_x: float, free: IntArray, springs: FloatArray,
                   out: FloatArray) -> None:  # pragma: no cover - compiled
    """coupled_newton._base_jacobian: ``(9/(4 dt^2)) (M_foil + M_added) + (3/(2 dt)) c +
    (k + k_s)`` (first order at step 1), the added mass exact at yaw ``theta`` [rad]."""
    c2, c1 = (2.25 / dt**2, 1.5 / dt) if i >= 2 else (1.0 / dt**2, 1.0 / dt)
    m, xg = cs[0], cs[2]
    coupling = m * xg * math.cos(theta)
    foil = ((m, coupling), (coupling, cs[1]))
    rot = complex(math.cos(theta), math.sin(theta))
    arm = -rot * pivot_x
    full = np.empty((2, 2))
    for col in range(2):  # added_mass_matrix: d(P_Y, L_p)/d(hdot, thetadot)
        dq = (rot.imag, rot.real, 0.0) if col == 0 else (0.0, -pivot_x, 1.0)
        pm0 = added[0, 0] * dq[0] + added[0, 1] * dq[1] + added[0, 2] * dq[2]
        pm1 = added[1, 0] * dq[0] + added[1, 1] * dq[1] + added[1, 2] * dq[2]
        pm2 = added[2, 0] * dq[0] + added[2, 1] * dq[1] + added[2, 2] * dq[2]
        p = rot * complex(pm0, pm1)
        full[0, col] = c2 * (foil[0][col] + p.imag)
        full[1, col] = c2 * (foil[1][col] + (pm2 + (arm.conjugate() * p).imag))
    for r in range(free.size):
        for col in range(free.size):
            out[r, col] = full[free[r], free[col]]
        out[r, r] += c1 * springs[r, 1] + springs[r, 0] + springs[r, 2]


@numba.njit(inline="always")
def _solve(jac: FloatArray, rhs: FloatArray, nf: int,
           out: FloatArray) -> None:  # pragma: no cover - compiled
    """``jac^-1 rhs`` for the 1 x 1 or 2 x 2 joint system (closed form)."""
    if nf == 1:
        out[0] = rhs[0] / jac[0, 0]
        return
    det = jac[0, 0] * jac[1, 1] - jac[0, 1] * jac[1, 0]
    out[0] = (jac[1, 1] * rhs[0] - jac[0, 1] * rhs[1]) / det
    out[1] = (jac[0, 0] * rhs[1] - jac[1, 0] * rhs[0]) / det


@numba.njit(inline="always")
def _predict(x: FloatArray, v: FloatArray, free: IntArray, i: int, dt: float,
             out: FloatArray) -> None:  # pragma: no cover - compiled
    """Free coordinates at step i extrapolated from up to five previous steps (binomial
    weights, oldest first as coupled_newton._predict)."""
    weights = ((2.0, -1.0, 0.0, 0.0, 0.0), (3.0, -3.0, 1.0, 0.0, 0.0),
               (4.0, -6.0, 4.0, -1.0, 0.0), (5.0, -10.0, 10.0, -5.0, 1.0))
    for k in range(free.size):
        j = free[k]
        if i == 1:
            out[k] = x[0, j] + dt * v[0, j]
            continue
        count = min(i, 5)
        w = weights[count - 2]
        acc = 0.0
        for m in range(count - 1, -1, -1):
            acc += w[m] * x[i - 1 - m, j]
        out[k] = acc


@numba.njit(inline="always")
def _fd_jacobian(ctx: tuple, i: int, y: FloatArray, geo: ComplexArray, tr: FloatArray,
                 scale: FloatArray, base: FloatArray, work: FloatArray, yk: FloatArray,
                 out: FloatArray) -> None:  # pragma: no cover - compiled
    """The correction of the Jacobian: forward differences of the residual (the geometry held)
    less the base Jacobian ``base``, into ``out``."""
    x, v, a, free, springs, cs, basis, added, sc, reals, p_hist, l_hist, t, drive = ctx
    nf = free.size
    for col in range(nf):
        for k in range(nf):
            yk[k] = y[k]
        yk[col] += 1e-6 * scale[col]
        _trial(i, yk, geo, x, v, a, free, springs, cs, basis, added, sc, t, reals, p_hist,
               l_hist, drive, work)
        for r in range(nf):
            out[r, col] = (work[_RES + r] - tr[_RES + r]) / (1e-6 * scale[col]) - base[r, col]


@numba.njit(cache=True)
def _converge(ctx: tuple, i: int, y: FloatArray, geo: ComplexArray, tr: FloatArray,
              scale: FloatArray, corr: FloatArray, bufs: tuple) -> tuple[int, float]:
    """Newton iteration of the joint equations at step i from ``y`` (changed) with the geometry
    ``geo``; the converged trial in ``tr``, the Jacobian's correction ``corr`` kept current.
    Returns the iterations (0: not converged) and the last update's size."""
    x, v, a, free, springs, cs, basis, added, sc, reals, p_hist, l_hist, t, drive = ctx
    base, jac, dy, rhs, yk, new, work = bufs
    nf = free.size
    _trial(i, y, geo, x, v, a, free, springs, cs, basis, added, sc, t, reals, p_hist, l_hist,
           drive, tr)
    _base_jacobian(i, tr[_X + _YAW], sc[4], cs, added, sc[3], free, springs, base)
    if i <= 2:  # BDF1 at step 1, BDF2 from step 2
        _fd_jacobian(ctx, i, y, geo, tr, scale, base, work, yk, corr)
    last = np.inf
    for it in range(1, int(cs[7]) + 1):
        for k in range(nf):
            rhs[k] = -tr[_RES + k]
            for col in range(nf):
                jac[k, col] = base[k, col] + corr[k, col]
        _solve(jac, rhs, nf, dy)
        size = 0.0
        for k in range(nf):
            size = max(size, abs(dy[k]) / scale[k])
        if size < cs[3]:
            return it, size
        if size > 0.1 * last:  # slow: measure the correction again here
            _fd_jacobian(ctx, i, y, geo, tr, scale, base, work, yk, corr)
            for k in range(nf):
                for col in range(nf):
                    jac[k, col] = base[k, col] + corr[k, col]
            _solve(jac, rhs, nf, dy)
        for k in range(nf):
            yk[k] = y[k] + dy[k]
        _trial(i, yk, geo, x, v, a, free, springs, cs, basis, added, sc, t, reals, p_hist,
               l_hist, drive, new)
        dd = 0.0
        for k in range(nf):
            dd += dy[k] * dy[k]
        for r in range(nf):  # Broyden's rank-one update
            jdy = 0.0
            for col in range(nf):
                jdy += jac[r, col] * dy[col]
            u = (new[_RES + r] - tr[_RES + r]) - jdy
            for col in range(nf):
                corr[r, col] = corr[r, col] + u * dy[col] / dd
        for k in range(nf):
            y[k] = yk[k]
        tr[:] = new
        last = size
    return 0, last


# ------------------------------------------------------------------------------------------------
# the march
# ------------------------------------------------------------------------------------------------


@numba.njit(inline="always")
def _advance(z: ComplexArray, gamma: FloatArray, n: int, sc: FloatArray, c: ComplexArray,
             h: ComplexArray, before: FloatArray, after: FloatArray,
             wk: tuple) -> int:  # pragma: no cover - compiled
    """march.advance: Heun's step of the wake from the pose of trial ``before`` to that of
    ``after`` (``z`` located at ``before`` first, intruders pushed out); returns the push-outs,
    or -1 where the sums are beyond the direct sums' range."""
    lam, off, a, dt, delta = sc[0], sc[1], sc[2], sc[4], sc[5]
    zeta, z_body, work, u0, u1, pred = wk
    hits = _locate(z, n, _get(before, _ORIGIN), _get(before, _ROT), lam, off, a, zeta, z_body,
                   True)
    if not _velocity(zeta, gamma, n, c, h, a, lam, off, delta, _get(before, _ROT),
                     _get(before, _VEL), before[_OMEGA], u0):
        return -1
    for k in range(n):
        pred[k] = z[k] + dt * u0[k]
    _locate(pred, n, _get(after, _ORIGIN), _get(after, _ROT), lam, off, a, work, z_body, False)
    if not _velocity(work, gamma, n, c, h, a, lam, off, delta, _get(after, _ROT),
                     _get(after, _VEL), after[_OMEGA], u1):
        return -1
    for k in range(n):
        z[k] = z[k] + 0.5 * dt * (u0[k] + u1[k])
    return hits


@numba.njit(inline="always")
def _shed(z: ComplexArray, gamma: FloatArray, zeta: ComplexArray, ints: IntArray,
          reals: FloatArray, suction: FloatArray, i: int, sc: FloatArray, c: ComplexArray,
          h: ComplexArray, tr: FloatArray, geo: ComplexArray, g_zeta: ComplexArray,
          g_body: ComplexArray) -> None:  # pragma: no cover - compiled
    """coupled_newton._commit's wake: the geometry's push-outs, the new vortex at the converged
    pose, the trailing edge's slip (march.trailing_edge_slip) and the LESP (leading_edge.lesp)."""
    lam, off, a, speed = sc[0], sc[1], sc[2], sc[7]
    n = ints[0]
    hits = int(geo[_G_HITS].real)
    if hits:
        ints[1] += hits
        for k in range(n):
            z[k] = geo[_G_ORIGIN] + geo[_G_ROT] * g_body[k]
    for k in range(n):
        zeta[k] = g_zeta[k]
    rot, vel, om = _get(tr, _ROT), _get(tr, _VEL), tr[_OMEGA]
    z[n] = _get(tr, _ORIGIN) + rot * geo[_G_Z_NEW]
    gamma[n] = tr[_G]
    zeta[n] = geo[_G_ZETA_NEW]
    n += 1
    ints[0] = n
    zte = complex(-a, 0.0)
    z_te = _z(zte, lam, off)
    f = _motion(c, h, a, vel, om)
    d2f = _laurent(_weighted(f, 2), zte) / (zte * zte)
    w2 = d2f + _point_sum(zte, zeta, gamma, n, a, 2) / _TWO_PI_I
    u = (w2 / _d2z(zte, lam, off)).conjugate()
    reals[0] = -(u - (vel + 1j * om * z_te)).real
    zle = -zte
    v_b = vel + 1j * om * _z(zle, lam, off)
    rel = (_circle_dw(zle, _weighted(f, 1), zeta, gamma, n, a)
           - v_b.conjugate() * _dz(zle, lam, off))
    suction[i] = (1j * zle / abs(zle) * rel).real / (4.0 * speed)


@numba.njit(cache=True)
def _coupled(z: ComplexArray, gamma: FloatArray, zeta: ComplexArray, ints: IntArray,
             reals: FloatArray, p_hist: ComplexArray, l_hist: FloatArray, shed: FloatArray,
             suction: FloatArray, sc: FloatArray, c: ComplexArray, h: ComplexArray,
             added_unit: FloatArray, x: FloatArray, v: FloatArray, a: FloatArray,
             fy: FloatArray, mom: FloatArray, res: FloatArray, iterations: IntArray,
             corr: FloatArray, j_reals: FloatArray, j_ints: IntArray, cs: FloatArray,
             free: IntArray, springs: FloatArray, basis: ComplexArray, time: FloatArray,
             drive_x: FloatArray, first: int, last: int) -> None:  # pragma: no cover - compiled
    dt, rho, merging = sc[4], sc[8], sc[10] > 0
    dmin, limit, auto, crossover = sc[11], sc[12], sc[13] > 0, int(sc[14])
    pivot_x = sc[3]
    added = rho * added_unit
    cap, nf = z.size, free.size
    wk = (np.empty(cap, np.complex128), np.empty(cap, np.complex128),
          np.empty(cap, np.complex128), np.empty(cap, np.complex128),
          np.empty(cap, np.complex128), np.empty(cap, np.complex128))
    g_zeta, g_body = np.empty(cap, np.complex128), np.empty(cap, np.complex128)
    geo = np.zeros(_GEOMETRY, np.complex128)
    tr, before, after = np.zeros(_TRIAL), np.zeros(_TRIAL), np.zeros(_TRIAL)
    bufs = (np.zeros((2, 2)), np.zeros((2, 2)), np.zeros(2), np.zeros(2), np.zeros(2),
            np.zeros(_TRIAL), np.zeros(_TRIAL))
    y0, y = np.zeros(nf), np.zeros(nf)
    scale = np.ones(nf)
    for k in range(nf):
        if free[k] == _SWAY:
            scale[k] = cs[4]
    origin = complex(cs[5], cs[6])
    for i in range(first, last + 1):
        n = ints[0]
        if auto and n >= crossover:
            ints[3] = NEEDS_TREE
            return
        ctx = (x, v, a, free, springs, cs, basis, added, sc, reals, p_hist, l_hist, time[i],
               drive_x[:, i])
        if i == 0:
            for k in range(nf):
                y[k] = x[0, free[k]]
            _kinematics(x, v, a, free, 0, y, dt, before)
            _pose(before, time[0], sc[7], origin, pivot_x)
            _geometry(z, gamma, n, _get(before, _ORIGIN), _get(before, _ROT), reals[0], sc, h,
                      g_zeta, g_body, geo)
            _trial(0, y, geo, x, v, a, free, springs, cs, basis, added, sc, time[0], reals,
                   p_hist, l_hist, drive_x[:, 0], tr)
        else:
            _predict(x, v, free, i, dt, y0)
            _kinematics(x, v, a, free, i, y0, dt, after)
            _pose(after, time[i], sc[7], origin, pivot_x)
            for j in range(2):
                before[_X + j], before[_V + j] = x[i - 1, j], v[i - 1, j]
            _pose(before, time[i - 1], sc[7], origin, pivot_x)
            hits = _advance(z, gamma, n, sc, c, h, before, after, wk)
            if hits < 0:
                ints[3] = NEEDS_TREE
                return
            ints[1] += hits
            if merging:
                _merge_step(z, gamma, ints, reals, h, sc[2], sc[0], sc[1], rho,
                            _get(after, _ORIGIN), _get(after, _ROT), _get(after, _PIVOT),
                            pivot_x, dmin, limit)
            n = ints[0]
            # the Newton iteration at the predicted pose's geometry, and again at the
            # converged pose's if that moved by more than GEOMETRY_TOLERANCE
            _geometry(z, gamma, n, _get(after, _ORIGIN), _get(after, _ROT), reals[0], sc, h,
                      g_zeta, g_body, geo)
            y[:] = y0
            its, size = _converge(ctx, i, y, geo, tr, scale, corr, bufs)
            moved = 0.0
            for k in range(nf):
                moved = max(moved, abs(tr[_X + free[k]] - y0[k]) / scale[k])
            if its and moved > GEOMETRY_TOLERANCE:
                j_ints[0] += 1
                _geometry(z, gamma, n, _get(tr, _ORIGIN), _get(tr, _ROT), reals[0], sc, h,
                          g_zeta, g_body, geo)
                for k in range(nf):
                    y[k] = tr[_X + free[k]]
                more, size = _converge(ctx, i, y, geo, tr, scale, corr, bufs)
                its = its + more if more else 0
            if not its:
                ints[3], ints[4] = NO_CONVERGENCE, i
                j_reals[0] = size
                return
            iterations[i] = its
        if not _commit(z, gamma, zeta, ints, reals, p_hist, l_hist, shed, suction, i, sc, c, h,
                       tr, geo, g_zeta, g_body, x, v, a, fy, mom, res, free):
            return
    ints[3] = OK


@numba.njit(inline="always")
def _commit(z: ComplexArray, gamma: FloatArray, zeta: ComplexArray, ints: IntArray,
            reals: FloatArray, p_hist: ComplexArray, l_hist: FloatArray, shed: FloatArray,
            suction: FloatArray, i: int, sc: FloatArray, c: ComplexArray, h: ComplexArray,
            tr: FloatArray, geo: ComplexArray, g_zeta: ComplexArray, g_body: ComplexArray,
            x: FloatArray, v: FloatArray, a: FloatArray, fy: FloatArray, mom: FloatArray,
            res: FloatArray, free: IntArray) -> bool:  # pragma: no cover - compiled
    """coupled_newton._commit: store the converged step and shed its vortex; False (and the
    status set) on a non-finite state or a yaw of 90 deg."""
    for j in range(2):
        x[i, j], v[i, j], a[i, j] = tr[_X + j], tr[_V + j], tr[_A + j]
    _shed(z, gamma, zeta, ints, reals, suction, i, sc, c, h, tr, geo, g_zeta, g_body)
    p, lp = _get(tr, _P), tr[_LP]
    p_hist[i], l_hist[i], shed[i] = p, lp, tr[_G]
    fy[i], mom[i] = tr[_FY], tr[_MOM]
    for k in range(free.size):
        res[i, k] = abs(tr[_RES + k])
    finite = _finite(z, ints[0], p, lp, reals[0])
    for j in range(2):
        finite = finite and np.isfinite(tr[_X + j])
    if not finite:
        ints[3], ints[4] = DIVERGED, i
        return False
    if abs(tr[_X + _YAW]) >= 0.5 * np.pi:
        ints[3], ints[4] = YAW_LIMIT, i
        return False
    return True
