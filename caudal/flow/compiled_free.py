"""The free-swimming body's march compiled: every step of :func:`caudal.flow.free_body.
simulate_free_swimming`, its Newton iteration included, in one numba loop over plain arrays.

Same algorithm and order of operations as the Python march of :mod:`caudal.flow.free_body` (its
slow, readable twin): the prediction of the body's coordinates, the wake's Heun step between the
previous pose and the predicted one, the far-wake amalgamation and its impulse offsets, the
step's geometry (the wake's share of the Kutta condition and of the impulse), the Newton-Broyden
iteration of the momentum balance with its finite-difference Jacobian, the second iteration on
the converged pose's geometry, the shedding and the trailing edge's slip. The wake's pieces are
those of the compiled prescribed march (:mod:`caudal.flow.compiled`, inlined here).
``tests/test_compiled_free.py`` compares the two marches step by step.

The compiled march covers what :func:`caudal.flow.compiled.compilable` covers; a wake that
reaches the tree code's crossover under ``wake_method = "auto"`` (or sums beyond the direct
sums' range) hands the whole run back to the Python march. The march returns to Python only at
its end or at an error, which is raised as the Python march raises it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from caudal.errors import DivergenceError
from caudal.flow import compiled
from caudal.flow.compiled import (
    _d2z,
    _laurent,
    _locate,
    _merge_step,
    _motion,
    _one_impulse,
    _point_sum,
    _velocity,
    _weighted,
    _z,
    _zeta,
)
from caudal.flow.march import WakeState, check_finite

__all__ = ["FreeMarch", "start", "march_range", "march_free", "body_scalars", "OK", "DIVERGED",
           "NEEDS_TREE", "NOT_CONVERGED", "TURNED"]

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

OK, DIVERGED, NEEDS_TREE, NOT_CONVERGED, TURNED = 0, 1, 2, 3, 4
"""Status of the march: done, a non-finite state, the tree code needed, a step that did not
converge, the body turned beyond 90 deg (the step in ``ints[4]``)."""

_TWO_PI_I = 2j * np.pi
_POINTS = 32  # the cross-flow drag's elements (free_body.cross_flow_drag's default)
_WEIGHTS = np.array([[0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0],
                     [-1.0, 2.0, 0.0, 0.0, 0.0], [1.0, -3.0, 3.0, 0.0, 0.0],
                     [-1.0, 4.0, -6.0, 4.0, 0.0], [1.0, -5.0, 10.0, -10.0, 5.0]])
"""free_body._EXTRAPOLATION's weights, oldest step first, by the number of steps used."""


def body_scalars(mr: Any) -> FloatArray:
    """The body's constants in the order the compiled march reads them."""
    b = mr.body
    return np.array([
        b.mass, b.yaw_inertia, b.added_sway, b.added_yaw, b.added_surge, b.joint_offset, b.span,
        b.fin.mass, b.fin.inertia, b.fin.x_cg, b.drag_area, b.lateral_drag_area, b.length,
        b.heading_period, b.tolerance, float(b.max_iterations), mr.foil.chord,
        1.0 if b.drag_speed is not None and b.drag_force is not None else 0.0])


@dataclass
class FreeMarch:
    """The compiled march's own state between ranges of steps (the histories are the Python
    march's arrays, :class:`caudal.flow.free_body._March`, read and written in place).

    ``z``, ``gamma``: the wake (the first ``ints[0]``); ``ints``: count, vortices pushed out of
    the fin, vortices merged, status, its step, whether the Jacobian ``jac`` was measured;
    ``reals``: the trailing edge's slip [m/s], the impulse offsets of merging (linear re, im
    [N s/m], angular [N s]), a failed step's last update; ``iterations``: Newton's, per step.
    """

    z: ComplexArray
    gamma: FloatArray
    ints: IntArray
    reals: FloatArray
    iterations: IntArray
    jac: FloatArray
    constants: tuple[FloatArray, FloatArray, ComplexArray, ComplexArray, FloatArray,
                     ComplexArray, FloatArray, FloatArray, FloatArray]


