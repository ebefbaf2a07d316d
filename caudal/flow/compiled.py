"""The prescribed march of a Joukowski foil compiled: every step of :func:`caudal.flow.solver.
simulate_flow` in one numba loop over plain arrays.

Same algorithm, same order of operations as the step's pieces in :mod:`caudal.flow.march`
(their slow, readable twins): the wake's Heun step with the blob sums of
:mod:`caudal.flow.kernels` and Routh's correction, the far-wake amalgamation of
:mod:`caudal.flow.wake`, the release point, the Kutta strength, the impulse, the trailing edge's
slip and the leading-edge suction parameter. ``tests/test_march_reference.py`` holds the result
to the numbers recorded from the pure-Python march within 1e-9, and ``tests/test_compiled.py``
compares the two marches step by step.

The state of a march is a struct of arrays (:class:`MarchState`) with a count; one compiled call
advances it over a range of steps (:func:`march_range`), so that the Python level (the periodic
stop, snapshots, the run checks' observer, progress) runs only between ranges, never per step.

What stays on the Python march (:func:`compilable` says which): a NACA section (its map is a
series with a Newton inverse), leading-edge shedding, the tree code (``wake_method = "tree"``, and
``"auto"`` once a wake reaches :data:`caudal.flow.kernels.TREE_CROSSOVER` vortices, where the
compiled march hands the whole run back), and the threaded sums.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from caudal.flow.geometry import JoukowskiMap
from caudal.flow.kernels import TREE_CROSSOVER, _direct
from caudal.flow.march import FlowSettings, Foil
from caudal.flow.wake import merge_pass_marked

__all__ = ["MarchState", "compilable", "march_range", "new_state", "body_arrays", "pauses",
           "OK", "DIVERGED", "NEEDS_TREE"]

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

OK, DIVERGED, NEEDS_TREE = 0, 1, 2
"""Status of :func:`march_range`: done, a non-finite state at step ``bad_step``, or a wake that
reached the tree code's crossover under ``wake_method = "auto"``."""

_TWO_PI_I = 2j * np.pi


def compilable(foil: Foil, settings: FlowSettings) -> bool:
    """Whether :func:`march_range` runs this foil and these settings (module notes)."""
    threads_used = settings.threads > 1 and settings.n_steps + 1 >= 1000
    return (isinstance(foil.cmap, JoukowskiMap) and settings.leading_edge is None
            and settings.wake_method in ("auto", "direct") and not threads_used)


