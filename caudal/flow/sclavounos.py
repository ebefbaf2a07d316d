"""Sclavounos' (1987) downwash kernel of the oscillating lifting line.

The planar wake's kernel (3-D wake less its 2-D inner limit) of the frequency-domain unsteady
lifting line of :mod:`caudal.flow.linear_span`, with its function ``P(u)`` and the composite
Gauss-Legendre rules they are evaluated with. Source: P. D. Sclavounos, *An unsteady
lifting-line theory*, J. Eng. Math. 21 (1987) 201-226.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import special

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

__all__ = ["sclavounos_kernel", "sclavounos_p"]


@lru_cache(maxsize=16)
def _leggauss(order: int) -> tuple[FloatArray, FloatArray]:
    """Gauss-Legendre nodes and weights on ``[-1, 1]`` (cached)."""
    x, w = np.polynomial.legendre.leggauss(order)
    return np.asarray(x, dtype=float), np.asarray(w, dtype=float)


def _gauss_panels(edges: FloatArray, order: int) -> tuple[FloatArray, FloatArray]:
    """Composite Gauss-Legendre nodes and weights on the panels between ``edges``."""
    x, w = _leggauss(order)
    lo, hi = edges[:-1, None], edges[1:, None]
    nodes = 0.5 * (hi - lo) * x[None, :] + 0.5 * (hi + lo)
    weights = 0.5 * (hi - lo) * w[None, :]
    return nodes.ravel(), weights.ravel()


_PSI_NODES, _PSI_WEIGHTS = _gauss_panels(np.array([0, 0.25, 0.5, 1, 2, 4, 8, 16, 32, 48.0]), 24)
_PHI_NODES, _PHI_WEIGHTS = _gauss_panels(
    np.array([0, 1e-3, 4e-3, 0.015, 0.05, 0.15, 0.4, 0.9, np.pi / 2]), 24
)


def sclavounos_p(u: ArrayLike) -> ComplexArray:
    """Sclavounos' function ``P(u)`` (1987, eq. 3.21), ``u >= 0``.

    ``P(u) = int_1^inf exp(-u t) (sqrt(t^2 - 1) - t) / t dt
    + i int_0^1 exp(-u t) (sqrt(1 - t^2) - 1) / t dt``,
    evaluated with ``t = cosh(psi)`` and ``t = sin(phi)``, which make both integrands smooth:
    ``-int_0^inf exp(-u cosh psi - psi) tanh(psi) dpsi`` and
    ``-int_0^{pi/2} exp(-u sin phi) tan(phi/2) cos(phi) dphi``.

    Parameters
    ----------
    u : array_like
        ``nu |y|`` with ``nu = w / U`` (dimensionless, >= 0).

    Returns
    -------
    ndarray of complex
        ``P(u)`` (dimensionless); ``P(0) = 1 - pi/2 + i (ln 2 - 1)``.
    """
    uu = np.asarray(u, dtype=float)[..., None]
    psi, phi = _PSI_NODES, _PHI_NODES
    real = -np.exp(-uu * np.cosh(psi) - psi) * np.tanh(psi) @ _PSI_WEIGHTS
    imag = -np.exp(-uu * np.sin(phi)) * (np.tan(0.5 * phi) * np.cos(phi)) @ _PHI_WEIGHTS
    return np.asarray(real + 1j * imag, dtype=complex)


def sclavounos_kernel(y: ArrayLike, nu: float) -> ComplexArray:
    """Downwash kernel of the oscillating lifting line, 3-D wake minus its 2-D inner limit.

    ``K(y) = sgn(y) [exp(-nu |y|) / |y| - i nu E1(nu |y|) + nu P(nu |y|)]``, which is twice the
    kernel ``K`` printed by Sclavounos (1987, section 3); the downwash (positive down) at the
    lifting line is ``w(y) = 1 / (4 pi) int Gamma'(eta) K(y - eta) d eta`` and reduces to
    Prandtl's ``1 / (y - eta)`` as ``nu -> 0``.

    Parameters
    ----------
    y : array_like
        Spanwise separation ``y - eta`` (length, same unit as ``1 / nu``; nonzero).
    nu : float
        ``w / U`` (1/length, > 0).

    Returns
    -------
    ndarray of complex
        ``K`` (1/length).
    """
    yy = np.asarray(y, dtype=float)
    u = nu * np.abs(yy)
    inner = np.exp(-u) / np.abs(yy) - 1j * nu * special.exp1(u) + nu * sclavounos_p(u)
    return np.asarray(np.sign(yy) * inner, dtype=complex)


def _kernel_remainder(y: FloatArray, nu: float) -> ComplexArray:
    """``K(y) - 1 / y``: bounded but for an odd ``log|y|`` term (1/length); 0 at ``y = 0``."""
    a = np.abs(y)
    safe = np.where(a > 0.0, a, 1.0)
    u = nu * safe
    inner = np.expm1(-u) / safe - 1j * nu * special.exp1(u) + nu * sclavounos_p(u)
    return np.asarray(np.where(a > 0.0, np.sign(y) * inner, 0.0), dtype=complex)
