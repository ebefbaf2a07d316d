"""2-D unsteady thin-aerofoil theory (Theodorsen): the 2-D limit of the linear fin references.

Theodorsen's function, the bound circulation's ratio to its quasi-steady value and the lift of a
flat plate heaving or pitching harmonically, in the conventions of
:mod:`caudal.flow.linear_span` (motions ``Re[... exp(i w t)]``, semichord reduced frequency
``k = w b / U``, lift and heave positive up, pitch positive nose up). Written from the equations
(numpy and scipy only).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import special

Oscillation = Literal["heave", "pitch"]
ComplexArray = NDArray[np.complex128]

__all__ = ["Oscillation", "circulation_ratio", "theodorsen", "theodorsen_lift"]


def theodorsen(k: ArrayLike) -> ComplexArray:
    """Theodorsen's function ``C(k) = H1(k) / (H1(k) + i H0(k))``, Hankel functions of 2nd kind.

    Parameters
    ----------
    k : array_like
        Semichord reduced frequency ``w b / U`` (dimensionless, > 0).

    Returns
    -------
    ndarray of complex
        ``C(k)`` (dimensionless), for the ``exp(i w t)`` convention.
    """
    kk = np.asarray(k, dtype=float)
    h0 = special.hankel2(0, kk)
    h1 = special.hankel2(1, kk)
    return np.asarray(h1 / (h1 + 1j * h0), dtype=complex)


def circulation_ratio(k: ArrayLike) -> ComplexArray:
    """Ratio of the total bound circulation to the quasi-steady circulation of a 2-D plate.

    ``B(k) = 2 i exp(-i k) / (pi k [H1(k) + i H0(k)])`` (Hankel functions of the 2nd kind),
    from the Kutta condition with the wake ``gamma_w ~ exp(-i k x / b)`` (Theodorsen, von
    Karman and Sears). ``Gamma_b = B(k) Gamma_qs``, ``Gamma_qs = 2 pi b U alpha_3/4``;
    ``B -> 1`` as ``k -> 0``.

    Parameters
    ----------
    k : array_like
        Semichord reduced frequency ``w b / U`` (dimensionless, > 0).

    Returns
    -------
    ndarray of complex
        ``B(k)`` (dimensionless).
    """
    kk = np.asarray(k, dtype=float)
    den = np.pi * kk * (special.hankel2(1, kk) + 1j * special.hankel2(0, kk))
    return np.asarray(2j * np.exp(-1j * kk) / den, dtype=complex)


def _heave_cl(k: ArrayLike) -> ComplexArray:
    """2-D lift coefficient per unit ``h0 / b``, heave up: ``pi k^2 - 2 pi i k C(k)``."""
    kk = np.asarray(k, dtype=float)
    return np.asarray(np.pi * kk**2 - 2j * np.pi * kk * theodorsen(kk), dtype=complex)


def _pitch_cl(k: ArrayLike, a: float) -> ComplexArray:
    """2-D lift coefficient per radian of a plate pitching about ``x = a b`` from mid-chord.

    ``pi (i k + a k^2) + 2 pi C(k) [1 + i k (1/2 - a)]`` (nose up positive).
    """
    kk = np.asarray(k, dtype=float)
    circ = 2.0 * np.pi * theodorsen(kk) * (1.0 + 1j * kk * (0.5 - a))
    return np.asarray(np.pi * (1j * kk + a * kk**2) + circ, dtype=complex)


def theodorsen_lift(k: ArrayLike, motion: Oscillation, pitch_axis: float = 0.25) -> ComplexArray:
    """Theodorsen's 2-D lift coefficient of a flat plate in harmonic heave or pitch.

    Parameters
    ----------
    k : array_like
        Semichord reduced frequency ``w b / U`` (dimensionless, > 0).
    motion : {"heave", "pitch"}
        ``"heave"`` returns ``C_l / (h0 / b)``; ``"pitch"`` returns ``C_l / alpha0`` (1/rad).
    pitch_axis : float
        Pitch axis ``x_p / c`` from the leading edge (dimensionless).

    Returns
    -------
    ndarray of complex
        Lift coefficient amplitude, ``C_l = L' / (rho U^2 b)``.
    """
    if motion == "heave":
        return _heave_cl(k)
    if motion == "pitch":
        return _pitch_cl(k, 2.0 * pitch_axis - 1.0)
    raise ValueError(f"unknown motion {motion!r}")