def start(mr: Any) -> FreeMarch:
    """The compiled march of ``mr`` (:func:`caudal.flow.free_body._start`) before step 0."""
    compiled._load_shared_kernels()
    foil_sc, c, h, _ = compiled.body_arrays(mr.foil, mr.settings)
    body = mr.body
    cap = mr.settings.n_steps + 1
    constants = (np.ascontiguousarray(mr.rel), foil_sc, c, h,
                 np.ascontiguousarray(mr.added, dtype=np.float64), np.array(mr.basis, complex),
                 body_scalars(mr),
                 np.asarray(body.drag_speed if body.drag_speed is not None else [0.0], float),
                 np.asarray(body.drag_force if body.drag_force is not None else [0.0], float))
    return FreeMarch(np.zeros(cap, complex), np.zeros(cap), np.zeros(6, np.int64),
                     np.array([mr.slip, 0.0, 0.0, 0.0, 0.0]), np.zeros(cap, np.int64),
                     np.zeros((3, 3)), constants)


def march_range(fm: FreeMarch, mr: Any, first: int, last: int) -> bool:
    """March steps ``first .. last`` (inclusive) of ``mr``; False when the wake needs the tree
    code (the run is then spoiled: the caller starts the Python march afresh).

    Raises
    ------
    caudal.errors.DivergenceError
        As the Python march: a non-finite state, the body turning beyond 90 deg, or a step that
        does not converge.
    """
    rel, sc, c, h, added, basis, bd, speeds, forces = fm.constants
    _march(mr.y, mr.v, mr.momentum, mr.external, mr.p_hist, mr.l_hist, mr.shed, fm.iterations,
           rel, fm.z, fm.gamma, fm.ints, fm.reals, sc, c, h, added, basis, bd, speeds, forces,
           fm.jac, first, last)
    status, step = int(fm.ints[3]), int(fm.ints[4])
    if status == NEEDS_TREE:
        return False
    t = float(mr.time[step])
    if status == DIVERGED:
        check_finite(step, t, np.nan)
    if status == NOT_CONVERGED:
        raise DivergenceError(
            f"the free-swimming step {step} (t = {t:.6g} s) did not converge in "
            f"{mr.body.max_iterations} iterations (last update {fm.reals[4]:.3g})")
    if status == TURNED:
        raise DivergenceError(
            f"the free body's heading reached {math.degrees(mr.y[step, 2]):.1f} deg at step "
            f"{step}: it turned away (weak or no heading control)")
    count = int(fm.ints[0])
    mr.wake = WakeState(fm.z[:count].copy(), fm.gamma[:count].copy(), int(fm.ints[1]),
                        int(fm.ints[2]), np.zeros(count, bool))
    mr.slip = float(fm.reals[0])
    mr.p_offset, mr.l_offset = complex(fm.reals[1], fm.reals[2]), float(fm.reals[3])
    return True


def march_free(mr: Any) -> NDArray[np.int64] | None:
    """March ``mr`` (the Python march's state at its start, :func:`caudal.flow.free_body._start`)
    over all its steps in compiled code, filling its histories and its wake; return the Newton
    iterations per step, or None when the wake needs the tree code (:func:`march_range`)."""
    fm = start(mr)
    return fm.iterations if march_range(fm, mr, 0, mr.settings.n_steps) else None


# ------------------------------------------------------------------------------------------------
# the body (free_body._pose, _body_momentum, _fin_momentum, _external)
# ------------------------------------------------------------------------------------------------


