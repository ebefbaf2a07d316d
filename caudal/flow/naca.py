"""Conformal map of the NACA 4-digit symmetric section (NACA 00tt), fitted to the exact profile.

The map is a finite Laurent series, ``z = zeta + sum_{n=0}^{M-1} c_n zeta**-n`` (M = 64, the
body model's :data:`caudal.flow.body.N_LAURENT`, so that the body model sees the map exactly), the
expansion of a fitted composite map

    z = s + lam**2 / s,      s = zeta + sum_{n=0}^{N-1} d_n zeta**-n,

a Joukowski transformation applied to a near-identity map ``s`` of the exterior of the circle
``|zeta| = a`` onto the exterior of the "near-circle", the image of the section under the inverse
Joukowski transformation.  ``s`` is found by the iteration of Theodorsen and Garrick (1933):
writing ``s = zeta exp(g(zeta))``, the real part of ``g`` on the circle is the known ``log|s|`` of
the near-circle and its imaginary part, the angle shift ``theta - phi``, is the conjugate function
of the real part; the two are iterated to a fixed point with FFTs.  The composite also gives the
inverse map its starting point (exact Joukowski inverse, then Newton on ``s``), polished by Newton
on the Laurent series.

Trailing edge.  The section is the *closed* trailing-edge variant of the NACA 4-digit thickness
law (last coefficient -0.1036 instead of the -0.1015 of Abbott and von Doenhoff 1959): the
solver's Kutta condition needs a sharp edge where ``dz/dzeta = 0``, and the open section has a
blunt base 0.021 t thick (0.25 % of chord at 12 %), on which potential flow has no unique
separation point.  The two differ by at most 0.0105 t in half-thickness, at the trailing edge.
The exact closed section has a finite trailing-edge angle, whose image in the near-circle is a
corner; the truncated series rounds it, so the fitted map has a cusp: ``s = -lam`` (the Joukowski
critical point) is put exactly on the fitted near-circle at ``zeta = -a``, and
``dz/dzeta(-a) = 0`` exactly in the final series, each by a correction localised round the
trailing edge.  The fitted surface departs from
the exact section by less than ``4e-5 c`` at 12 % thickness (1.5e-5 c at 6 %), the largest
departures within 0.5 % of chord of the trailing edge; the test suite asserts at most ``1e-4 c``.

Body frame as for :class:`caudal.flow.geometry.JoukowskiMap`: x forward, trailing edge at
``x = z(-a)`` (within round-off of ``-2 lam``), leading edge one chord ahead of it.

References
----------
Abbott, I. H. and von Doenhoff, A. E. (1959) Theory of Wing Sections, Dover, sec. 6.4 (the NACA
4-digit thickness law) and sec. 3.5 (Theodorsen's method).
Theodorsen, T. and Garrick, I. E. (1933) General potential theory of arbitrary wing sections,
NACA Report 452.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]

NACA_COEFFICIENTS = (0.2969, -0.1260, -0.3516, 0.2843, -0.1036)
"""Thickness law y_t / (5 t c) = a0 sqrt(x) + a1 x + a2 x^2 + a3 x^3 + a4 x^4 (closed edge)."""
N_TERMS = 48
"""Terms d_0 .. d_{N-1} of the fitted inner map s(zeta)."""
N_LAURENT = 64
"""Terms c_0 .. c_{M-1} of the map's Laurent series (= :data:`caudal.flow.body.N_LAURENT`)."""
MAX_THICKNESS = 0.2
"""Largest t/c accepted: the fitted surface error is 9e-5 c there (48 terms)."""
N_FIT = 4096
"""Points on the circle in the Theodorsen-Garrick iteration."""
N_SURFACE = 40001
"""Points of the exact section used to tabulate the near-circle."""


def naca_half_thickness(x: ArrayLike, thickness: float) -> FloatArray:
    """Half-thickness y_t / c of the closed-edge NACA 00tt section at ``x`` = distance from the
    leading edge / chord, in [0, 1] (Abbott and von Doenhoff 1959, sec. 6.4; closed edge)."""
    x = np.asarray(x, dtype=float)
    a0, a1, a2, a3, a4 = NACA_COEFFICIENTS
    return np.asarray(5.0 * thickness * (a0 * np.sqrt(x) + x * (a1 + x * (a2 + x * (a3 + x * a4)))))


def naca_outline(thickness: float, n_points: int = N_SURFACE) -> ComplexArray:
    """Exact section, chord 1, leading edge at x = 0, trailing edge at x = 1 (body frame turned:
    x here runs aft), from the lower trailing edge round the nose to the upper one.

    Parameter ``u`` in [-1, 1] with x = u**2 (uniform in u clusters points at the nose).
    """
    u = np.linspace(-1.0, 1.0, n_points)
    x = u * u
    return x + 1j * np.sign(u) * naca_half_thickness(x, thickness)


