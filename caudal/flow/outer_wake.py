"""The finite-span model's stations and its outer wake (:mod:`caudal.flow.lifting_line`).

Its numerics (:class:`SpanSettings`), the strips' span stations and the weights that integrate
a load over the span (:func:`stations`), and the planar lattice of vortex rings behind the
lifting line as convolution kernels (:func:`outer_kernel`; docs/theory.md, section 10, steps 1
and 3).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from caudal.flow.planform import CONTROL_POINTS, Planform

__all__ = ["SpanSettings", "Stations", "stations", "outer_kernel"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SpanSettings:
    """Numerics of the finite-span model.

    Parameters
    ----------
    stations : int
        Strips per half span, N (symmetric fin). The default 4 keeps the mean thrust and power
        within 1 % of 8 stations (docs/validation.md, section 8).
    segments : int
        Outer-lattice segments per station, odd (each station is then the midpoint of a segment
        whose circulation is exactly its own, which the 2-D subtraction needs).
    control : str
        Where the 3-D correction is taken: ``"line"``, on a lifting line through the trailing
        edges (the asymptotic theory, which reproduces Prandtl's lifting line in steady flow),
        or ``"three_quarter"``, at three quarters of each chord behind a lifting line through
        the quarter chords (Weissinger's rule, which approaches lifting-surface theory at low
        aspect ratio).
    """

    stations: int = 4
    segments: int = 3
    control: str = "line"

    def __post_init__(self) -> None:
        if self.stations < 1 or self.segments < 1 or self.segments % 2 == 0:
            raise ValueError("stations must be >= 1 and segments an odd number >= 1")
        if self.control not in CONTROL_POINTS:
            raise ValueError(f"control must be one of {CONTROL_POINTS}, got {self.control!r}")


@dataclass(frozen=True)
class Stations:
    """Where the strips are, and how the span is integrated over them.

    Attributes
    ----------
    theta : ndarray, shape (N,)
        Glauert angles ``(2i - 1) pi / (4N)`` of the half-span stations [rad].
    z : ndarray, shape (N,)
        Span positions ``s cos(theta)`` [m] from mid-span.
    chord : ndarray, shape (N,)
        Local chords [m].
    weight : ndarray, shape (N,)
        Span weights [m]: ``sum_j weight_j f_j`` is the integral of an even ``f`` over the whole
        span, exact for a uniform ``f`` and the Glauert modes ``sin((2k - 1) theta)``,
        ``k < N``.
    """

    theta: FloatArray
    z: FloatArray
    chord: FloatArray
    weight: FloatArray


def stations(planform: Planform, settings: SpanSettings) -> Stations:
    """The strips' stations of a planform (see :class:`Stations`)."""
    n = settings.stations
    s = 0.5 * planform.span
    theta = (2.0 * np.arange(1, n + 1) - 1.0) * np.pi / (4.0 * n)
    z = s * np.cos(theta)
    # exact for 1 and sin((2k-1) theta), k = 1 .. n-1: int sin((2k-1)t) sin t dt = pi/2 (k = 1)
    basis = np.vstack([np.ones(n)] + [np.sin((2 * k - 1) * theta) for k in range(1, n)])
    exact = np.zeros(n)
    exact[0] = 2.0 * s
    if n > 1:
        exact[1] = 0.5 * np.pi * s
    weight = np.asarray(np.linalg.solve(basis, exact), dtype=np.float64)
    return Stations(theta, z, planform.chord(z), weight)


def _segment_velocity(a: FloatArray, b: FloatArray, point: FloatArray) -> FloatArray:
    """Velocity [1/m per unit circulation] of straight vortex segments ``a -> b`` at ``point``
    (Biot-Savart; vectors (..., 3)), zero where the point is on a segment's line."""
    r1, r2 = point - a, point - b
    r0 = b - a
    cross = np.cross(r1, r2)
    c2 = np.sum(cross**2, axis=-1)
    n1, n2 = np.linalg.norm(r1, axis=-1), np.linalg.norm(r2, axis=-1)
    dot = np.sum(r0 * (r1 / n1[..., None] - r2 / n2[..., None]), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        factor = np.where(c2 > 1e-24 * np.sum(r0**2, axis=-1) ** 2, dot / (4 * np.pi * c2), 0.0)
    return np.asarray(cross * factor[..., None])


def _interpolation(theta_stations: FloatArray, theta_points: FloatArray) -> FloatArray:
    """Matrix from station values to values at ``theta_points`` by the symmetric series."""
    n = theta_stations.size
    modes = 2 * np.arange(1, n + 1) - 1
    series = np.sin(np.outer(theta_stations, modes))
    at = np.sin(np.outer(theta_points, modes))
    return np.asarray(at @ np.linalg.inv(series))


def outer_kernel(planform: Planform, settings: SpanSettings, rows: int,
                 row_offset: float, row_step: float,
                 control: FloatArray | None = None,
                 trailing: FloatArray | None = None) -> FloatArray:
    """The convolution kernels ``Q_L`` [1/m]: ``w_i(n) = sum_L sum_j Q_L[i, j] Gamma_j(n - L)``.

    Parameters
    ----------
    planform, settings :
        The fin and its stations.
    rows : int
        Number of kernels (``L = 0 .. rows - 1``).
    row_offset, row_step : float
        The row shed ``L`` steps ago lies ``row_offset + L row_step`` [m] behind the trailing
        edge (``q U dt`` and ``U dt``).
    control : ndarray, shape (N,), optional
        Distance [m] behind the lifting line at which each station's velocity is taken (default
        0: on the line).
    trailing : ndarray, shape (2 N segments,), optional
        Distance [m] from the lifting line to the trailing edge along each outer segment (default
        0: the line runs through the trailing edges).

    Returns
    -------
    ndarray, shape (rows, N, N)
        The 3-D wake's lateral velocity at the stations per unit station circulation, less the
        2-D flow of each station's own circulation (infinite lines at the same places: the bound
        vortex, when the velocity is taken off the line, and every row).
    """
    st = stations(planform, settings)
    n, m = settings.stations, 2 * settings.stations * settings.segments
    s = 0.5 * planform.span
    nodes = -s * np.cos(np.arange(m + 1) * np.pi / m)
    mids = (np.arange(m) + 0.5) * np.pi / m  # segment midpoints in theta (z = -s cos)
    interp = _interpolation(st.theta, np.pi - mids)  # theta measured from +z: z = s cos(theta)
    xc = np.zeros(n) if control is None else np.asarray(control, dtype=float)
    xte = np.zeros(m) if trailing is None else np.asarray(trailing, dtype=float)
    rear = xte[None, :] + row_offset + row_step * np.arange(rows)[:, None]  # (rows, m)
    front = np.concatenate([np.zeros((1, m)), rear[:-1]])  # ring 0: the bound vortex
    point = np.stack([-xc, np.zeros(n), st.z], axis=-1)  # (N, 3): x, y, z
    z0, z1 = (np.broadcast_to(z, (rows, m)) for z in (nodes[:-1], nodes[1:]))
    xf, xr = -front, -rear

    def edge(xa: FloatArray, za: FloatArray, xb: FloatArray, zb: FloatArray) -> FloatArray:
        a = np.stack(np.broadcast_arrays(xa, 0.0 * xa, za), axis=-1)  # (rows, m, 3)
        b = np.stack(np.broadcast_arrays(xb, 0.0 * xb, zb), axis=-1)
        return np.asarray(_segment_velocity(a[:, None], b[:, None],
                                            point[None, :, None, :])[..., 1])  # (rows, N, m)

    kernel = (edge(xf, z0, xf, z1) + edge(xf, z1, xr, z1) + edge(xr, z1, xr, z0)
              + edge(xr, z0, xf, z0))  # front (+z), leg, rear (-z), leg
    q = kernel @ interp  # (rows, N, N)
    own = np.argmin(np.abs(mids[None, :] - (np.pi - st.theta)[:, None]), axis=1)
    for i, j in enumerate(own):  # a line +z at x_e induces 1 / (2 pi (x_p - x_e)) at x_p
        lines = -1.0 / (2.0 * np.pi * (rear[:, j] - xc[i]))
        lines[1:] += 1.0 / (2.0 * np.pi * (front[1:, j] - xc[i]))
        if xc[i] > 0:
            lines[0] += -1.0 / (2.0 * np.pi * xc[i])
        q[:, i, i] -= lines
    return np.asarray(q)