@numba.njit(inline="always")
def _pose(rel: FloatArray, i: int, y: FloatArray, v: FloatArray, d: float,
          pivot_x: float) -> tuple[complex, complex, complex, float, complex,
                                   complex]:  # pragma: no cover - compiled
    """free_body._pose: origin, rotation, body-axes velocity, yaw rate, pivot, pivot velocity."""
    h, hd, th, thd = rel[i, 0], rel[i, 1], rel[i, 2], rel[i, 3]
    psi, omega = y[2], v[2]
    e_psi = complex(math.cos(psi), math.sin(psi))
    lever = e_psi * complex(-d, h)
    pivot = complex(y[0], y[1]) + lever
    pivot_vel = complex(v[0], v[1]) + 1j * omega * lever + e_psi * 1j * hd
    angle, rate = psi + th, omega + thd
    rot = complex(math.cos(angle), math.sin(angle))
    arm = rot * pivot_x
    return pivot - arm, rot, (pivot_vel - 1j * rate * arm) / rot, rate, pivot, pivot_vel


@numba.njit(inline="always")
def _pairwise(x: FloatArray) -> float:  # pragma: no cover - compiled
    """numpy's pairwise sum of at most 128 numbers (eight accumulators), as np.sum adds."""
    m = x.size
    if m < 8:
        acc = 0.0
        for k in range(m):
            acc += x[k]
        return acc
    r = x[:8].copy()
    k = 8
    while k + 8 <= m:
        for j in range(8):
            r[j] += x[k + j]
        k += 8
    acc = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]))
    while k < m:
        acc += x[k]
        k += 1
    return acc


@numba.njit(inline="always")
def _forward_drag(u: float, rho: float, bd: FloatArray, speeds: FloatArray,
                  forces: FloatArray) -> float:  # pragma: no cover - compiled
    """FreeBody.forward_drag."""
    if bd[17] > 0:
        return math.copysign(np.interp(abs(u), speeds, forces), u)
    return 0.5 * rho * u * abs(u) * bd[10]


@numba.njit(inline="always")
def _cross_flow(v: float, omega: float, rho: float,
                bd: FloatArray) -> tuple[float, float]:  # pragma: no cover - compiled
    """free_body.cross_flow_drag: lateral force [N], yaw moment [N m]."""
    area, length = bd[11], bd[12]
    if area == 0.0:
        return 0.0, 0.0
    load = np.empty(_POINTS)
    moment = np.empty(_POINTS)
    factor = -0.5 * rho * area / length
    for k in range(_POINTS):
        xi = length * ((k + 0.5) / _POINTS - 0.5)
        w = v + omega * xi
        load[k] = factor * abs(w) * w * (length / _POINTS)
        moment[k] = load[k] * xi
    return _pairwise(load), _pairwise(moment)


@numba.njit
def _balance(y: FloatArray, v: FloatArray, pose: tuple[complex, complex, complex, float,
                                                       complex, complex],
             p: complex, l0: float, rho: float, bd: FloatArray, speeds: FloatArray,
             forces: FloatArray) -> tuple[FloatArray, FloatArray]:  # pragma: no cover
    """The whole system's momentum (body, added mass, fin, water ``p, l0`` per metre) and the
    external loads (free_body._body_momentum + _fin_momentum + s P, and _external)."""
    mass, inertia, m_y, j_a, m_x, span = bd[0], bd[1], bd[2], bd[3], bd[4], bd[6]
    psi, omega = y[2], v[2]
    e_psi = complex(math.cos(psi), math.sin(psi))
    vel = complex(v[0], v[1])
    zc = complex(y[0], y[1])
    local = vel / e_psi
    pb = mass * vel + e_psi * complex(m_x * local.real, m_y * local.imag)
    lb = (inertia + j_a) * omega + (zc.conjugate() * pb).imag
    _, rot, _, rate, pivot, pivot_vel = pose
    m = bd[7] * span
    offset = rot * bd[9]
    zg = pivot + offset
    vg = pivot_vel + 1j * rate * offset
    i_cg = (bd[8] - bd[7] * bd[9] ** 2) * span
    lf = i_cg * rate + m * (zg.conjugate() * vg).imag
    mom = np.empty(3)
    mom[0] = pb.real + m * vg.real + span * p.real
    mom[1] = pb.imag + m * vg.imag + span * p.imag
    mom[2] = lb + lf + span * l0
    side, moment = _cross_flow(local.imag, omega, rho, bd)
    force = e_psi * complex(-_forward_drag(local.real, rho, bd, speeds, forces), side)
    if bd[13] > 0:
        wc = 2.0 * math.pi / bd[13]
        moment -= (inertia + j_a) * (wc * wc * psi + 2.0 * wc * omega)
    ext = np.empty(3)
    ext[0], ext[1] = force.real, force.imag
    ext[2] = moment + (zc.conjugate() * force).imag
    return mom, ext


