"""The Newton iteration of a coupled step compiled: one trial of the free coordinates, the
position-dependent part of the step, the Jacobian and the iteration (the compiled twins of
:mod:`caudal.flow.coupled_newton`'s ``_trial``, ``_converge`` and their pieces), for
:mod:`caudal.flow.compiled_coupled`'s march.

A trial (coordinates, rates and accelerations, the pose, the Kutta strength, the impulse, the
loads and the residual) is a float array, a step's geometry a complex array, both laid out by the
indices below, so that the iteration runs on a few preallocated buffers.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

from caudal.flow.compiled import _laurent, _locate, _point_sum, _z, _zeta

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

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