@dataclass
class MarchState:
    """The compiled march's state between ranges of steps (mutated in place by the march).

    ``z``, ``gamma``: inertial positions [m] and circulations [m^2/s] of the wake, oldest first,
    the first ``ints[0]`` valid (capacity ``n_steps + 1``); ``zeta``: their circle-plane
    positions [m] after the last step's shedding; ``ints``: count, vortices pushed out of the
    body, vortices merged, status, the step a non-finite state was met; ``reals``: the trailing
    edge's slip [m/s] and the impulse offsets of merging (linear re, im [N s/m], angular [N s]);
    ``impulse``, ``angular_impulse``, ``shed``, ``suction``: the histories, per step.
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

    @property
    def count(self) -> int:
        """Vortices in the wake."""
        return int(self.ints[0])


def new_state(n_steps: int, speed: float) -> MarchState:
    """An empty wake before step 0 (the slip starts at the forward speed, as the Python march)."""
    cap = n_steps + 1
    return MarchState(np.zeros(cap, complex), np.zeros(cap), np.zeros(cap, complex),
                      np.zeros(5, np.int64), np.array([speed, 0.0, 0.0, 0.0]),
                      np.zeros(cap, complex), np.zeros(cap), np.zeros(cap), np.zeros(cap))


def body_arrays(foil: Foil, settings: FlowSettings) -> tuple[FloatArray, ComplexArray,
                                                            ComplexArray, FloatArray]:
    """The foil and settings as the compiled march takes them: the scalars (Joukowski lambda
    and offset, circle radius, pivot x [m]; time step [s]; core radius [m]; release fraction;
    speed [m/s]; density [kg/m^3]; body release rule, merging on, merging's least distance [m]
    and velocity limit [m/s], wake_method "auto", the tree's crossover: the order ``_march``
    reads them in), the Laurent coefficients c_n and h_n, and the added-impulse matrix per unit
    density."""
    cmap = foil.cmap
    assert isinstance(cmap, JoukowskiMap)
    merge = settings.merge
    scalars = np.array([
        cmap.lam, cmap.offset, foil.body.radius, foil.pivot_x, settings.time_step,
        settings.core_radius, settings.release_fraction, settings.speed, settings.density,
        1.0 if settings.release_rule == "body" else 0.0,
        1.0 if merge is not None else 0.0,
        merge.min_distance * foil.chord if merge is not None else 0.0,
        merge.tolerance * merge.speed if merge is not None else 0.0,
        1.0 if settings.wake_method == "auto" else 0.0, float(TREE_CROSSOVER)])
    added = np.ascontiguousarray(foil.body.added_impulse, dtype=np.float64)
    return (scalars, np.ascontiguousarray(foil.body.c, dtype=np.complex128),
            np.ascontiguousarray(foil.body.h, dtype=np.complex128), added)


def march_range(state: MarchState, body: tuple[FloatArray, ComplexArray, ComplexArray,
                                               FloatArray],
                poses: tuple[ComplexArray, ComplexArray, ComplexArray, FloatArray,
                             ComplexArray], first: int, last: int) -> int:
    """Advance the march over steps ``first .. last`` (inclusive); return the status.

    ``poses`` are the per-step arrays of :class:`caudal.flow.kinematics.Pose`: origin, rotation,
    body-axes velocity, yaw rate and pivot.
    """
    _load_shared_kernels()
    scalars, c, h, added = body
    _march(state.z, state.gamma, state.zeta, state.ints, state.reals, state.impulse,
           state.angular_impulse, state.shed, state.suction, scalars, c, h, added, *poses,
           first, last)
    return int(state.ints[3])


def pauses(n_steps: int, wanted: set[int], cycle: int | None,
           progress: bool) -> tuple[list[int], set[int]]:
    """The steps after which a compiled march returns to Python: those ``wanted`` (an
    observer's, snapshots), each cycle end when a periodic stop checks every ``cycle`` steps,
    about every twentieth of the run with a progress report, and the last; and the cycle ends."""
    ends = set(range(0, n_steps + 1, cycle)) if cycle is not None else set()
    ticks = set(range(0, n_steps + 1, max(1, n_steps // 20))) if progress else set()
    return sorted({i for i in wanted | ends | ticks if 0 <= i <= n_steps} | {n_steps}), ends


_SHARED_LOADED: list[bool] = []


def _load_shared_kernels() -> None:
    """Load the compiled kernels the march shares with the Python march (the direct sums, the
    merging pass) through their own dispatchers before the march's first call in a process (the
    step's other pieces are inlined into each march, so that no two marches share their code).

    A compiled function that calls another is cached with the callee's code, and a process
    resolves the callee's symbol to whichever copy it loaded first: the callee's own or the
    caller's. The two copies are the same source but not always the same machine code (they
    can vectorise a reduction differently), so their sums differ in the last bit, which the
    rolled-up wake amplifies to 1e-3 in the loads. Loading the callees' own copies first makes
    every process, and both marches, run the same machine code."""
    if _SHARED_LOADED:
        return
    _direct(np.array([2.0 + 0j, 3.0 + 1j]), np.array([1.0, -1.0]), 1.0, 0.01)
    merge_pass_marked(np.array([5.0, 5.1]), np.zeros(2), np.ones(2), 0.0, 0.0, 1.0, 1.0)
    _SHARED_LOADED.append(True)


# ------------------------------------------------------------------------------------------------
# the Joukowski map (caudal.flow.geometry.JoukowskiMap) and the body's series
# ------------------------------------------------------------------------------------------------


@numba.njit(inline="always")
def _z(zeta: complex, lam: float, off: float) -> complex:  # pragma: no cover - compiled
    s = zeta + off
    return s + lam**2 / s


@numba.njit(inline="always")
def _dz(zeta: complex, lam: float, off: float) -> complex:  # pragma: no cover - compiled
    s = zeta + off
    return 1.0 - lam**2 / (s * s)


@numba.njit(inline="always")
def _d2z(zeta: complex, lam: float, off: float) -> complex:  # pragma: no cover - compiled
    s = zeta + off
    return 2.0 * lam**2 / (s * (s * s))


@numba.njit(inline="always")
def _zeta(z: complex, lam: float, off: float) -> complex:  # pragma: no cover - compiled
    root = np.sqrt(z * z - 4.0 * lam**2)
    s1 = 0.5 * (z + root)
    s2 = 0.5 * (z - root)
    return (s1 if _norm2(s1 - off) >= _norm2(s2 - off) else s2) - off


@numba.njit(inline="always")
def _norm2(w: complex) -> float:  # pragma: no cover - compiled
    """``|w|^2``: compares as ``|w|`` does (to a rounding at a tie) without its square root."""
    return w.real * w.real + w.imag * w.imag


@numba.njit(inline="always")
def _laurent(coef: ComplexArray, zeta: complex) -> complex:  # pragma: no cover - compiled
    """``sum_{n>=1} coef[n] zeta**-n`` (Horner in 1/zeta, as caudal.flow.body._horner)."""
    inv = 1.0 / zeta
    acc = 0j
    for n in range(coef.size - 1, 0, -1):
        acc = (acc + coef[n]) * inv
    return acc


@numba.njit(inline="always")
def _motion(c: ComplexArray, h: ComplexArray, a: float, vel: complex,
            omega: float) -> ComplexArray:  # pragma: no cover - compiled
    """The body-motion potential's coefficients f_n (BodyModel.motion_coefficients)."""
    f = np.empty(c.size, np.complex128)
    cv = vel.conjugate()
    w = 1j * omega
    for n in range(c.size):
        f[n] = cv * c[n] - w * h[n]
    f[0] = 0.0
    f[1] -= vel * a**2
    return f