# ------------------------------------------------------------------------------------------------
# one step (free_body._trial, _converge, _step, _commit; march.step_geometry)
# ------------------------------------------------------------------------------------------------


@numba.njit(inline="always")
def _rates(y_hist: FloatArray, i: int, y: FloatArray, dt: float) -> FloatArray:  # pragma: no cover
    """free_body._rates: BDF2 (first order at step 1)."""
    out = np.empty(3)
    for k in range(3):
        if i >= 2:
            out[k] = (3.0 * y[k] - 4.0 * y_hist[i - 1, k] + y_hist[i - 2, k]) / (2.0 * dt)
        else:
            out[k] = (y[k] - y_hist[i - 1, k]) / dt
    return out


@numba.njit
def _geometry(z: ComplexArray, gamma: FloatArray, n: int, origin: complex, rot: complex,
              slip: float, sc: FloatArray, h: ComplexArray, zeta: ComplexArray,
              z_body: ComplexArray) -> tuple[int, complex, complex, float, float, complex,
                                             float, complex, float]:  # pragma: no cover
    """march.step_geometry at the pose (origin, rot): the wake located into ``zeta, z_body``
    (not written back); hits, zeta_new, z_new, the Kutta condition's wake and unit parts, the
    impulse's wake and unit parts."""
    lam, off, a, dt, rf, speed, rho = sc[0], sc[1], sc[2], sc[4], sc[6], sc[7], sc[8]
    hits = _locate(z, n, origin, rot, lam, off, a, zeta, z_body, False)
    zte = complex(-a, 0.0)
    z_new = _z(zte, lam, off) - rf * max(slip, 0.05 * speed) * dt
    zeta_new = _zeta(z_new, lam, off)
    image_new = a**2 / zeta_new.conjugate()
    b_term = (1.0 / (zte - zeta_new) - 1.0 / (zte - image_new)) / _TWO_PI_I
    kutta_wake, p_wake, l_wake = 0.0, 0j, 0.0
    if n:
        kutta_wake = (1j * zte * (_point_sum(zte, zeta, gamma, n, a, 1) / _TWO_PI_I)).real
        for k in range(n):
            dp, dl = _one_impulse(zeta[k], gamma[k], z_body[k], h, a, rho)
            p_wake += dp
            l_wake += dl
    p_unit, l_unit = _one_impulse(zeta_new, 1.0, z_new, h, a, rho)
    return (hits, zeta_new, z_new, kutta_wake, (1j * zte * b_term).real, p_wake, l_wake,
            p_unit, l_unit)