@dataclass(frozen=True)
class NacaMap:
    """Fitted map of a NACA 00tt section (see the module docstring).

    Attributes
    ----------
    circle_radius : float
        Radius a of the circle [m].
    coef : ndarray, shape (M,)
        c_0 .. c_{M-1} of ``z = zeta + sum c_n zeta**-n`` [m^(n+1)], real (symmetric section).
    lam : float
        Joukowski parameter lambda of the composite map [m].
    inner : ndarray, shape (N,)
        d_0 .. d_{N-1} of ``s = zeta + sum d_n zeta**-n`` [m^(n+1)] (composite map).
    chord : float
        c [m].
    thickness : float
        t/c [-].
    """

    circle_radius: float
    coef: FloatArray
    lam: float
    inner: FloatArray
    chord: float
    thickness: float

    @property
    def radius(self) -> float:
        """Circle radius a [m]."""
        return self.circle_radius

    @property
    def zeta_trailing_edge(self) -> complex:
        return complex(-self.circle_radius, 0.0)

    @property
    def trailing_edge_x(self) -> float:
        """Body-frame x of the trailing edge [m]."""
        return float(self.z(np.array([self.zeta_trailing_edge]))[0].real)

    @property
    def leading_edge_x(self) -> float:
        """Body-frame x of the leading edge [m] (one chord ahead of the trailing edge)."""
        return self.trailing_edge_x + self.chord

    def _series(self, zeta: ArrayLike) -> tuple[ComplexArray, ComplexArray, ComplexArray]:
        z = np.ascontiguousarray(np.asarray(zeta, dtype=np.complex128))
        v, d1, d2 = _series_eval(self.coef.astype(np.complex128), z.ravel())
        return v.reshape(z.shape), d1.reshape(z.shape), d2.reshape(z.shape)

    def z(self, zeta: ArrayLike) -> ComplexArray:
        return self._series(zeta)[0]

    def dz(self, zeta: ArrayLike) -> ComplexArray:
        return self._series(zeta)[1]

    def d2z(self, zeta: ArrayLike) -> ComplexArray:
        return self._series(zeta)[2]

    def zeta(self, z: ArrayLike) -> ComplexArray:
        z = np.asarray(z, dtype=np.complex128)
        root = np.sqrt(z * z - 4.0 * self.lam**2)
        s1 = 0.5 * (z + root)
        s = np.where(np.abs(s1) >= self.lam, s1, self.lam**2 / s1)  # the root with |s| >= lam
        out = _inverse(self.inner.astype(np.complex128), self.coef.astype(np.complex128),
                       np.ascontiguousarray(s.ravel()), np.ascontiguousarray(z.ravel()),
                       self.circle_radius)
        return out.reshape(z.shape)

    def laurent(self, n_terms: int) -> ComplexArray:
        out = np.zeros(n_terms, dtype=np.complex128)
        m = min(n_terms, self.coef.size)
        out[:m] = self.coef[:m]
        return out


@numba.njit(cache=True)
def _series_point(coef: NDArray[np.complex128],
                  zeta: complex) -> tuple[complex, complex, complex]:  # pragma: no cover
    """``f = zeta + sum_n coef[n] zeta**-n``, f' and f'' at one point (Horner in 1/zeta)."""
    inv = 1.0 / zeta
    acc0 = 0j
    acc1 = 0j
    acc2 = 0j
    for n in range(coef.size - 1, 0, -1):
        acc0 = (acc0 + coef[n]) * inv
        acc1 = (acc1 + n * coef[n]) * inv
        acc2 = (acc2 + n * (n + 1) * coef[n]) * inv
    return zeta + coef[0] + acc0, 1.0 - acc1 * inv, acc2 * inv * inv


@numba.njit(cache=True)
def _series_eval(coef: NDArray[np.complex128], zeta: NDArray[np.complex128],
                 ) -> tuple[NDArray[np.complex128], NDArray[np.complex128],
                            NDArray[np.complex128]]:  # pragma: no cover
    f = np.empty_like(zeta)
    d1 = np.empty_like(zeta)
    d2 = np.empty_like(zeta)
    for k in range(zeta.size):
        f[k], d1[k], d2[k] = _series_point(coef, zeta[k])
    return f, d1, d2