@numba.njit(inline="always")
def _weighted(f: ComplexArray, power: int) -> ComplexArray:  # pragma: no cover - compiled
    """``n f_n`` (power 1) or ``n (n + 1) f_n`` (power 2), zero at n = 0."""
    out = np.empty(f.size, np.complex128)
    out[0] = 0.0
    for n in range(1, f.size):
        out[n] = (n * f[n]) if power == 1 else (n * (n + 1)) * f[n]
    return out


# ------------------------------------------------------------------------------------------------
# one step's pieces (caudal.flow.march)
# ------------------------------------------------------------------------------------------------


@numba.njit(inline="always")
def _locate(z: ComplexArray, n: int, origin: complex, rot: complex, lam: float, off: float,
            a: float, zeta: ComplexArray, z_body: ComplexArray,
            write_back: bool) -> int:  # pragma: no cover - compiled
    """march.locate: circle-plane and body-frame positions of ``z[:n]``, intruders pushed out
    (and ``z`` updated where ``write_back``); returns how many were pushed."""
    hits = 0
    limit2 = (a * (1.0 + 1e-6)) ** 2
    back = rot.conjugate() / (rot.real**2 + rot.imag**2)  # 1 / rot
    for k in range(n):
        zb = (z[k] - origin) * back
        zk = _zeta(zb, lam, off)
        if _norm2(zk) < limit2:  # inside: |zeta| < a (1 + 1e-6)
            zk = zk * (a * (1.0 + 1e-3) / abs(zk))
            hits += 1
        zeta[k] = zk
        z_body[k] = zb
    if hits:
        for k in range(n):
            z_body[k] = _z(zeta[k], lam, off)
            if write_back:
                z[k] = origin + rot * z_body[k]
    return hits