@numba.njit
def _trial(i: int, y: FloatArray, geo: tuple[int, complex, complex, float, float, complex,
                                             float, complex, float],
           y_hist: FloatArray, v0: FloatArray, mom_hist: FloatArray, rel: FloatArray,
           reals: FloatArray, sc: FloatArray, added: FloatArray, basis: ComplexArray,
           bd: FloatArray, speeds: FloatArray,
           forces: FloatArray) -> tuple[FloatArray, float, complex, float, FloatArray,
                                        FloatArray, FloatArray]:  # pragma: no cover
    """free_body._trial: rates, shed strength, impulses, momentum, loads, residual."""
    a, pivot_x, dt, rho = sc[2], sc[3], sc[4], sc[8]
    v = _rates(y_hist, i, y, dt) if i else v0.copy()
    pose = _pose(rel, i, y, v, bd[5], pivot_x)
    _, rot, vel, om, pivot, _ = pose
    motion = vel.conjugate() * basis[0] + vel * basis[1] + om * basis[2]
    zte = complex(-a, 0.0)
    g_new = -((1j * zte * motion).real + geo[3]) / geo[4]
    q0, q1, q2 = vel.real, vel.imag, om
    pm0 = added[0, 0] * q0 + added[0, 1] * q1 + added[0, 2] * q2
    pm1 = added[1, 0] * q0 + added[1, 1] * q1 + added[1, 2] * q2
    pm2 = added[2, 0] * q0 + added[2, 1] * q1 + added[2, 2] * q2
    p = rot * (complex(pm0, pm1) + geo[5] + g_new * geo[7])
    arm = -rot * pivot_x
    lp = pm2 + geo[6] + g_new * geo[8] + (arm.conjugate() * p).imag
    l0 = lp + (pivot.conjugate() * p).imag + reals[3]
    p += complex(reals[1], reals[2])
    mom, ext = _balance(y, v, pose, p, l0, rho, bd, speeds, forces)
    res = np.zeros(3)
    if i:
        for k in range(3):
            if i >= 2:
                rate = (3.0 * mom[k] - 4.0 * mom_hist[i - 1, k] + mom_hist[i - 2, k]) / (2.0 * dt)
            else:
                rate = (mom[k] - mom_hist[i - 1, k]) / dt
            res[k] = rate - ext[k]
    return v, g_new, p, l0, mom, ext, res


@numba.njit
def _fd_jacobian(i: int, y: FloatArray, res: FloatArray, geo: tuple[int, complex, complex,
                                                                     float, float, complex,
                                                                     float, complex, float],
                 y_hist: FloatArray, v0: FloatArray, mom_hist: FloatArray, rel: FloatArray,
                 reals: FloatArray, sc: FloatArray, added: FloatArray, basis: ComplexArray,
                 bd: FloatArray, speeds: FloatArray, forces: FloatArray,
                 jac: FloatArray) -> None:  # pragma: no cover - compiled
    """free_body._fd_jacobian into ``jac``."""
    for k in range(3):
        scale = bd[16] if k < 2 else 1.0
        yk = y.copy()
        yk[k] += 1e-6 * scale
        rk = _trial(i, yk, geo, y_hist, v0, mom_hist, rel, reals, sc, added, basis, bd,
                    speeds, forces)[6]
        for r in range(3):
            jac[r, k] = (rk[r] - res[r]) / (1e-6 * scale)


@numba.njit(inline="always")
def _size(dy: NDArray[np.floating[Any]], chord: float) -> float:  # pragma: no cover - compiled
    """The largest update in chords or radians (nan if any is: np.max's rule)."""
    out = abs(dy[0]) / chord
    for x in (abs(dy[1]) / chord, abs(dy[2]) / 1.0):
        if not x <= out:
            out = x if not math.isnan(out) else out
    return out


@numba.njit
def _converge(i: int, y: FloatArray, geo: tuple[int, complex, complex, float, float, complex,
                                                float, complex, float],
              y_hist: FloatArray, v0: FloatArray, mom_hist: FloatArray, rel: FloatArray,
              ints: IntArray, reals: FloatArray, sc: FloatArray, added: FloatArray,
              basis: ComplexArray, bd: FloatArray, speeds: FloatArray, forces: FloatArray,
              jac: FloatArray) -> tuple[int, FloatArray, FloatArray, float, complex, float,
                                        FloatArray, FloatArray]:  # pragma: no cover
    """free_body._converge: the iterations (0: not converged, the last update in
    ``reals[4]``) and the converged trial (y, v, g_new, p, l0, momentum, loads)."""
    tr = _trial(i, y, geo, y_hist, v0, mom_hist, rel, reals, sc, added, basis, bd, speeds,
                forces)
    ty = y.copy()
    if ints[5] == 0 or i <= 2:
        _fd_jacobian(i, ty, tr[6], geo, y_hist, v0, mom_hist, rel, reals, sc, added, basis,
                     bd, speeds, forces, jac)
        ints[5] = 1
    last = np.inf
    for it in range(1, int(bd[15]) + 1):
        dy = np.linalg.solve(jac, -tr[6])
        size = _size(dy, bd[16])
        if size < bd[14]:
            return it, ty, tr[0], tr[1], tr[2], tr[3], tr[4], tr[5]
        if size > 0.1 * last:  # slow: measure the Jacobian again
            _fd_jacobian(i, ty, tr[6], geo, y_hist, v0, mom_hist, rel, reals, sc, added,
                         basis, bd, speeds, forces, jac)
            dy = np.linalg.solve(jac, -tr[6])
        ny: FloatArray = ty + dy
        new = _trial(i, ny, geo, y_hist, v0, mom_hist, rel, reals, sc, added, basis, bd,
                     speeds, forces)
        dr = new[6] - tr[6]
        jdy = jac @ dy
        dd = np.dot(dy, dy)
        for r in range(3):
            for k in range(3):
                jac[r, k] = jac[r, k] + (dr[r] - jdy[r]) * dy[k] / dd
        tr, ty, last = new, ny, size
    reals[4] = last
    return 0, ty, tr[0], tr[1], tr[2], tr[3], tr[4], tr[5]