@numba.njit(cache=True)
def _value_and_slope(coef: NDArray[np.complex128],
                     zeta: complex) -> tuple[complex, complex]:  # pragma: no cover
    """``f = zeta + sum_n coef[n] zeta**-n`` and f' at one point."""
    inv = 1.0 / zeta
    acc0 = 0j
    acc1 = 0j
    for n in range(coef.size - 1, 0, -1):
        acc0 = (acc0 + coef[n]) * inv
        acc1 = (acc1 + n * coef[n]) * inv
    return zeta + coef[0] + acc0, 1.0 - acc1 * inv


@numba.njit(cache=True)
def _newton(coef: NDArray[np.complex128], target: complex, zeta: complex, radius: float,
            max_iter: int) -> complex:  # pragma: no cover
    """Solve ``zeta + sum coef[n] zeta**-n = target`` by Newton from ``zeta``.

    Stops when the step is below 1e-14 max(a, |zeta|) (round-off, also for far points), after
    ``max_iter`` steps, or where the derivative vanishes (the trailing edge itself).
    """
    for _ in range(max_iter):
        val, der = _value_and_slope(coef, zeta)
        if der == 0.0:
            break
        step = (val - target) / der
        zeta -= step
        if abs(step) < 1e-14 * max(radius, abs(zeta)):
            break
    return zeta


@numba.njit(cache=True)
def _inverse(inner: NDArray[np.complex128], coef: NDArray[np.complex128],
             s: NDArray[np.complex128], z: NDArray[np.complex128],
             radius: float) -> NDArray[np.complex128]:  # pragma: no cover
    """zeta with z(zeta) = z_k: two Newton steps on s(zeta) = s_k (well conditioned, from
    zeta = s_k - d_0 - d_1/s_k), then Newton on the series z(zeta) = z_k."""
    out = np.empty_like(s)
    for k in range(s.size):
        start = _newton(inner, s[k], s[k] - inner[0] - inner[1] / s[k], radius, 2)
        out[k] = _newton(coef, z[k], start, radius, 50)
    return out


def _near_circle(thickness: float, lam: float) -> tuple[FloatArray, FloatArray]:
    """Polar angle theta (increasing, in [0, 2 pi)) and log|s| of the near-circle, chord 1."""
    section = naca_outline(thickness)
    z = (-2.0 * lam + 1.0) - section.real + 1j * section.imag  # body frame, x forward
    root = np.sqrt(z * z - 4.0 * lam**2)
    s1 = 0.5 * (z + root)
    s = np.where(np.abs(s1) >= lam, s1, lam**2 / s1)
    theta = np.mod(np.angle(s), 2.0 * np.pi)
    order = np.argsort(theta)
    theta, log_r = theta[order], np.log(np.abs(s))[order]
    if np.any(np.diff(theta) <= 0.0):
        raise ValueError("the near-circle is not star-shaped about its centre")
    return theta, log_r


def _theodorsen_garrick(theta_table: FloatArray, log_r: FloatArray, n_fft: int,
                        tol: float = 1e-13, max_iter: int = 200) -> tuple[float, ComplexArray]:
    """Circle radius a and the near-circle points s(a e^{i phi_j}), phi_j = 2 pi j / n_fft.

    Iterates eps(phi) = conjugate of psi(phi + eps(phi)) (Theodorsen and Garrick 1933), with
    psi = log|s| and eps = theta - phi; the conjugate of a real function on the circle for a
    function analytic outside it and bounded at infinity is obtained from its FFT.
    """
    phi = 2.0 * np.pi * np.arange(n_fft) / n_fft
    eps = np.zeros(n_fft)
    half = n_fft // 2
    for _ in range(max_iter):
        psi = np.interp(np.mod(phi + eps, 2.0 * np.pi), theta_table, log_r, period=2.0 * np.pi)
        u_hat = np.fft.fft(psi) / n_fft  # coefficient of e^{+i k phi}
        g = np.zeros(n_fft, dtype=complex)  # g = sum_{n>=0} g_n e^{-i n phi}
        g[0] = u_hat[0]
        g[1:half] = 2.0 * u_hat[-1:-half:-1]
        new = np.fft.fft(g).imag
        change = float(np.max(np.abs(new - eps)))
        eps = new
        if change < tol:
            break
    else:
        raise ValueError("Theodorsen-Garrick iteration did not converge (section too thick)")
    psi = np.interp(np.mod(phi + eps, 2.0 * np.pi), theta_table, log_r, period=2.0 * np.pi)
    radius = float(np.exp(np.mean(psi)))
    return radius, np.exp(psi + 1j * (phi + eps))


