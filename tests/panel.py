"""A linear-strength vortex panel method for steady lift, independent of the conformal maps.

Used by the tests only, as the independent potential-flow result for the NACA section.  The
surface is cut into straight panels between nodes; the vortex-sheet strength gamma varies linearly
along each panel (continuous at the nodes).  The stream function of the free stream plus the sheet
is constant, psi0, at each node (Kuethe and Chow 1998, Foundations of Aerodynamics,
sec. 5.10, stream-function form as in Katz and Plotkin 2001, Low-Speed Aerodynamics, sec. 11.4).
At a trailing edge of finite angle the potential flow stagnates, so the Kutta condition is gamma = 0
at the trailing-edge node on both surfaces.  The influence integrals of ln r over a panel, with
weight 1 and with the distance along the panel, are exact.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray


def _log_integrals(x0: NDArray[np.float64], y0: NDArray[np.float64],
                   length: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """int_0^L ln r dxi and int_0^L xi ln r dxi, r^2 = (x0 - xi)^2 + y0^2 (panel coordinates)."""

    def anti(u: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        q = u * u + y0 * y0
        with np.errstate(divide="ignore", invalid="ignore"):
            atan = np.where(np.abs(y0) > 1e-300, y0 * np.arctan(u / y0), 0.0)
            log_q = np.where(q > 0.0, np.log(q), 0.0)  # u ln q and q ln q -> 0 at q = 0
        f0 = 0.5 * (u * log_q - 2.0 * u + 2.0 * atan)  # int 1/2 ln q du
        f1 = 0.25 * (q * log_q - q)  # int u/2 ln q du
        return f0, f1

    a0, a1 = anti(-x0)
    b0, b1 = anti(length - x0)
    i0 = b0 - a0
    return i0, (b1 - a1) + x0 * i0


def lift_coefficient(nodes: NDArray[np.complex128], alpha: float) -> float:
    """Steady lift coefficient of a closed section with a sharp trailing edge of finite angle.

    Parameters
    ----------
    nodes : ndarray of complex, shape (N + 1,)
        Panel end points [m], from the trailing edge along the lower surface round the nose to the
        trailing edge again (``nodes[0] == nodes[-1]``), chord along +x from the leading edge,
        free stream along +x turned by ``alpha``.
    alpha : float
        Angle of attack [rad].

    Returns
    -------
    float
        C_L = L / (rho U^2 c / 2), c the x-extent of the nodes.
    """
    a, b = nodes[:-1], nodes[1:]
    n = a.size
    length = np.abs(b - a)
    tangent = (b - a) / length
    points = a  # collocation at the nodes (at midpoints a saw-tooth gamma is a null mode)
    local = (points[:, None] - a[None, :]) / tangent[None, :]
    i0, i1 = _log_integrals(local.real, local.imag, length[None, :])
    # psi of panel j at point i: -(1/2 pi) [g_j (I0 - I1/L) + g_{j+1} I1/L]
    lead = -(i0 - i1 / length) / (2.0 * np.pi)
    trail = -(i1 / length) / (2.0 * np.pi)
    influence = np.zeros((n, n + 1))
    influence[:, :-1] += lead
    influence[:, 1:] += trail
    # unknowns gamma_1 .. gamma_{N-1} (gamma_0 = gamma_N = 0: Kutta) and psi0
    matrix = np.column_stack([influence[:, 1:-1], -np.ones(n)])
    free = points.imag * np.cos(alpha) - points.real * np.sin(alpha)  # U = 1
    solution = np.linalg.solve(matrix, -free)
    gamma = np.concatenate(([0.0], solution[:-1], [0.0]))
    circulation = float(np.sum(0.5 * (gamma[:-1] + gamma[1:]) * length))  # counter-clockwise
    chord = float(nodes.real.max() - nodes.real.min())
    return -2.0 * circulation / chord


def cosine_nodes(half_thickness: object, n_panels: int) -> NDArray[np.complex128]:
    """Nodes of a symmetric section, chord 1, clustered at both edges (cosine spacing).

    ``half_thickness(x)`` gives y_t / c at ``x`` from the leading edge; ``n_panels`` is even.
    """
    beta = np.linspace(0.0, np.pi, n_panels // 2 + 1)
    x = 0.5 * (1.0 + np.cos(beta))  # 1 (trailing edge) -> 0 (leading edge)
    y = np.asarray(half_thickness(x))  # type: ignore[operator]
    lower = x - 1j * y
    upper = x[::-1] + 1j * y[::-1]
    return np.concatenate([lower, upper[1:]]).astype(np.complex128)
