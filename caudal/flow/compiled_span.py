"""The lifting line's strips stepped together in compiled code: every step of
:func:`caudal.flow.lifting_line.simulate_span` in one numba loop.

Same algorithm as the Python march of :mod:`caudal.flow.lifting_line` (its readable twin, which
``tests/test_compiled.py`` compares step by step): each strip's wake advanced with its onset
flow (Heun, the blob sums of :mod:`caudal.flow.kernels`), merged; each strip's bound circulation
affine in its onset velocity (the step's geometry, :func:`caudal.flow.march.step_geometry`); the
newest ring solved implicitly with the strips (an N x N system); the new vortices shed, the
impulses, slips and suction parameters recorded. The strips' state is a struct of arrays with a
row per strip; the pieces of one strip's step are those of :mod:`caudal.flow.compiled`.

What stays on the Python march (:func:`compilable`): as :func:`caudal.flow.compiled.compilable`
for every strip (Joukowski sections, no leading-edge shedding, direct sums, one thread).
"""

from __future__ import annotations

from collections.abc import Sequence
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
    _zeta,
)
from caudal.flow.march import FlowSettings, Foil, kutta_basis

__all__ = ["SpanState", "compilable", "new_span_state", "strip_arrays", "march_span"]

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_TWO_PI_I = 2j * np.pi


def compilable(foils: Sequence[Foil], settings: Sequence[FlowSettings]) -> bool:
    """Whether :func:`march_span` runs these strips."""
    return all(compiled.compilable(f, s) for f, s in zip(foils, settings, strict=True))


@dataclass
class SpanState:
    """The strips' march state (rows: strips, mid-span first; mutated in place).

    As :class:`caudal.flow.compiled.MarchState` per row (``z``, ``gamma``, ``zeta``, ``ints``,
    ``reals``, ``impulse``, ``angular_impulse``, ``shed``, ``suction``), with the fin's
    ``circulation`` and ``onset`` [m^2/s, m/s], shape (steps + 1, N), and ``status`` (0, 1, 2 as
    :data:`caudal.flow.compiled.OK` ...; the non-finite step in ``status[1]``).
    """

    z: ComplexArray
    gamma: FloatArray
    zeta: ComplexArray
    ints: IntArray
    reals: FloatArray
    impulse: ComplexArray
    angular_impulse: FloatArray
    shed: FloatArray
    suction: FloatArray
    circulation: FloatArray
    onset: FloatArray
    status: IntArray


def new_span_state(n_strips: int, n_steps: int, speed: float) -> SpanState:
    """The strips before step 0."""
    cap, k = n_steps + 1, n_strips
    reals = np.zeros((k, 4))
    reals[:, 0] = speed
    return SpanState(np.zeros((k, cap), complex), np.zeros((k, cap)), np.zeros((k, cap), complex),
                     np.zeros((k, 5), np.int64), reals, np.zeros((k, cap), complex),
                     np.zeros((k, cap)), np.zeros((k, cap)), np.zeros((k, cap)),
                     np.zeros((cap, k)), np.zeros((cap, k)), np.zeros(2, np.int64))


def strip_arrays(foils: Sequence[Foil], settings: Sequence[FlowSettings]
                 ) -> tuple[FloatArray, ComplexArray, ComplexArray, FloatArray, ComplexArray]:
    """Each strip's scalars (:func:`caudal.flow.compiled.body_arrays`), Laurent coefficients
    c_n and h_n (zero-padded to the longest: a zero term changes no sum), added-impulse matrix
    per unit density and Kutta basis (:func:`caudal.flow.march.kutta_basis`), a row each."""
    rows = [compiled.body_arrays(f, s) for f, s in zip(foils, settings, strict=True)]
    width = max(r[1].size for r in rows)
    c = np.zeros((len(rows), width), complex)
    h = np.zeros((len(rows), width), complex)
    for j, r in enumerate(rows):
        c[j, :r[1].size], h[j, :r[2].size] = r[1], r[2]
    basis = np.array([kutta_basis(f) for f in foils], dtype=np.complex128)
    return (np.array([r[0] for r in rows]), c, h, np.array([r[3] for r in rows]), basis)