def _cusp_correction(coef: FloatArray, radius: float, lam: float) -> FloatArray:
    """Add to ``coef`` a correction localised at zeta = -a that makes s(-a) = -lam exactly.

    The correction is ``delta * K(zeta)``, ``K = sum_n k_n (-a/zeta)^n`` with a smooth window
    ``k_n ~ cos^2(pi n / 2N)`` normalised to ``K(-a) = 1``: a bump of width ~1/N in angle round
    the trailing edge, which the truncation error of the series there (~1/N, the near-circle's
    corner) needs.
    """
    n = np.arange(coef.size)
    s_te = -radius + float(np.sum(coef * (-radius) ** (-n.astype(float))))
    window = np.cos(0.5 * np.pi * n / coef.size) ** 2
    return np.asarray(coef + (-lam - s_te) * window / window.sum() * (-radius) ** n)


def _series_cusp(coef: FloatArray, radius: float) -> FloatArray:
    """Add to the Laurent series a correction localised at zeta = -a making dz/dzeta(-a) = 0.

    Same window as :func:`_cusp_correction`, terms n >= 1: ``dK/dzeta(-a) = sum n k_n / a``.
    """
    n = np.arange(coef.size)
    dz_te = 1.0 - float(np.sum(n * coef * (-radius) ** (-n - 1.0)))
    window = np.cos(0.5 * np.pi * n / coef.size) ** 2
    window[0] = 0.0
    k = window / window.sum()
    return np.asarray(coef - dz_te * radius / float(np.sum(n * k)) * k * (-radius) ** n)


def naca_foil(chord: float, thickness: float, n_terms: int = N_TERMS,
              n_laurent: int = N_LAURENT) -> NacaMap:
    """Fitted map of the closed-edge NACA 00tt section of the given chord and thickness.

    Parameters
    ----------
    chord : float
        c [m], > 0.
    thickness : float
        t/c [-], in [0, 0.2] (the surface error grows with thickness); 0 gives the flat plate.
    n_terms : int
        Terms N of the fitted inner map (the surface error falls like 1/N**2).
    n_laurent : int
        Terms M of the final Laurent series (>= N; the series departs from the composite by
        at most 2.3e-5 a, at 20 % thickness, near the trailing edge).

    Notes
    -----
    The Joukowski critical point inside the nose is put half the nose radius
    (``r_LE = 1.1019 t^2 c``, Abbott and von Doenhoff 1959) behind the leading edge, the other one
    at the trailing edge; the near-circle is then close to a circle and the iteration converges
    in a few tens of steps.
    """
    if not chord > 0.0:
        raise ValueError(f"chord must be > 0, got {chord}")
    if not 0.0 <= thickness <= MAX_THICKNESS:
        raise ValueError(f"NACA thickness must be in [0, {MAX_THICKNESS}], got {thickness}")
    if not 2 <= n_terms <= n_laurent:
        raise ValueError(f"need 2 <= n_terms <= n_laurent, got {n_terms}, {n_laurent}")
    lam = (1.0 - 0.5 * 1.1019 * thickness**2) / 4.0  # chord 1
    if thickness == 0.0:
        flat = np.zeros(n_laurent)
        flat[1] = lam**2
        return _scaled(lam, lam, flat, np.zeros(n_terms), chord, 0.0)
    theta, log_r = _near_circle(thickness, lam)
    radius, s_circle = _theodorsen_garrick(theta, log_r, N_FIT)
    d = np.real(np.fft.ifft(s_circle)[:n_terms]) * radius ** np.arange(n_terms)
    d = _cusp_correction(d, radius, lam)
    zeta = radius * np.exp(2j * np.pi * np.arange(N_FIT) / N_FIT)
    composite = NacaMap(radius, np.zeros(1), lam, d, 1.0, thickness)
    s = composite_s(composite, zeta)
    coef = np.real(np.fft.ifft(s + lam**2 / s)[:n_laurent]) * radius ** np.arange(n_laurent)
    return _scaled(radius, lam, _series_cusp(coef, radius), d, chord, thickness)


def composite_s(cmap: NacaMap, zeta: ArrayLike) -> ComplexArray:
    """The fitted inner map s(zeta) [m] of the composite (diagnostics and fitting)."""
    z = np.ascontiguousarray(np.asarray(zeta, dtype=np.complex128))
    return _series_eval(cmap.inner.astype(np.complex128), z.ravel())[0].reshape(z.shape)


def _scaled(radius: float, lam: float, coef: FloatArray, inner: FloatArray, chord: float,
            thickness: float) -> NacaMap:
    """The map of chord 1 scaled to ``chord`` [m]."""
    return NacaMap(radius * chord, coef * chord ** (np.arange(coef.size) + 1.0), lam * chord,
                   inner * chord ** (np.arange(inner.size) + 1.0), chord, thickness)