@numba.njit(inline="always")
def _predict(y_hist: FloatArray, v0: FloatArray, i: int,
             dt: float) -> FloatArray:  # pragma: no cover - compiled
    """free_body._predict: extrapolation from up to five steps."""
    out = np.empty(3)
    if i == 1:
        for k in range(3):
            out[k] = y_hist[0, k] + dt * v0[k]
        return out
    m = min(i, 5)
    w = _WEIGHTS[m]
    for k in range(3):
        acc = 0.0
        for j in range(m):
            acc += w[j] * y_hist[i - m + j, k]
        out[k] = acc
    return out


# ------------------------------------------------------------------------------------------------
# the march
# ------------------------------------------------------------------------------------------------


@numba.njit(cache=True)
def _march(y: FloatArray, v: FloatArray, mom: FloatArray, ext: FloatArray, p_hist: ComplexArray,
           l_hist: FloatArray, shed: FloatArray, iterations: IntArray, rel: FloatArray,
           z: ComplexArray, gamma: FloatArray, ints: IntArray, reals: FloatArray,
           sc: FloatArray, c: ComplexArray, h: ComplexArray, added: FloatArray,
           basis: ComplexArray, bd: FloatArray, speeds: FloatArray, forces: FloatArray,
           jac: FloatArray, first: int, last: int) -> None:  # pragma: no cover - compiled
    lam, off, a, pivot_x, dt, delta = sc[0], sc[1], sc[2], sc[3], sc[4], sc[5]
    rho, merging, dmin, limit = sc[8], sc[10] > 0, sc[11], sc[12]
    auto, crossover = sc[13] > 0, int(sc[14])
    d, chord = bd[5], bd[16]
    cap = z.size
    zeta = np.empty(cap, np.complex128)  # the step geometry's wake
    z_body = np.empty(cap, np.complex128)
    work = np.empty(cap, np.complex128)
    work_b = np.empty(cap, np.complex128)
    u0 = np.empty(cap, np.complex128)
    u1 = np.empty(cap, np.complex128)
    pred = np.empty(cap, np.complex128)
    zte = complex(-a, 0.0)
    z_te = _z(zte, lam, off)
    d2z_te = _d2z(zte, lam, off)
    v0 = v[0].copy()
    for i in range(first, last + 1):
        n = ints[0]
        if i == 0:
            y0 = y[0].copy()
            pose = _pose(rel, 0, y0, v0, d, pivot_x)
        else:
            if auto and n >= crossover:
                ints[3] = NEEDS_TREE
                return
            y0 = _predict(y, v0, i, dt)
            pose = _pose(rel, i, y0, _rates(y, i, y0, dt), d, pivot_x)
            prev = _pose(rel, i - 1, y[i - 1], v[i - 1], d, pivot_x)
            # march.advance: Heun's step of the wake from the previous pose to the predicted one
            ints[1] += _locate(z, n, prev[0], prev[1], lam, off, a, work, work_b, True)
            if not _velocity(work, gamma, n, c, h, a, lam, off, delta, prev[1], prev[2],
                             prev[3], u0):
                ints[3] = NEEDS_TREE
                return
            for k in range(n):
                pred[k] = z[k] + dt * u0[k]
            _locate(pred, n, pose[0], pose[1], lam, off, a, work, work_b, False)
            if not _velocity(work, gamma, n, c, h, a, lam, off, delta, pose[1], pose[2],
                             pose[3], u1):
                ints[3] = NEEDS_TREE
                return
            for k in range(n):
                z[k] = z[k] + 0.5 * dt * (u0[k] + u1[k])
            if merging:
                _merge_step(z, gamma, ints, reals, h, a, lam, off, rho, pose[0], pose[1],
                            pose[4], pivot_x, dmin, limit)
            n = ints[0]
        geo = _geometry(z, gamma, n, pose[0], pose[1], reals[0], sc, h, zeta, z_body)
        g_origin, g_rot = pose[0], pose[1]
        if i == 0:
            t0 = _trial(0, y0, geo, y, v0, mom, rel, reals, sc, added, basis, bd, speeds,
                        forces)
            done, ty, tv, g_new, p, l0, tm, te = 1, y0, t0[0], t0[1], t0[2], t0[3], t0[4], t0[5]
        else:
            done, ty, tv, g_new, p, l0, tm, te = _converge(
                i, y0, geo, y, v0, mom, rel, ints, reals, sc, added, basis, bd, speeds, forces,
                jac)
            if done and _size(ty - y0, chord) > 1e-7:
                tp = _pose(rel, i, ty, tv, d, pivot_x)
                geo = _geometry(z, gamma, n, tp[0], tp[1], reals[0], sc, h, zeta, z_body)
                g_origin, g_rot = tp[0], tp[1]
                more, ty, tv, g_new, p, l0, tm, te = _converge(
                    i, ty, geo, y, v0, mom, rel, ints, reals, sc, added, basis, bd, speeds,
                    forces, jac)
                done = done + more if more else 0
            if not done:
                ints[3] = NOT_CONVERGED
                ints[4] = i
                return
        iterations[i] = done if i else 0
        # free_body._commit: store the step and shed its vortex
        y[i, :] = ty
        v[i, :] = tv
        mom[i, :] = tm
        ext[i, :] = te
        p_hist[i], l_hist[i], shed[i] = p, l0, g_new
        if geo[0]:
            ints[1] += geo[0]
            for k in range(n):
                z[k] = g_origin + g_rot * z_body[k]
        tp = _pose(rel, i, ty, tv, d, pivot_x)
        z[n] = tp[0] + tp[1] * geo[2]
        gamma[n] = g_new
        zeta[n] = geo[1]
        n += 1
        ints[0] = n
        f = _motion(c, h, a, tp[2], tp[3])
        d2f = _laurent(_weighted(f, 2), zte) / (zte * zte)
        w2 = d2f + _point_sum(zte, zeta, gamma, n, a, 2) / _TWO_PI_I
        u = (w2 / d2z_te).conjugate()
        reals[0] = -(u - (tp[2] + 1j * tp[3] * z_te)).real
        if not _finite_state(z, n, p, l0, ty):
            ints[3] = DIVERGED
            ints[4] = i
            return
        if abs(ty[2]) >= 0.5 * math.pi:
            ints[3] = TURNED
            ints[4] = i
            return
    ints[3] = OK


@numba.njit(inline="always")
def _finite_state(z: ComplexArray, n: int, p: complex, l0: float,
                  y: FloatArray) -> bool:  # pragma: no cover - compiled
    """march.check_finite's test of the wake, the impulses and the body's coordinates."""
    for k in range(n):
        if not (np.isfinite(z[k].real) and np.isfinite(z[k].imag)):
            return False
    for k in range(3):
        if not np.isfinite(y[k]):
            return False
    return bool(np.isfinite(p.real) and np.isfinite(p.imag) and np.isfinite(l0))