def march_span(state: SpanState, strips: tuple[FloatArray, ComplexArray, ComplexArray,
                                               FloatArray, ComplexArray],
               poses: tuple[ComplexArray, ComplexArray, ComplexArray, FloatArray, ComplexArray],
               q: FloatArray, first: int, last: int) -> int:
    """Advance the strips over steps ``first .. last``; return the status. ``poses``: the
    per-strip, per-step arrays (shape (N, steps + 1)) of origin, rotation, body-axes velocity,
    yaw rate and pivot; ``q``: the outer wake's kernels (rows, N, N)."""
    compiled._load_shared_kernels()
    _march_span(state.z, state.gamma, state.zeta, state.ints, state.reals, state.impulse,
                state.angular_impulse, state.shed, state.suction, state.circulation,
                state.onset, state.status, *strips, *poses, q, first, last)
    return int(state.status[0])


@numba.njit(inline="always")
def _extrapolate(history: FloatArray, i: int) -> FloatArray:  # pragma: no cover - compiled
    """lifting_line._extrapolate: values at step i from steps i-3 .. i-1."""
    if i >= 3:
        return 3.0 * history[i - 1] - 3.0 * history[i - 2] + history[i - 3]
    if i == 2:
        return 2.0 * history[1] - history[0]
    return history[max(i - 1, 0)].copy()


@numba.njit(cache=True)
def _march_span(z: ComplexArray, gamma: FloatArray, zeta: ComplexArray, ints: IntArray,
                reals: FloatArray, p_hist: ComplexArray, l_hist: FloatArray, shed: FloatArray,
                suction: FloatArray, circ: FloatArray, onset: FloatArray, status: IntArray,
                sc: FloatArray, c: ComplexArray, h: ComplexArray, added: FloatArray,
                basis: ComplexArray, origin: ComplexArray, rotation: ComplexArray,
                velocity: ComplexArray, yaw_rate: FloatArray, pivot: ComplexArray,
                q: FloatArray, first: int, last: int) -> None:  # pragma: no cover - compiled
    k_strips, cap = z.shape
    z_body = np.empty((k_strips, cap), np.complex128)
    scratch = np.empty((5, k_strips, cap), np.complex128)  # the Heun step's, per strip
    new = np.empty((k_strips, 4), np.complex128)  # zeta_new, z_new, p_wake, p_unit
    geo = np.empty((k_strips, 5))  # kutta_wake, kutta_unit, l_wake, l_unit, hits
    cd = np.empty((2, k_strips))
    for i in range(first, last + 1):
        if i > 0:
            guess = _extrapolate(onset, i)
            for j in range(k_strips):
                if not _advance_strip(z[j], gamma[j], zeta[j], z_body[j], ints[j], sc[j], c[j],
                                      h[j], origin[j], rotation[j], velocity[j], yaw_rate[j],
                                      1j * onset[i - 1, j], 1j * guess[j], i, scratch[:, j]):
                    status[0] = 2
                    return
                if sc[j, 10] > 0:
                    s = sc[j]
                    _merge_step(z[j], gamma[j], ints[j], reals[j], h[j], s[2], s[0], s[1], s[8],
                                origin[j, i], rotation[j, i], pivot[j, i], s[3], s[11], s[12])
        guess = _extrapolate(onset, i)
        for j in range(k_strips):
            _geometry(z[j], gamma[j], zeta[j], z_body[j], ints[j, 0], reals[j, 0], sc[j], h[j],
                      origin[j, i], rotation[j, i], velocity[j, i] - 1j * guess[j] / rotation[j, i],
                      yaw_rate[j, i], new[j], geo[j])
            cd[0, j], cd[1, j] = _bound_affine(gamma[j], ints[j, 0], basis[j], geo[j], sc[j],
                                               rotation[j, i], velocity[j, i], yaw_rate[j, i])
        w = _solve_onset(q, circ, cd, i)
        for j in range(k_strips):
            onset[i, j] = w[j]
            circ[i, j] = cd[0, j] + cd[1, j] * w[j]
        for j in range(k_strips):
            rot = rotation[j, i]
            if not _commit(z[j], gamma[j], zeta[j], z_body[j], ints[j], reals[j], p_hist[j],
                           l_hist[j], shed[j], suction[j], sc[j], c[j], h[j], added[j],
                           basis[j], new[j], geo[j], origin[j, i], rot,
                           velocity[j, i] - 1j * w[j] / rot, yaw_rate[j, i], pivot[j, i], i):
                status[0] = 1
                status[1] = i
                return
    status[0] = 0