@numba.njit(inline="always")
def _velocity(zeta: ComplexArray, gamma: FloatArray, n: int, c: ComplexArray, h: ComplexArray,
              a: float, lam: float, off: float, delta: float, rot: complex, vel: complex,
              omega: float, out: ComplexArray) -> bool:  # pragma: no cover - compiled
    """march.vortex_velocity (direct sums); False when the sums are beyond the shared
    division's range (the caller then falls back to the Python march)."""
    sums, ok = _direct(zeta[:n], gamma[:n], a * a, delta * delta)
    if not ok:
        return False
    fd = _weighted(_motion(c, h, a, vel, omega), 1)
    for k in range(n):
        zk = zeta[k]
        dw = -_laurent(fd, zk) / zk + sums[k] / _TWO_PI_I
        inv_dz = 1.0 / _dz(zk, lam, off)
        conj_u = (dw - gamma[k] / (2.0 * _TWO_PI_I) * _d2z(zk, lam, off) * inv_dz) * inv_dz
        out[k] = rot * conj_u.conjugate()
    return True


@numba.njit(inline="always")
def _point_sum(t: complex, zeta: ComplexArray, gamma: FloatArray, n: int, a: float,
               order: int) -> complex:  # pragma: no cover - compiled
    """kernels.point_sums_at at one target (order 1, or 2 for the derivative)."""
    acc = 0j
    for k in range(n):
        zi = a**2 / zeta[k].conjugate()
        if order == 1:
            acc += gamma[k] * (1.0 / (t - zeta[k]) - 1.0 / (t - zi))
        else:
            p, q = 1.0 / (t - zeta[k]), 1.0 / (t - zi)
            acc += gamma[k] * (p * p - q * q)
    return acc if order == 1 else -acc


@numba.njit(inline="always")
def _impulse(zeta: ComplexArray, gamma: FloatArray, z_body: ComplexArray, n: int,
             h: ComplexArray, a: float, rho: float, added: FloatArray, rot: complex,
             vel: complex, omega: float, pivot_x: float) -> tuple[complex, float]:
    """march.impulse: linear [N s/m] and angular [N s] impulse about the pivot."""  # noqa: D401
    q = (vel.real, vel.imag, omega)
    pm = [rho * (added[r, 0] * q[0] + added[r, 1] * q[1] + added[r, 2] * q[2])
          for r in range(3)]
    p_body = complex(pm[0], pm[1])
    l_origin = pm[2]
    ps = 0j
    ls = 0.0
    for k in range(n):
        zk = zeta[k]
        ps += -1j * rho * gamma[k] * (zk - a**2 / zk.conjugate())
        hk = h[0].real + 2.0 * _laurent(h, zk).real
        ls += -0.5 * rho * gamma[k] * (abs(z_body[k]) ** 2 - hk)
    p = rot * (p_body + ps)
    arm = -rot * pivot_x
    return p, l_origin + ls + (arm.conjugate() * p).imag


@numba.njit(inline="always")
def _circle_dw(point: complex, f1: ComplexArray, zeta: ComplexArray, gamma: FloatArray,
               n: int, a: float) -> complex:  # pragma: no cover - compiled
    """leading_edge.circle_dw with the weighted motion coefficients ``f1`` (n f_n)."""
    dw = -_laurent(f1, point) / point
    if n:
        dw += _point_sum(point, zeta, gamma, n, a, 1) / _TWO_PI_I
    return dw


@numba.njit(inline="always")
def _one_impulse(zeta: complex, gamma: float, z_body: complex, h: ComplexArray, a: float,
                 rho: float) -> tuple[complex, float]:  # pragma: no cover - compiled
    """One vortex's share of march.impulse, body axes: linear [N s/m], angular about the
    body-frame origin [N s]."""
    p = -1j * rho * gamma * (zeta - a**2 / zeta.conjugate())
    hk = h[0].real + 2.0 * _laurent(h, zeta).real
    return p, -0.5 * rho * gamma * (abs(z_body) ** 2 - hk)


