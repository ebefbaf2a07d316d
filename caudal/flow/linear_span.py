"""Classical linear theory of a finite, straight, symmetric wing: the references of the fin model.

Two references, independent of caudal's time-domain lifting line
(:mod:`caudal.flow.lifting_line`), written from the equations (numpy and scipy only):

* :func:`glauert_lift_slope`: Prandtl's steady lifting-line equation solved with Glauert's
  Fourier series (symmetric terms, collocation in ``theta``).
* :func:`ullt_lift`: Sclavounos' (1987) frequency-domain unsteady lifting-line theory for a
  wing heaving or pitching harmonically, with the 2-D limit (:func:`theodorsen_lift`).

Conventions (all functions)
---------------------------
* Free stream ``U`` along +x, lift and heave positive up (+z), pitch positive nose up.
* Motions are ``Re[h0 exp(i w t)]`` and ``Re[alpha0 exp(i w t)]``; every complex amplitude
  returned multiplies ``exp(i w t)``, so ``angle(C_L)`` is the phase by which the lift *leads*
  the motion.
* Reduced frequency ``k = w c_ref / (2 U)`` (semichord convention) with ``c_ref = S / span`` the
  mean geometric chord (the chord itself for a rectangular wing).
* Heave lift is returned as ``C_L / (h0 / b_ref)`` with ``b_ref = c_ref / 2``; pitch lift as
  ``C_L / alpha0`` (``alpha0`` in radians), ``C_L = L / (rho U^2 S / 2)``.
* The pitch axis is given as ``x_p / c`` measured from the leading edge (0 leading edge, 0.25
  quarter chord, 0.5 mid-chord); Theodorsen's ``a = 2 x_p / c - 1``.

Lengths are made dimensionless with the semispan ``s`` and velocities with ``U`` inside the
solver; the results above are dimensionless.

Sources: H. Glauert, *The Elements of Aerofoil and Airscrew Theory* (1926), ch. XI, and J. D.
Anderson, *Fundamentals of Aerodynamics*, sec. 5.3 (the general lifting-line solution);
P. D. Sclavounos, *An unsteady lifting-line theory*, J. Eng. Math. 21 (1987) 201-226, whose
kernel is re-derived here from the planar wake's vorticity (3-D wake less its 2-D inner limit)
and matches the closed form to 1e-8; H. J. A. Bird and K. Ramesh, Theor. Comput. Fluid Dyn. 35
(2021) 609-631, for the added-mass variant. Sclavounos' printed curves (his Figs. 5-8, as read
from the figures) differ from this implementation of his equations at high frequency (about 15
% in amplitude at ``w s / U = 2`` for AR 4), as Bird's own re-implementation also finds; the
reason is not known (docs/theory.md, section 10).

The 2-D theory is in :mod:`caudal.flow.theodorsen`, Sclavounos' kernel in
:mod:`caudal.flow.sclavounos`; both are re-exported here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from caudal.flow.sclavounos import _kernel_remainder, _leggauss, sclavounos_kernel, sclavounos_p
from caudal.flow.theodorsen import (
    Oscillation,
    _pitch_cl,
    circulation_ratio,
    theodorsen,
    theodorsen_lift,
)

Shape = Literal["rectangular", "elliptic", "tapered"]
"""Planform shapes (:data:`caudal.flow.planform.PLANFORMS`)."""
AddedMass = Literal["strip", "corrected"]
FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

__all__ = [
    "SteadyLiftingLine",
    "UnsteadyLiftingLine",
    "chord_shape",
    "circulation_ratio",
    "glauert_lift_slope",
    "sclavounos_kernel",
    "sclavounos_p",
    "theodorsen",
    "theodorsen_lift",
    "ullt_lift",
]


# --------------------------------------------------------------------------------------------
# Shape
# --------------------------------------------------------------------------------------------


def chord_shape(
    eta: ArrayLike, planform: Shape = "rectangular", taper: float = 1.0
) -> FloatArray:
    """Chord distribution normalised by the root chord.

    Parameters
    ----------
    eta : array_like
        Spanwise station ``y / s`` in ``[-1, 1]`` (dimensionless).
    planform : {"rectangular", "elliptic", "tapered"}
        Shape shape; ``"tapered"`` is straight-tapered with tip/root chord ``taper``.
    taper : float
        Tip-to-root chord ratio for ``"tapered"`` (dimensionless, ``0 < taper``); ignored
        otherwise.

    Returns
    -------
    ndarray
        ``c(y) / c_root`` (dimensionless).
    """
    e = np.abs(np.asarray(eta, dtype=float))
    if planform == "rectangular":
        return np.asarray(np.ones_like(e), dtype=float)
    if planform == "elliptic":
        return np.asarray(np.sqrt(np.clip(1.0 - e * e, 0.0, None)), dtype=float)
    if planform == "tapered":
        if taper <= 0.0:
            raise ValueError("taper must be positive")
        return np.asarray(1.0 - (1.0 - taper) * e, dtype=float)
    raise ValueError(f"unknown planform {planform!r}")


def _shape_mean(planform: Shape, taper: float) -> float:
    """Mean of :func:`chord_shape` over ``eta`` in ``[0, 1]`` (dimensionless)."""
    if planform == "rectangular":
        return 1.0
    if planform == "elliptic":
        return np.pi / 4.0
    if planform == "tapered":
        return 0.5 * (1.0 + taper)
    raise ValueError(f"unknown planform {planform!r}")


def _root_chord(aspect_ratio: float, planform: Shape, taper: float) -> float:
    """Root chord over semispan, ``c_root / s``, for the given aspect ratio (dimensionless).

    With ``S = 2 s c_root m`` (``m`` the mean chord shape) and ``AR = (2 s)^2 / S``.
    """
    if aspect_ratio <= 0.0:
        raise ValueError("aspect_ratio must be positive")
    return 2.0 / (aspect_ratio * _shape_mean(planform, taper))


# --------------------------------------------------------------------------------------------
# Steady lifting line (Prandtl, Glauert)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SteadyLiftingLine:
    """Solution of Prandtl's lifting-line equation for a unit angle of attack.

    Attributes
    ----------
    aspect_ratio : float
        ``AR = span^2 / S`` (dimensionless).
    a0 : float
        Section lift slope (1/rad).
    lift_slope : float
        Wing lift slope ``dC_L/dalpha = pi AR A_1`` (1/rad).
    delta : float
        Induced-drag factor ``sum_{n>=3} n (A_n / A_1)^2``; ``C_Di = C_L^2 (1 + delta) / (pi AR)``.
    span_efficiency : float
        ``e = 1 / (1 + delta)``.
    tau : float
        Glauert's lift-slope factor, ``dC_L/dalpha = a0 / (1 + a0 (1 + tau) / (pi AR))``.
    n : ndarray of int
        Odd harmonic numbers ``1, 3, 5, ...``.
    coefficients : ndarray
        ``A_n`` per radian, ``Gamma = 2 span U sum A_n sin(n theta)``, ``y = s cos(theta)``.
    """

    aspect_ratio: float
    a0: float
    lift_slope: float
    delta: float
    span_efficiency: float
    tau: float
    n: NDArray[np.int64]
    coefficients: FloatArray

    def circulation(self, eta: ArrayLike) -> FloatArray:
        """Spanwise circulation ``Gamma / (U span alpha)`` at ``eta = y / s`` (dimensionless)."""
        theta = np.arccos(np.clip(np.asarray(eta, dtype=float), -1.0, 1.0))
        return np.asarray(2.0 * np.sin(np.multiply.outer(theta, self.n)) @ self.coefficients)


def _collocation(n_terms: int) -> FloatArray:
    """Collocation angles ``theta_i = i pi / (2 N)``, ``i = 1..N`` on the half span (rad)."""
    if n_terms < 1:
        raise ValueError("n_terms must be at least 1")
    return np.arange(1, n_terms + 1) * np.pi / (2.0 * n_terms)


def glauert_lift_slope(
    aspect_ratio: float,
    a0: float = 2.0 * np.pi,
    planform: Shape = "rectangular",
    taper: float = 1.0,
    n_terms: int = 80,
) -> SteadyLiftingLine:
    """Wing lift slope and circulation from Prandtl's lifting-line equation (Glauert's method).

    Solves, at ``theta_i = i pi / (2N)``, for the odd coefficients ``A_n`` of
    ``Gamma = 2 span U sum A_n sin(n theta)``::

        sum_n A_n sin(n theta) [4 span / (a0 c(theta)) + n / sin(theta)] = alpha,  alpha = 1 rad.

    Parameters
    ----------
    aspect_ratio : float
        ``AR = span^2 / S`` (dimensionless).
    a0 : float
        Section lift slope (1/rad).
    planform : {"rectangular", "elliptic", "tapered"}
        Shape shape, untwisted.
    taper : float
        Tip/root chord ratio for ``"tapered"`` (dimensionless).
    n_terms : int
        Number of odd Fourier terms (= collocation stations on the half span).

    Returns
    -------
    SteadyLiftingLine
        Lift slope (1/rad), ``delta``, ``e``, ``tau`` and the circulation.
    """
    theta = _collocation(n_terms)
    n = 2 * np.arange(n_terms) + 1
    chord = _root_chord(aspect_ratio, planform, taper) * chord_shape(np.cos(theta), planform, taper)
    sin_nt = np.sin(np.outer(theta, n))
    matrix = sin_nt * (8.0 / (a0 * chord)[:, None] + n[None, :] / np.sin(theta)[:, None])
    coeffs = np.linalg.solve(matrix, np.ones(n_terms))
    slope = float(np.pi * aspect_ratio * coeffs[0])
    delta = float(np.sum(n[1:] * (coeffs[1:] / coeffs[0]) ** 2))
    tau = float((a0 / slope - 1.0) * np.pi * aspect_ratio / a0 - 1.0)
    return SteadyLiftingLine(
        aspect_ratio=aspect_ratio,
        a0=a0,
        lift_slope=slope,
        delta=delta,
        span_efficiency=1.0 / (1.0 + delta),
        tau=tau,
        n=n,
        coefficients=coeffs,
    )


# --------------------------------------------------------------------------------------------
# Unsteady lifting line (Sclavounos 1987)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class UnsteadyLiftingLine:
    """Harmonic unsteady lifting-line solution (Sclavounos 1987) for one motion and frequency.

    Attributes
    ----------
    k : float
        Reduced frequency ``w c_ref / (2 U)`` (dimensionless).
    aspect_ratio : float
        ``span^2 / S`` (dimensionless).
    motion : str
        ``"heave"`` or ``"pitch"``.
    lift : complex
        ``C_L / (h0 / b_ref)`` for heave, ``C_L / alpha0`` (1/rad) for pitch.
    strip_lift : complex
        The same with the 3-D correction switched off (strip theory, Theodorsen per section).
    n : ndarray of int
        Odd harmonic numbers of the circulation series.
    coefficients : ndarray of complex
        ``Gamma / (U s) = sum G_n sin(n theta)`` per unit ``h0 / s`` (heave) or per radian
        (pitch).
    """

    k: float
    aspect_ratio: float
    motion: str
    lift: complex
    strip_lift: complex
    n: NDArray[np.int64]
    coefficients: ComplexArray

    @property
    def amplitude(self) -> float:
        """``|lift|`` (dimensionless, 1/rad for pitch)."""
        return abs(self.lift)

    @property
    def phase_deg(self) -> float:
        """Phase by which the lift leads the motion, in degrees, in ``(-180, 180]``."""
        return float(np.degrees(np.angle(self.lift)))

    def circulation(self, eta: ArrayLike) -> ComplexArray:
        """Bound circulation ``Gamma / (U s)`` at ``eta = y / s`` per unit motion amplitude."""
        theta = np.arccos(np.clip(np.asarray(eta, dtype=float), -1.0, 1.0))
        return np.asarray(np.sin(np.multiply.outer(theta, self.n)) @ self.coefficients)


def _graded_nodes(
    lo: float, hi: float, order: int, power: int = 3
) -> tuple[FloatArray, FloatArray]:
    """Gauss nodes on ``[lo, hi]`` clustered at ``hi`` as ``hi - (hi - lo) t^power``."""
    x, w = _leggauss(order)
    t = 0.5 * (x + 1.0)
    nodes = hi - (hi - lo) * t**power
    weights = 0.5 * w * (hi - lo) * power * t ** (power - 1)
    return nodes, weights


def _downwash_operator(
    theta: FloatArray, n: NDArray[np.int64], nu: float, order: int
) -> ComplexArray:
    """``D[i, j] = int_{-s}^{s} d/deta sin(n_j phi) K(y_i - eta) d eta`` with ``s = 1``.

    Prandtl's part (``1 / y``) is Glauert's integral, ``pi n sin(n theta) / sin(theta)``; the
    remainder ``K - 1/y`` (odd log singularity and a jump at ``eta = y``) is integrated in
    ``phi`` (``eta = cos(phi)``) on ``[0, theta]`` and ``[theta, pi]`` with nodes graded
    towards ``phi = theta``.
    """
    out = np.empty((theta.size, n.size), dtype=complex)
    for i, th in enumerate(theta):
        p1, w1 = _graded_nodes(0.0, th, order)
        p2, w2 = _graded_nodes(np.pi, th, order)
        phi = np.concatenate([p1, p2])
        wts = np.concatenate([w1, -w2])
        sep = 2.0 * np.sin(0.5 * (phi + th)) * np.sin(0.5 * (phi - th))  # cos(th) - cos(phi)
        rem = _kernel_remainder(sep, nu)
        integral = (wts * rem) @ (n[None, :] * np.cos(np.outer(phi, n)))
        out[i] = np.pi * n * np.sin(n * th) / np.sin(th) - integral
    return out


def _span_quadrature(order: int) -> tuple[FloatArray, FloatArray]:
    """Gauss nodes in ``theta`` on ``(0, pi/2)`` and weights for ``int_0^1 f d eta``."""
    x, w = _leggauss(order)
    theta = 0.25 * np.pi * (x + 1.0)
    return theta, 0.25 * np.pi * w * np.sin(theta)


def ullt_lift(
    k: float,
    aspect_ratio: float,
    motion: Oscillation,
    pitch_axis: float = 0.25,
    planform: Shape = "rectangular",
    taper: float = 1.0,
    n_terms: int = 24,
    quad_order: int = 96,
    added_mass: AddedMass = "strip",
) -> UnsteadyLiftingLine:
    """Lift of a wing in harmonic heave or pitch by Sclavounos' unsteady lifting-line theory.

    Inner problem: each section is a 2-D plate (Theodorsen) seeing its own motion plus a
    uniform downwash ``w(y)``; that downwash is equivalent to a heave ``h_w = w / (i w)``, so
    the bound circulation is ``Gamma = Gamma_m + d_h h_w`` with ``Gamma_m`` the 2-D bound
    circulation of the motion and ``d_h = -2 pi i w b B(k)`` that of a unit heave
    (:func:`circulation_ratio`). Outer problem: ``w = 1/(4 pi) int Gamma' K d eta`` with the
    kernel of :func:`sclavounos_kernel`. Together::

        Gamma(y) + b(y) B(k(y)) / 2 * int Gamma'(eta) K(y - eta) d eta = Gamma_m(y),

    solved with ``Gamma = U s sum G_n sin(n theta)`` (odd ``n``) collocated at
    ``theta_i = i pi / (2N)``.

    Lift: the circulatory part of each section is Theodorsen's for the motion plus ``h_w``;
    the added-mass part is the strip value of the motion alone (``added_mass="strip"``, as in
    Sclavounos' lift formula for a wing whose 3-D added mass is taken as the strip value) or
    also includes ``h_w`` (``"corrected"``, the variant of Bird and Ramesh 2021).

    Parameters
    ----------
    k : float
        Reduced frequency ``w c_ref / (2 U)``, ``c_ref = S / span`` (dimensionless, > 0).
    aspect_ratio : float
        ``span^2 / S`` (dimensionless).
    motion : {"heave", "pitch"}
        Rigid heave (``h0`` uniform along the span) or pitch (``alpha0`` uniform).
    pitch_axis : float
        Pitch axis ``x_p / c`` from the leading edge of each section (dimensionless).
    planform : {"rectangular", "elliptic", "tapered"}
        Shape shape.
    taper : float
        Tip/root chord ratio for ``"tapered"`` (dimensionless).
    n_terms : int
        Number of odd Fourier terms (= collocation stations on the half span).
    quad_order : int
        Gauss order on each side of the singular point in the downwash integrals.
    added_mass : {"strip", "corrected"}
        Treatment of the added-mass lift (see above).

    Returns
    -------
    UnsteadyLiftingLine
        ``lift`` is ``C_L / (h0 / b_ref)`` (heave) or ``C_L / alpha0`` (pitch, 1/rad).
    """
    if k <= 0.0:
        raise ValueError("k must be positive (use glauert_lift_slope for steady flow)")
    if motion not in ("heave", "pitch"):
        raise ValueError(f"unknown motion {motion!r}")
    c_root = _root_chord(aspect_ratio, planform, taper)
    c_ref = _shape_mean(planform, taper) * c_root  # S / span, over s
    nu = 2.0 * k / c_ref
    n = 2 * np.arange(n_terms) + 1
    theta = _collocation(n_terms)
    coeffs = _solve_circulation(
        theta, n, nu, c_root, motion, pitch_axis, planform, taper, quad_order
    )
    lift, strip = _wing_lift(
        coeffs, n, nu, c_root, c_ref, motion, pitch_axis, planform, taper, added_mass
    )
    return UnsteadyLiftingLine(
        k=k,
        aspect_ratio=aspect_ratio,
        motion=motion,
        lift=lift,
        strip_lift=strip,
        n=n,
        coefficients=coeffs,
    )


def _section_terms(
    b: FloatArray, nu: float, motion: str, pitch_axis: float
) -> tuple[ComplexArray, ComplexArray]:
    """2-D bound circulation of the motion and of a unit heave, ``(Gamma_m, d_h) / (U s)``.

    Heave amplitude is ``h0 = s`` (so ``Gamma_m = d_h``); pitch amplitude is 1 rad.
    ``Gamma_qs = 2 pi b (-i w h0)`` (heave) or ``2 pi b (1 + i k (1/2 - a))`` (pitch).
    """
    kk = nu * b
    ratio = circulation_ratio(kk)
    d_h = ratio * 2.0 * np.pi * b * (-1j * nu)
    if motion == "heave":
        return d_h, d_h
    a = 2.0 * pitch_axis - 1.0
    return ratio * 2.0 * np.pi * b * (1.0 + 1j * kk * (0.5 - a)), d_h


def _solve_circulation(
    theta: FloatArray,
    n: NDArray[np.int64],
    nu: float,
    c_root: float,
    motion: str,
    pitch_axis: float,
    planform: Shape,
    taper: float,
    order: int,
) -> ComplexArray:
    """Fourier coefficients of ``Gamma / (U s)`` from the collocated integral equation."""
    b = 0.5 * c_root * chord_shape(np.cos(theta), planform, taper)
    gamma_m, _ = _section_terms(b, nu, motion, pitch_axis)
    operator = _downwash_operator(theta, n, nu, order)
    factor = 0.5 * b * circulation_ratio(nu * b)
    matrix = np.sin(np.outer(theta, n)) + factor[:, None] * operator
    return np.asarray(np.linalg.solve(matrix, gamma_m), dtype=complex)


def _wing_lift(
    coeffs: ComplexArray,
    n: NDArray[np.int64],
    nu: float,
    c_root: float,
    c_ref: float,
    motion: str,
    pitch_axis: float,
    planform: Shape,
    taper: float,
    added_mass: AddedMass,
) -> tuple[complex, complex]:
    """Wing lift (3-D and strip) in the normalisation of :func:`ullt_lift`."""
    theta, weights = _span_quadrature(128)
    b = 0.5 * c_root * chord_shape(np.cos(theta), planform, taper)
    kk = nu * b
    gamma = np.sin(np.outer(theta, n)) @ coeffs
    gamma_m, d_h = _section_terms(b, nu, motion, pitch_axis)
    h_w = (gamma - gamma_m) / d_h  # equivalent heave of the 3-D downwash, per unit s
    heave_circ = -2j * np.pi * kk * theodorsen(kk)
    heave_mass = np.pi * kk**2
    strip: ComplexArray
    if motion == "heave":
        strip = np.asarray((heave_circ + heave_mass) / b, dtype=complex)  # per h0 / b, h0 = s = 1
    else:
        strip = _pitch_cl(kk, 2.0 * pitch_axis - 1.0)
    corr_cl = (h_w / b) * (heave_circ + (heave_mass if added_mass == "corrected" else 0.0))
    area = 2.0 * _shape_mean(planform, taper) * c_root  # S / s^2
    chord = 2.0 * b
    norm = (c_ref / 2.0) if motion == "heave" else 1.0  # per h0 / b_ref with h0 = s = 1
    lift_3d = 2.0 * np.sum(weights * chord * (strip + corr_cl)) / area * norm
    lift_strip = 2.0 * np.sum(weights * chord * strip) / area * norm
    return complex(lift_3d), complex(lift_strip)