@numba.njit(inline="always")
def _advance_strip(z: ComplexArray, gamma: FloatArray, zeta: ComplexArray,
                   z_body: ComplexArray, ints: IntArray, s: FloatArray, c: ComplexArray,
                   h: ComplexArray, origin: ComplexArray, rotation: ComplexArray,
                   velocity: ComplexArray, yaw_rate: FloatArray, onset0: complex,
                   onset1: complex, i: int,
                   scratch: ComplexArray) -> bool:  # pragma: no cover - compiled
    """march.advance with a uniform onset flow (the poses relative to it), in the buffers
    ``scratch`` (5, capacity); False when the sums leave the direct sums' range."""
    lam, off, a, dt, delta = s[0], s[1], s[2], s[4], s[5]
    n = ints[0]
    if s[13] > 0 and n >= int(s[14]):
        return False
    u0, u1, work, pred, bodies = scratch[0], scratch[1], scratch[2], scratch[3], scratch[4]
    rot0, rot1 = rotation[i - 1], rotation[i]
    ints[1] += _locate(z, n, origin[i - 1], rot0, lam, off, a, zeta, z_body, True)
    if not _velocity(zeta, gamma, n, c, h, a, lam, off, delta, rot0,
                     velocity[i - 1] - onset0 / rot0, yaw_rate[i - 1], u0):
        return False
    for k in range(n):
        pred[k] = z[k] + dt * (u0[k] + onset0)
    _locate(pred, n, origin[i], rot1, lam, off, a, work, bodies, False)
    if not _velocity(work, gamma, n, c, h, a, lam, off, delta, rot1,
                     velocity[i] - onset1 / rot1, yaw_rate[i], u1):
        return False
    for k in range(n):
        z[k] = z[k] + 0.5 * dt * ((u0[k] + onset0) + (u1[k] + onset1))
    return True


@numba.njit(inline="always")
def _geometry(z: ComplexArray, gamma: FloatArray, zeta: ComplexArray, z_body: ComplexArray,
              n: int, slip: float, s: FloatArray, h: ComplexArray, origin: complex,
              rot: complex, vel: complex, om: float, new: ComplexArray,
              geo: FloatArray) -> None:  # pragma: no cover - compiled
    """march.step_geometry at the pose relative to the guessed onset (velocity ``vel``): the
    wake's circle-plane and body positions (intruders pushed out of the copy), the release point
    and the wake's and the new vortex's shares of the Kutta condition and the impulse."""
    lam, off, a, rf, speed, rho = s[0], s[1], s[2], s[6], s[7], s[8]
    geo[4] = _locate(z, n, origin, rot, lam, off, a, zeta, z_body, False)  # z unchanged
    zte = complex(-a, 0.0)
    z_te = _z(zte, lam, off)
    if s[9] > 0:
        slip = (vel + 1j * om * z_te).real
    slip = max(slip, 0.05 * speed)
    z_new = z_te - rf * slip * s[4]
    zeta_new = _zeta(z_new, lam, off)
    image_new = a**2 / zeta_new.conjugate()
    b_term = (1.0 / (zte - zeta_new) - 1.0 / (zte - image_new)) / _TWO_PI_I
    kutta_wake, p_wake, l_wake = 0.0, 0j, 0.0
    if n:
        a_wake = _point_sum(zte, zeta, gamma, n, a, 1) / _TWO_PI_I
        kutta_wake = (1j * zte * a_wake).real
        for k in range(n):
            p_wake += -1j * rho * gamma[k] * (zeta[k] - a**2 / zeta[k].conjugate())
            hk = h[0].real + 2.0 * _laurent(h, zeta[k]).real
            l_wake += -0.5 * rho * gamma[k] * (abs(z_body[k]) ** 2 - hk)
    h_new = h[0].real + 2.0 * _laurent(h, zeta_new).real
    new[0], new[1] = zeta_new, z_new
    new[2], new[3] = p_wake, -1j * rho * (zeta_new - image_new)
    geo[0], geo[1] = kutta_wake, (1j * zte * b_term).real
    geo[2], geo[3] = l_wake, -0.5 * rho * (abs(z_new) ** 2 - h_new)


