"""Compiled kernels of the vortex lattice: straight vortex segments (Biot-Savart), the influence
of a grid of vortex rings, and the march of a rigid fin with its shed wake.

Every kernel takes flat arrays and scalars and returns arrays (docs/STYLE: compiled code that
stays readable); ``tests/test_vortex_lattice.py`` holds their slow numpy twins. A *grid*
is an array ``(rows, columns, 3)`` of ring corners; ring ``(i, j)`` has its front leg on row
``i`` and its back leg on row ``i + 1`` and is traversed ``F_j -> B_j -> B_j+1 -> F_j+1``, so
that a positive circulation turns right-handed about ``(B_j+1 - F_j) x (F_j+1 - B_j)``.
Adjacent rings share legs; the grid sums are taken over unique segments whose strength is
the difference of the two rings' circulations.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

CORE = 1e-6
"""A point closer to a segment's line than CORE times the segment's length gets no velocity
from it (the filament is singular; the cut-off only removes a segment's own 0/0)."""
_FOUR_PI = 4.0 * math.pi
_FAST = {"reassoc", "contract", "nsz"}  # as caudal.flow.kernels: no "arcp", "nnan", "ninf"


@numba.njit(cache=True, inline="always")
def _segment(px: float, py: float, pz: float, ax: float, ay: float, az: float,
             bx: float, by: float, bz: float, gamma: float, out: FloatArray, k: int) -> None:
    """Add to ``out[k]`` the velocity [m/s] at P of a straight filament A -> B of circulation
    ``gamma`` [m^2/s] (Katz and Plotkin, Eq. 10.115)."""
    r1x, r1y, r1z = px - ax, py - ay, pz - az
    r2x, r2y, r2z = px - bx, py - by, pz - bz
    cx = r1y * r2z - r1z * r2y
    cy = r1z * r2x - r1x * r2z
    cz = r1x * r2y - r1y * r2x
    cross2 = cx * cx + cy * cy + cz * cz
    r0x, r0y, r0z = bx - ax, by - ay, bz - az
    r0sq = r0x * r0x + r0y * r0y + r0z * r0z
    if cross2 <= (CORE * r0sq) ** 2:
        return
    n1 = math.sqrt(r1x * r1x + r1y * r1y + r1z * r1z)
    n2 = math.sqrt(r2x * r2x + r2y * r2y + r2z * r2z)
    dot = (r0x * (r1x / n1 - r2x / n2) + r0y * (r1y / n1 - r2y / n2)
           + r0z * (r1z / n1 - r2z / n2))
    f = gamma * dot / (_FOUR_PI * cross2)
    out[k, 0] += f * cx
    out[k, 1] += f * cy
    out[k, 2] += f * cz


@numba.njit(cache=True)
def ring_velocities(points: FloatArray, grid: FloatArray) -> FloatArray:
    """Velocity [m/s] at each point of each ring of ``grid`` at unit circulation:
    ``(points, rings, 3)``, rings numbered row-major ``i * (columns - 1) + j``."""
    rows, cols = grid.shape[0] - 1, grid.shape[1] - 1
    out = np.zeros((points.shape[0], rows * cols, 3))
    tmp = np.zeros((1, 3))
    for p in range(points.shape[0]):
        px, py, pz = points[p, 0], points[p, 1], points[p, 2]
        for i in range(rows):
            for j in range(cols):
                tmp[0, :] = 0.0
                f0, f1 = grid[i, j], grid[i, j + 1]
                b0, b1 = grid[i + 1, j], grid[i + 1, j + 1]
                _segment(px, py, pz, f0[0], f0[1], f0[2], b0[0], b0[1], b0[2], 1.0, tmp, 0)
                _segment(px, py, pz, b0[0], b0[1], b0[2], b1[0], b1[1], b1[2], 1.0, tmp, 0)
                _segment(px, py, pz, b1[0], b1[1], b1[2], f1[0], f1[1], f1[2], 1.0, tmp, 0)
                _segment(px, py, pz, f1[0], f1[1], f1[2], f0[0], f0[1], f0[2], 1.0, tmp, 0)
                out[p, i * cols + j, :] = tmp[0, :]
    return out


@numba.njit(cache=True)
def grid_velocity(points: FloatArray, grid: FloatArray, gamma: FloatArray,
                  rows: int) -> FloatArray:
    """Velocity [m/s] at each point induced by the first ``rows`` rings of ``grid`` (rows
    ``0 .. rows`` of corners) with circulations ``gamma[:rows]`` [m^2/s], summed over unique
    segments: ``(points, 3)``."""
    cols = grid.shape[1] - 1
    out = np.zeros((points.shape[0], 3))
    if rows == 0:
        return out
    for p in range(points.shape[0]):
        px, py, pz = points[p, 0], points[p, 1], points[p, 2]
        for m in range(rows + 1):  # spanwise, +j: the back leg of ring m-1, the front of ring m
            for j in range(cols):
                s = (gamma[m - 1, j] if m > 0 else 0.0) - (gamma[m, j] if m < rows else 0.0)
                a, b = grid[m, j], grid[m, j + 1]
                _segment(px, py, pz, a[0], a[1], a[2], b[0], b[1], b[2], s, out, p)
        for i in range(rows):  # chordwise legs between rows i and i + 1, directed aft
            for j in range(cols + 1):
                s = (gamma[i, j] if j < cols else 0.0) - (gamma[i, j - 1] if j > 0 else 0.0)
                a, b = grid[i, j], grid[i + 1, j]
                _segment(px, py, pz, a[0], a[1], a[2], b[0], b[1], b[2], s, out, p)
    return out


@numba.njit(cache=True)
def _rotate(v: FloatArray, c: float, s: float) -> FloatArray:
    """Body-frame vectors ``(n, 3)`` in inertial axes (a yaw ``theta`` about z)."""
    out = np.empty_like(v)
    out[:, 0] = c * v[:, 0] - s * v[:, 1]
    out[:, 1] = s * v[:, 0] + c * v[:, 1]
    out[:, 2] = v[:, 2]
    return out


@numba.njit(cache=True)
def _place(v: FloatArray, c: float, s: float, x0: float, y0: float) -> FloatArray:
    """Body-frame points ``(n, 3)`` placed at the pivot ``(x0, y0, 0)`` with yaw ``theta``."""
    out = _rotate(v, c, s)
    out[:, 0] += x0
    out[:, 1] += y0
    return out


@numba.njit(cache=True)
def _motion_velocity(r: FloatArray, speed: float, hdot: float, omega: float) -> FloatArray:
    """Inertial velocity [m/s] of body points at inertial offsets ``r`` from the pivot."""
    out = np.zeros_like(r)
    out[:, 0] = speed - omega * r[:, 1]
    out[:, 1] = hdot + omega * r[:, 0]
    return out


@numba.njit(cache=True)
def _area_vector(f0: FloatArray, b0: FloatArray, b1: FloatArray, f1: FloatArray) -> FloatArray:
    """Vector area [m^2] of a ring ``F_j, B_j, B_j+1, F_j+1`` (half the diagonals' cross)."""
    d1, d2 = b1 - f0, f1 - b0
    return 0.5 * np.array([d1[1] * d2[2] - d1[2] * d2[1], d1[2] * d2[0] - d1[0] * d2[2],
                           d1[0] * d2[1] - d1[1] * d2[0]])


@numba.njit(cache=True)
def march(collocation: FloatArray, normal: FloatArray, area: FloatArray, center: FloatArray,
          shed: FloatArray, legs: FloatArray, leg_plus: IntArray, leg_minus: IntArray,
          leg_te: IntArray, leg_bound: FloatArray, inverse: FloatArray,
          time: FloatArray, heave: FloatArray, heave_velocity: FloatArray, pitch: FloatArray,
          pitch_velocity: FloatArray, speed: float, density: float
          ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """March a rigid fin and its wake over the given instants (body frame: x forward, y the
    mean surface's normal, z spanwise, origin at the pivot; the fluid at rest, the pivot at
    ``(U t, h, 0)``).

    Each step places the fin, solves the zero-normal-flow condition at the collocation
    points with the wake known (``inverse`` of the body-frame influence matrix), loads the fin
    and sheds a wake ring behind each trailing-edge ring with that ring's circulation (the
    wake stays where it is shed: convected with the free stream). Loads: the Kutta-Joukowski
    force on every bound segment with the local relative velocity (the steady part of the
    pressure difference, Katz and Plotkin Eq. 13.151, and the leading-edge suction) plus
    ``-rho dGamma/dt A`` on every ring (its unsteady part).

    Parameters
    ----------
    collocation, normal, area, center : ndarray (rings, 3)
        Body-frame collocation points [m], unit normals, vector areas [m^2], ring centres [m].
    shed : ndarray (columns + 1, 3)
        The trailing-edge rings' back corners [m] (where the wake starts).
    legs : ndarray (segments, 2, 3)
        The bound segments' end points [m]; ``leg_plus``, ``leg_minus``: the rings whose
        circulation the segment carries with + and - (-1: none); ``leg_te``: the trailing-edge
        column a segment also shares with the newest wake ring (-1: none).
    leg_bound : ndarray (segments, rings, 3)
        Body-frame velocity at each segment's midpoint of each ring at unit circulation.
    inverse : ndarray (rings, rings)
    time, heave, heave_velocity, pitch, pitch_velocity : ndarray (steps,)
        t [s], h [m], dh/dt [m/s], theta [rad], dtheta/dt [rad/s].
    speed, density : float
        U [m/s], rho [kg/m^3].

    Returns
    -------
    gamma : ndarray (steps, rings)
        Ring circulations [m^2/s].
    force : ndarray (steps, 3)
        Force on the fin [N], inertial axes.
    moment : ndarray (steps,)
        z-moment [N m] about the pivot, counter-clockwise.
    impulse : ndarray (steps, 3)
        The fluid's impulse [N s], ``rho sum Gamma A`` over the bound and wake rings.
    """
    steps, rings, cols = time.size, collocation.shape[0], shed.shape[0] - 1
    te0 = rings - cols
    wake = np.zeros((steps + 1, cols + 1, 3))
    wake_gamma = np.zeros((steps, cols))
    gamma = np.zeros((steps, rings))
    force = np.zeros((steps, 3))
    moment = np.zeros(steps)
    impulse = np.zeros((steps, 3))
    wake_impulse = np.zeros(3)
    mids = 0.5 * (legs[:, 0, :] + legs[:, 1, :])
    vectors = legs[:, 1, :] - legs[:, 0, :]
    for n in range(steps):
        c, s = math.cos(pitch[n]), math.sin(pitch[n])
        x0, y0 = speed * time[n], heave[n]
        wake[n] = _place(shed, c, s, x0, y0)
        if n > 0:  # the ring shed last step now spans rows n-1 .. n
            for j in range(cols):
                a = _area_vector(wake[n, j], wake[n - 1, j], wake[n - 1, j + 1], wake[n, j + 1])
                wake_impulse += density * wake_gamma[n - 1, j] * a
        points = _place(collocation, c, s, x0, y0)
        at = _place(mids, c, s, x0, y0)
        # the wake at the collocation points and the segments' midpoints, in one pass
        induced = wake_velocity(np.concatenate((points, at)), wake, wake_gamma, n)
        normals = _rotate(normal, c, s)
        kinematic = _motion_velocity(points - np.array([x0, y0, 0.0]), speed,
                                     heave_velocity[n], pitch_velocity[n])
        rhs = np.sum((kinematic - induced[:rings]) * normals, axis=1)
        g = inverse @ rhs
        gamma[n] = g
        # the Kutta-Joukowski force on each bound segment
        rel = _rotate(_bound_velocity(leg_bound, g), c, s) + induced[rings:] - _motion_velocity(
            at - np.array([x0, y0, 0.0]), speed, heave_velocity[n], pitch_velocity[n])
        dl = _rotate(vectors, c, s)
        f = np.zeros(3)
        m = 0.0
        for k in range(legs.shape[0]):
            st = (g[leg_plus[k]] if leg_plus[k] >= 0 else 0.0) - (
                g[leg_minus[k]] if leg_minus[k] >= 0 else 0.0)
            if leg_te[k] >= 0 and n > 0:
                st -= wake_gamma[n - 1, leg_te[k]]
            fk = density * st * np.cross(rel[k], dl[k])
            f += fk
            m += (at[k, 0] - x0) * fk[1] - (at[k, 1] - y0) * fk[0]
        # the unsteady part, -rho dGamma/dt A, second-order backward differences
        if n >= 1:
            dt = time[n] - time[n - 1]
            if n >= 2:
                rate = (3.0 * g - 4.0 * gamma[n - 1] + gamma[n - 2]) / (2.0 * dt)
            else:
                rate = (g - gamma[n - 1]) / dt
            areas = _rotate(area, c, s)
            centres = _place(center, c, s, x0, y0)
            for k in range(rings):
                fk = -density * rate[k] * areas[k]
                f += fk
                m += (centres[k, 0] - x0) * fk[1] - (centres[k, 1] - y0) * fk[0]
        force[n] = f
        moment[n] = m
        areas = _rotate(area, c, s)
        impulse[n] = wake_impulse
        for k in range(rings):
            impulse[n] += density * g[k] * areas[k]
        wake_gamma[n] = g[te0:]
    return gamma, force, moment, impulse


@numba.njit(cache=True, fastmath=_FAST, error_model="numpy", boundscheck=False)
def wake_velocity(points: FloatArray, wake: FloatArray, wake_gamma: FloatArray,
                  rings: int) -> FloatArray:
    """Velocity [m/s] at each point of the first ``rings`` wake rings, in one pass: ring ``k``
    spans corner rows ``k + 1`` (newer, its front) and ``k`` of ``wake`` with circulation
    ``wake_gamma[k]`` [m^2/s]; summed over unique segments, each point's distances to the
    corners computed once and shared by the segments that meet there: ``(points, 3)``.

    The same sums as :func:`grid_velocity` over the rows read newest first, to round-off
    (pure summation loops: fastmath with reassociation, contraction and no signed zeros
    only, as :mod:`caudal.flow.kernels`)."""
    out = np.zeros((points.shape[0], 3))
    if rings == 0:
        return out
    cols, rows = wake.shape[1] - 1, rings + 1
    span = np.zeros((rows, cols))  # row r, r -> r, j + 1
    chord = np.zeros((rings, cols + 1))  # ring k, row k + 1 -> row k
    for k in range(rings):
        for j in range(cols):
            span[k, j] += wake_gamma[k, j]
            span[k + 1, j] -= wake_gamma[k, j]
            chord[k, j] += wake_gamma[k, j]
            chord[k, j + 1] -= wake_gamma[k, j]
    dx, dy = np.empty((rows, cols + 1)), np.empty((rows, cols + 1))
    dz, inv = np.empty((rows, cols + 1)), np.empty((rows, cols + 1))
    for p in range(points.shape[0]):
        px, py, pz = points[p, 0], points[p, 1], points[p, 2]
        for r in range(rows):
            for j in range(cols + 1):
                x, y, z = px - wake[r, j, 0], py - wake[r, j, 1], pz - wake[r, j, 2]
                dx[r, j], dy[r, j], dz[r, j] = x, y, z
                inv[r, j] = 1.0 / math.sqrt(x * x + y * y + z * z)
        ux = uy = uz = 0.0
        for r in range(rows):
            for j in range(cols):
                a, b, c = _pair(dx[r, j], dy[r, j], dz[r, j], inv[r, j], dx[r, j + 1],
                                dy[r, j + 1], dz[r, j + 1], inv[r, j + 1], span[r, j])
                ux, uy, uz = ux + a, uy + b, uz + c
        for k in range(rings):
            for j in range(cols + 1):
                a, b, c = _pair(dx[k + 1, j], dy[k + 1, j], dz[k + 1, j], inv[k + 1, j],
                                dx[k, j], dy[k, j], dz[k, j], inv[k, j], chord[k, j])
                ux, uy, uz = ux + a, uy + b, uz + c
        out[p, 0], out[p, 1], out[p, 2] = ux, uy, uz
    return out


@numba.njit(cache=True, fastmath=_FAST, error_model="numpy", inline="always")
def _pair(x1: float, y1: float, z1: float, i1: float, x2: float, y2: float, z2: float,
          i2: float, gamma: float) -> tuple[float, float, float]:
    """The velocity [m/s] of a filament A -> B of circulation ``gamma`` at P from
    ``r1 = P - A``, ``r2 = P - B`` and their inverse lengths (:func:`_segment`)."""
    cx, cy, cz = y1 * z2 - z1 * y2, z1 * x2 - x1 * z2, x1 * y2 - y1 * x2
    cross2 = cx * cx + cy * cy + cz * cz
    r0x, r0y, r0z = x1 - x2, y1 - y2, z1 - z2
    r0sq = r0x * r0x + r0y * r0y + r0z * r0z
    if cross2 <= (CORE * r0sq) ** 2:
        return 0.0, 0.0, 0.0
    dot = (r0x * (x1 * i1 - x2 * i2) + r0y * (y1 * i1 - y2 * i2) + r0z * (z1 * i1 - z2 * i2))
    f = gamma * dot / (_FOUR_PI * cross2)
    return f * cx, f * cy, f * cz


@numba.njit(cache=True)
def _bound_velocity(leg_bound: FloatArray, g: FloatArray) -> FloatArray:
    """Body-frame velocity [m/s] at the segments' midpoints of the bound rings."""
    out = np.zeros((leg_bound.shape[0], 3))
    for k in range(leg_bound.shape[0]):
        for r in range(g.size):
            out[k, 0] += leg_bound[k, r, 0] * g[r]
            out[k, 1] += leg_bound[k, r, 1] * g[r]
            out[k, 2] += leg_bound[k, r, 2] * g[r]
    return out