@numba.njit(inline="always")
def _merge_jump(z: ComplexArray, gamma: FloatArray, n: int, pivot: complex, dmin: float,
                limit: float, origin: complex, rot: complex, lam: float, off: float, a: float,
                h: ComplexArray, rho: float) -> tuple[int, int, complex, float]:
    """wake.merge_wake in place; returns the new count, how many were absorbed and the jump
    (before - after) of the linear [N s/m] and angular impulse about the body-frame origin
    [N s], body axes, which only the merged vortices make (march.merge takes it as the
    difference of the whole wake's impulses: the same sum, without its cancellation)."""
    if n < 2:
        return n, 0, 0j, 0.0
    x = np.empty(n)
    y = np.empty(n)
    for k in range(n):
        x[k] = z[k].real
        y[k] = z[k].imag
    g_old = gamma[:n].copy()
    ox, oy, og, merged, starts = merge_pass_marked(x, y, g_old, pivot.real, pivot.imag,
                                                   dmin, limit)
    jump_p, jump_l = 0j, 0.0
    for m in range(ox.size):
        z[m] = complex(ox[m], oy[m])
        gamma[m] = og[m]
        j = starts[m]
        if j < 0:
            continue
        for k, sign in ((j, 1.0), (j + 1, 1.0), (-1, -1.0)):
            zk, gk = (z[m], og[m]) if k < 0 else (complex(x[k], y[k]), g_old[k])
            zb = (zk - origin) / rot
            dp, dl = _one_impulse(_pushed(_zeta(zb, lam, off), a), gk, zb, h, a, rho)
            jump_p += sign * dp
            jump_l += sign * dl
    return ox.size, merged, jump_p, jump_l


@numba.njit(inline="always")
def _pushed(zeta: complex, a: float) -> complex:  # pragma: no cover - compiled
    """march.push_out of one circle-plane position."""
    if _norm2(zeta) < (a * (1.0 + 1e-6)) ** 2:
        return zeta * (a * (1.0 + 1e-3) / abs(zeta))
    return zeta


# ------------------------------------------------------------------------------------------------
# the march
# ------------------------------------------------------------------------------------------------