@numba.njit(inline="always")
def _bound_affine(gamma: FloatArray, n: int, basis: ComplexArray, geo: FloatArray,
                  s: FloatArray, rot: complex, vel: complex,
                  om: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """lifting_line.bound_affine: ``(c, d)`` of the bound circulation ``c + d w``."""
    kc, kv, kh = basis[0], basis[1], basis[2]
    zte = complex(-s[2], 0.0)
    unit = -1j / rot
    motion0 = vel.conjugate() * kc + vel * kv + om * kh
    motion1 = unit.conjugate() * kc + unit * kv
    g0 = -((1j * zte * motion0).real + geo[0]) / geo[1]
    g1 = -((1j * zte * motion1).real) / geo[1]
    old = 0.0
    for k in range(n):
        old += gamma[k]
    return -(old + g0), -g1


@numba.njit(inline="always")
def _solve_onset(q: FloatArray, circ: FloatArray, cd: FloatArray,
                 i: int) -> FloatArray:  # pragma: no cover - compiled
    """The strips' onset velocities: ``(I - Q_0 d) w = sum_{L>=1} Q_L Gamma(i - L) + Q_0 c``."""
    k = cd.shape[1]
    rhs = np.zeros(k)
    for lag in range(1, i + 1):
        for r in range(k):
            acc = 0.0
            for col in range(k):
                acc += q[lag, r, col] * circ[i - lag, col]
            rhs[r] += acc
    matrix = np.eye(k)
    for r in range(k):
        acc = 0.0
        for col in range(k):
            matrix[r, col] -= q[0, r, col] * cd[1, col]
            acc += q[0, r, col] * cd[0, col]
        rhs[r] += acc
    return np.asarray(np.linalg.solve(matrix, rhs), dtype=np.float64)


@numba.njit(inline="always")
def _commit(z: ComplexArray, gamma: FloatArray, zeta: ComplexArray, z_body: ComplexArray,
            ints: IntArray, reals: FloatArray, p_hist: ComplexArray, l_hist: FloatArray,
            shed: FloatArray, suction: FloatArray, s: FloatArray, c: ComplexArray,
            h: ComplexArray, added: FloatArray, basis: ComplexArray, new: ComplexArray,
            geo: FloatArray, origin: complex, rot: complex, vel: complex, om: float,
            pivot: complex, i: int) -> bool:  # pragma: no cover - compiled
    """lifting_line._commit at the pose relative to the solved onset (velocity ``vel``): shed,
    record the impulse, the slip and the suction parameter; False on a non-finite state."""
    lam, off, a, pivot_x, speed, rho = s[0], s[1], s[2], s[3], s[7], s[8]
    zte = complex(-a, 0.0)
    motion = vel.conjugate() * basis[0] + vel * basis[1] + om * basis[2]
    g_new = -((1j * zte * motion).real + geo[0]) / geo[1]  # march.shed_strength
    pm = [rho * added[r, 0] * vel.real + rho * added[r, 1] * vel.imag + rho * added[r, 2] * om
          for r in range(3)]  # march.geometry_impulse: rows of rho A
    p = rot * (complex(pm[0], pm[1]) + new[2] + g_new * new[3])
    lp = pm[2] + geo[2] + g_new * geo[3] + ((-rot * pivot_x).conjugate() * p).imag
    n = ints[0]
    if geo[4] > 0:
        ints[1] += int(geo[4])
        for k in range(n):
            z[k] = origin + rot * z_body[k]
    z[n] = origin + rot * new[1]
    gamma[n] = g_new
    zeta[n] = new[0]
    n += 1
    ints[0] = n
    p_off = complex(reals[1], reals[2])
    p_hist[i] = p + p_off
    l_hist[i] = lp + reals[3] - (pivot.conjugate() * p_off).imag
    shed[i] = g_new
    f = _motion(c, h, a, vel, om)
    d2f = _laurent(_weighted(f, 2), zte) / (zte * zte)
    w2 = d2f + _point_sum(zte, zeta, gamma, n, a, 2) / _TWO_PI_I
    u = (w2 / _d2z(zte, lam, off)).conjugate()
    z_te = _z(zte, lam, off)
    reals[0] = -(u - (vel + 1j * om * z_te)).real
    zle = -zte
    v_b = vel + 1j * om * _z(zle, lam, off)
    rel = _circle_dw(zle, _weighted(f, 1), zeta, gamma, n, a) - v_b.conjugate() * _dz(zle, lam,
                                                                                     off)
    suction[i] = (1j * zle / abs(zle) * rel).real / (4.0 * speed)
    return _finite(z, n, p_hist[i], l_hist[i], reals[0])
