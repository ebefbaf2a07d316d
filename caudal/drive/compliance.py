"""Constant spring compliance: first-harmonic optimum (Eqs. 29-36) and full-signal checks.

Written for the lateral joint as in the paper (h, F_a, C_l); the rotational joint uses the same
formulas with theta, M_a and C_r ("the same procedure", Section 3). Phases are leads relative
to the joint's own displacement ``h = h0 cos(w t)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize_scalar

from caudal.drive.energy import interval_works, min_positive_affine

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class FirstHarmonicPower:
    """Coefficients of the first-harmonic actuator power, ``P = P0 + P1 cos 2wt + P2 sin 2wt``.

    Attributes
    ----------
    mean : float
        P0 [W/m] (Eq. 30), independent of the compliance.
    x11, y11 : float
        Compliance-free parts of P1 and P2 [W/m] (Eqs. 31-32).
    x12, y12 : float
        Coefficients of the compliance in P1 and P2 [W/m per unit compliance] (Eqs. 31-32).
    """

    mean: float
    x11: float
    x12: float
    y11: float
    y12: float

    @property
    def compliance_opt(self) -> float:
        """Compliance minimising P3, ``-(x11 x12 + y11 y12) / (x12^2 + y12^2)`` (Eq. 36)."""
        return -(self.x11 * self.x12 + self.y11 * self.y12) / (self.x12**2 + self.y12**2)

    def oscillation(self, compliance: float) -> tuple[float, float]:
        """Amplitude P3 >= 0 [W/m] and phase lead phi_al [rad] of the 2w power (Eqs. 33-34).

        Notes
        -----
        ``P1 + i P2`` gives ``P3 = hypot(P1, P2)`` and ``phi_al = atan2(-P2, P1)``, the
        quadrant-correct forms of Eqs. 33-34 (the paper's ``P1 / cos(phi_al)`` with a plain
        arctangent can return a negative amplitude).
        """
        p1 = self.x11 + compliance * self.x12  # Eq. (31)
        p2 = self.y11 + compliance * self.y12  # Eq. (32)
        return float(np.hypot(p1, p2)), float(np.arctan2(-p2, p1))  # Eqs. (33)-(34)


def first_harmonic_power(
    h0: float,
    omega: float,
    fi0: float,
    phi1: float,
    y1: float = 0.0,
    phi_y1: float = 0.0,
) -> FirstHarmonicPower:
    """Eqs. 30-32 for ``h = h0 cos wt``, ``F_i = Fi0 cos(wt + phi1)``, ``Y = Y1 cos(wt + phiY1)``.

    Parameters
    ----------
    h0 : float
        Displacement amplitude [m] (or theta amplitude [rad]).
    omega : float
        Angular frequency w [rad/s].
    fi0, phi1 : float
        Amplitude [N/m] and phase lead [rad] of the inertial load F_i (Eq. 24). Pass the
        actuator load F_a here with ``y1 = 0`` when only F_a is known.
    y1, phi_y1 : float, optional
        Amplitude [N/m] and phase lead [rad] of the first harmonic of Y (Eq. 26).

    Returns
    -------
    FirstHarmonicPower
    """
    hw = h0 * omega
    p0 = 0.5 * hw * (fi0 * np.sin(phi1) - y1 * np.sin(phi_y1))  # Eq. (30)
    x11 = 0.5 * (y1 * hw * np.sin(phi_y1) - fi0 * hw * np.sin(phi1))  # Eq. (31)
    x12 = omega * (
        -0.5 * fi0**2 * np.sin(2 * phi1)
        + y1 * fi0 * np.sin(phi1 + phi_y1)
        - 0.5 * y1**2 * np.sin(2 * phi_y1)
    )
    y11 = 0.5 * (y1 * hw * np.cos(phi_y1) - fi0 * hw * np.cos(phi1))  # Eq. (32)
    y12 = omega * (
        -0.5 * fi0**2 * np.cos(2 * phi1)
        + y1 * fi0 * np.cos(phi1 + phi_y1)
        - 0.5 * y1**2 * np.cos(2 * phi_y1)
    )
    return FirstHarmonicPower(float(p0), float(x11), float(x12), float(y11), float(y12))


def spectral_derivative(values: FloatArray, period: float) -> FloatArray:
    """d/dt of a periodic signal sampled at n uniform points of one period (Nyquist dropped).

    Parameters
    ----------
    values : ndarray, shape (n,)
        Samples at ``t_0 + j T / n``, j = 0 ... n-1 (endpoint excluded).
    period : float
        T [s].

    Returns
    -------
    ndarray, shape (n,)
        The derivative [unit/s]; exact for a signal band-limited below the Nyquist frequency.
    """
    n = values.size
    wavenumber = 2.0 * np.pi * np.fft.rfftfreq(n, d=period / n)
    spectrum = np.fft.rfft(values) * 1j * wavenumber
    if n % 2 == 0:
        spectrum[-1] = 0.0
    return np.fft.irfft(spectrum, n)


def direct_p3_compliance(
    displacement: ArrayLike, load: ArrayLike, period: float, guess: float
) -> float:
    """Compliance minimising the 2w amplitude of the full actuator power (cross-check of Eq. 36).

    Parameters
    ----------
    displacement : array_like, shape (n,)
        Displacement at n uniform times over one period, endpoint excluded [m or rad].
    load : array_like, shape (n,)
        Actuator load at the same times [N/m or N m/m].
    period : float
        Period T [s].
    guess : float
        Starting compliance for the search, e.g. the Eq. 36 value [m/(N/m) or rad/(N m/m)].

    Returns
    -------
    float
        The minimiser [m/(N/m) or rad/(N m/m)].

    Notes
    -----
    The power ``P = F (x' + C F')`` (Eq. 29) is built from the full signals (spectral
    derivatives), and the amplitude of its component at 2w is minimised numerically (Brent).
    P3 is the quantity of Eq. 35 and is smooth (quadratic) in C, so the minimiser is found to
    round-off; the negative work, by contrast, is flat (cubic) at the optimum. For a single-
    harmonic load this reproduces Eq. 36 exactly; with higher harmonics it includes their
    products that land on 2w.
    """
    x, f = np.asarray(displacement, float), np.asarray(load, float)
    x_rate, f_rate = spectral_derivative(x, period), spectral_derivative(f, period)
    kernel = np.exp(-2j * 2.0 * np.pi * np.arange(x.size) / x.size)

    def p3_squared(compliance: float) -> float:
        power = f * (x_rate + compliance * f_rate)  # Eq. (29)
        return float(abs(2.0 * np.mean(power * kernel)) ** 2)

    scale = max(abs(guess), float(np.ptp(x) / max(np.ptp(f), 1e-300)))
    result = minimize_scalar(p3_squared, bracket=(guess - scale, guess + scale), tol=1e-12)
    return float(result.x)


def best_constant_compliance(
    displacement: ArrayLike,
    load: ArrayLike,
    *,
    lower: float = 0.0,
    upper: float = np.inf,
    prefer: float = 0.0,
) -> float:
    """Constant compliance in [lower, upper] with the least positive actuator work per cycle.

    Parameters
    ----------
    displacement : array_like, shape (n+1,)
        Displacement on a closed cycle grid [m or rad].
    load : array_like, shape (n+1,)
        Actuator load on the same grid [N/m or N m/m].
    lower, upper : float, optional
        Bounds on the compliance [m/(N/m) or rad/(N m/m)]; ``upper`` may be inf.
    prefer : float, optional
        Among equally good springs, the one closest to this value is returned (pass the Eq. 36
        value).

    Returns
    -------
    float
        The best feasible constant compliance.

    Notes
    -----
    With d = C F the interval works are affine in C, ``W_j = a_j + C b_j``, so the positive work
    ``sum max(W_j, 0)`` is convex and piecewise linear in C: its global minimum over the
    interval lies at a bound or a breakpoint ``-a_j / b_j``, all of which are evaluated.
    The net work does not depend on C, so this also minimises the negative work.
    """
    x, f = np.asarray(displacement, float), np.asarray(load, float)
    a, _ = interval_works(x, f, np.zeros_like(f))
    b, _ = interval_works(np.zeros_like(x), f, f)
    return min_positive_affine(a, b, lower, upper, prefer)
