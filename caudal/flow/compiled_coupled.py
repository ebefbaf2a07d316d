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

The Newton iteration's pieces are in :mod:`caudal.flow.compiled_newton`. The wake is a
:class:`caudal.flow.compiled.MarchState`; the joints' state is a
:class:`JointState`. One call advances both over a range of steps (:func:`coupled_range`); the
Python level runs between ranges only (observer, snapshots, progress, errors). What the
prescribed compiled march does not cover (:func:`caudal.flow.compiled.compilable`) stays on the
Python march.
"""

from __future__ import annotations

from dataclasses import dataclass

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
)
from caudal.flow.compiled_newton import (
    _A,
    _FY,
    _G,
    _G_HITS,
    _G_ORIGIN,
    _G_ROT,
    _G_Z_NEW,
    _G_ZETA_NEW,
    _GEOMETRY,
    _LP,
    _MOM,
    _OMEGA,
    _ORIGIN,
    _P,
    _PIVOT,
    _RES,
    _ROT,
    _SWAY,
    _TRIAL,
    _TWO_PI_I,
    _V,
    _VEL,
    _X,
    _YAW,
    _converge,
    _geometry,
    _get,
    _kinematics,
    _pose,
    _predict,
    _trial,
)
from caudal.flow.coupled_newton import GEOMETRY_TOLERANCE
from caudal.flow.joints import CoupledSettings
from caudal.flow.march import FlowSettings, Foil

__all__ = ["JointState", "new_joints", "coupled_scalars", "coupled_range", "OK", "DIVERGED",
           "NEEDS_TREE", "YAW_LIMIT", "NO_CONVERGENCE"]

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

OK, DIVERGED, NEEDS_TREE = compiled.OK, compiled.DIVERGED, compiled.NEEDS_TREE
YAW_LIMIT, NO_CONVERGENCE = 3, 4
"""Status of :func:`coupled_range` beyond :mod:`caudal.flow.compiled`'s: the yaw reached 90 deg
at step ``MarchState.ints[4]``, or its Newton iteration did not converge there
(``JointState.reals[0]``: the size of its last update)."""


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
    pivot [kg m^2/m], x_G [m], tolerance, chord [m], inertial origin re, im [m], most
    iterations), the free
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