@numba.njit(cache=True)
def _march(z: ComplexArray, gamma: FloatArray, zeta: ComplexArray, ints: IntArray,
           reals: FloatArray, p_hist: ComplexArray, l_hist: FloatArray, shed: FloatArray,
           suction: FloatArray, sc: FloatArray, c: ComplexArray, h: ComplexArray,
           added: FloatArray, origin: ComplexArray, rotation: ComplexArray,
           velocity: ComplexArray, yaw_rate: FloatArray, pivot: ComplexArray, first: int,
           last: int) -> None:  # pragma: no cover - compiled
    lam, off, a, pivot_x, dt, delta = sc[0], sc[1], sc[2], sc[3], sc[4], sc[5]
    rf, speed, rho, body_rule, merging = sc[6], sc[7], sc[8], sc[9] > 0, sc[10] > 0
    dmin, limit, auto, crossover = sc[11], sc[12], sc[13] > 0, int(sc[14])
    cap = z.size
    z_body = np.empty(cap, np.complex128)
    work = np.empty(cap, np.complex128)
    u0 = np.empty(cap, np.complex128)
    u1 = np.empty(cap, np.complex128)
    pred = np.empty(cap, np.complex128)
    zte = complex(-a, 0.0)
    z_te = _z(zte, lam, off)
    zle = -zte
    z_le = _z(zle, lam, off)
    dz_le = _dz(zle, lam, off)
    d2z_te = _d2z(zte, lam, off)
    for i in range(first, last + 1):
        n = ints[0]
        if auto and n >= crossover:
            ints[3] = 2
            return
        if i > 0:  # advance: Heun's step of the wake from pose i - 1 to pose i
            # the wake's circle-plane positions at pose i - 1 are those the last step located
            # and shed (march.advance locates them again: the same values, intruders already out)
            if not _velocity(zeta, gamma, n, c, h, a, lam, off, delta, rotation[i - 1],
                             velocity[i - 1], yaw_rate[i - 1], u0):
                ints[3] = 2
                return
            for k in range(n):
                pred[k] = z[k] + dt * u0[k]
            _locate(pred, n, origin[i], rotation[i], lam, off, a, work, z_body, False)
            if not _velocity(work, gamma, n, c, h, a, lam, off, delta, rotation[i],
                             velocity[i], yaw_rate[i], u1):
                ints[3] = 2
                return
            for k in range(n):
                z[k] = z[k] + 0.5 * dt * (u0[k] + u1[k])
            if merging:
                _merge_step(z, gamma, ints, reals, h, a, lam, off, rho, origin[i],
                            rotation[i], pivot[i], pivot_x, dmin, limit)
        n = ints[0]
        rot, vel, om = rotation[i], velocity[i], yaw_rate[i]
        ints[1] += _locate(z, n, origin[i], rot, lam, off, a, zeta, z_body, True)
        f = _motion(c, h, a, vel, om)
        f1 = _weighted(f, 1)
        # the new vortex: release point and Kutta strength (march.release_point, kutta_strength)
        slip = reals[0]
        if body_rule:
            slip = (vel + 1j * om * z_te).real
        slip = max(slip, 0.05 * speed)
        z_new = z_te - rf * slip * dt
        zeta_new = _zeta(z_new, lam, off)
        a_term = _circle_dw(zte, f1, zeta, gamma, n, a)
        img = a**2 / zeta_new.conjugate()
        b_term = (1.0 / (zte - zeta_new) - 1.0 / (zte - img)) / _TWO_PI_I
        g_new = -(1j * zte * a_term).real / (1j * zte * b_term).real
        z[n] = origin[i] + rot * z_new
        gamma[n] = g_new
        zeta[n] = zeta_new
        z_body[n] = z_new
        n += 1
        ints[0] = n
        shed[i] = g_new
        p, lp = _impulse(zeta, gamma, z_body, n, h, a, rho, added, rot, vel, om, pivot_x)
        p_off = complex(reals[1], reals[2])
        p_hist[i] = p + p_off
        l_hist[i] = lp + (reals[3] - (pivot[i].conjugate() * p_off).imag)
        # the trailing edge's slip (march.trailing_edge_slip)
        d2f = _laurent(_weighted(f, 2), zte) / (zte * zte)
        w2 = d2f + _point_sum(zte, zeta, gamma, n, a, 2) / _TWO_PI_I
        u = (w2 / d2z_te).conjugate()
        reals[0] = -(u - (vel + 1j * om * z_te)).real
        # the leading-edge suction parameter (leading_edge.lesp)
        v_b = vel + 1j * om * z_le
        rel = _circle_dw(zle, f1, zeta, gamma, n, a) - v_b.conjugate() * dz_le
        suction[i] = (1j * zle / abs(zle) * rel).real / (4.0 * speed)
        if not _finite(z, n, p_hist[i], l_hist[i], reals[0]):
            ints[3] = 1
            ints[4] = i
            return
    ints[3] = 0


@numba.njit(inline="always")
def _merge_step(z: ComplexArray, gamma: FloatArray, ints: IntArray, reals: FloatArray,
                h: ComplexArray, a: float, lam: float, off: float, rho: float, origin: complex,
                rot: complex, pivot: complex, pivot_x: float, dmin: float,
                limit: float) -> None:  # pragma: no cover - compiled
    """march.merge: amalgamate, and add the impulse jump to the offsets (solver's bookkeeping:
    the angular jump moved from the body-frame origin to the pivot, then to the inertial
    origin's convention of the offsets)."""
    m, absorbed, p_body, l_origin = _merge_jump(z, gamma, ints[0], pivot, dmin, limit, origin,
                                                rot, lam, off, a, h, rho)
    ints[0] = m
    if not absorbed:
        return
    ints[2] += absorbed
    jump_p = rot * p_body
    jump_l = l_origin + ((-rot * pivot_x).conjugate() * jump_p).imag
    reals[1] += jump_p.real
    reals[2] += jump_p.imag
    reals[3] += jump_l + (pivot.conjugate() * jump_p).imag


@numba.njit(inline="always")
def _finite(z: ComplexArray, n: int, p: complex, lp: float,
            slip: float) -> bool:  # pragma: no cover - compiled
    for k in range(n):
        if not (np.isfinite(z[k].real) and np.isfinite(z[k].imag)):
            return False
    return bool(np.isfinite(p.real) and np.isfinite(p.imag) and np.isfinite(lp)
                and np.isfinite(slip))

