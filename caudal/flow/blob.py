"""The compact blob kernel summed directly from sources to targets (compiled).

``K(d) = 1/d`` for ``|d| >= delta`` and ``conj(d) (2 - |d|^2/delta^2) / delta^2`` inside the
core (see :mod:`caudal.flow.kernels`). Shared by the vortex-image sums and by the near field of
the tree code (:mod:`caudal.flow.tree`), so both evaluate the kernel the same way.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
FAST = {"reassoc", "contract", "nsz"}
"""LLVM fast-math flags that keep results within rounding (no arcp, nnan, ninf)."""
LO = 1e-150
"""Lower clamp of squared distances [m^2] so that the shared division stays in range."""


@numba.njit(inline="always", fastmath=FAST, error_model="numpy")
def constants(delta2: float) -> tuple[float, float, float]:  # pragma: no cover - compiled
    """``(c1, c2, lo)`` of the kernel for a squared core radius ``delta2`` [m^2]: the core
    polynomial ``c1 - r^2 c2`` and the clamp ``lo`` of squared distances."""
    return 2.0 / delta2, 1.0 / (delta2 * delta2), max(delta2, LO)


@numba.njit(inline="always", fastmath=FAST, error_model="numpy")
def factor_pair(ra: float, rb: float, delta2: float, c1: float, c2: float,
                lo: float) -> tuple[float, float]:  # pragma: no cover - compiled
    """``K(d)/conj(d)`` for two squared distances ``ra``, ``rb`` sharing one division.

    ``1/r^2`` outside the core (``1/r_a^2 = r_b^2 / (r_a^2 r_b^2)``), ``c1 - r^2 c2`` inside;
    the one place the compact blob kernel is written, for the pair sums
    (:mod:`caudal.flow.kernels`), the image sums and the tree's near field.
    """
    pa = ra if ra >= lo else lo
    pb = rb if rb >= lo else lo
    r = 1.0 / (pa * pb)
    ia = pb * r if ra >= delta2 else c1 - ra * c2
    ib = pa * r if rb >= delta2 else c1 - rb * c2
    return ia, ib


@numba.njit(inline="always", fastmath=FAST, error_model="numpy")
def factor(ra: float, delta2: float, c1: float, c2: float,
           lo: float) -> float:  # pragma: no cover - compiled
    """``K(d)/conj(d)`` for one squared distance (:func:`factor_pair` without the sharing)."""
    return 1.0 / max(ra, lo) if ra >= delta2 else c1 - ra * c2


@numba.njit(cache=True, fastmath=FAST, error_model="numpy", boundscheck=False)
def source_rows(xs: FloatArray, ys: FloatArray, t0: int, t1: int, gx: FloatArray,
                gy: FloatArray, gq: FloatArray, n: int, delta2: float, su: FloatArray,
                sv: FloatArray) -> None:  # pragma: no cover - compiled
    """Adds to ``su - i sv`` the blob sums at targets ``t0..t1-1`` of sources ``g*[:n]``.

    ``S_k += sum_j q_j K(z_k - s_j)`` with the compact blob kernel (module docstring). Two
    targets per sweep over the sources share one division: ``1/r_a^2 = r_b^2 / (r_a^2 r_b^2)``.
    Used for the vortex-image sums (sources = images, ``q = -gamma``) and for the near field of
    the tree code.
    """
    c1, c2, lo = constants(delta2)
    k = t0
    while k + 1 < t1:
        xa = xs[k]
        ya = ys[k]
        xb = xs[k + 1]
        yb = ys[k + 1]
        aua = 0.0
        ava = 0.0
        aub = 0.0
        avb = 0.0
        for j in range(n):
            xj = gx[j]
            yj = gy[j]
            qj = gq[j]
            dxa = xa - xj
            dya = ya - yj
            dxb = xb - xj
            dyb = yb - yj
            fa, fb = factor_pair(dxa * dxa + dya * dya, dxb * dxb + dyb * dyb, delta2, c1, c2,
                                 lo)
            ia = qj * fa
            ib = qj * fb
            aua += dxa * ia
            ava += dya * ia
            aub += dxb * ib
            avb += dyb * ib
        su[k] += aua
        sv[k] -= ava
        su[k + 1] += aub
        sv[k + 1] -= avb
        k += 2
    if k < t1:
        xa = xs[k]
        ya = ys[k]
        aua = 0.0
        ava = 0.0
        for j in range(n):
            dxa = xa - gx[j]
            dya = ya - gy[j]
            ia = gq[j] * factor(dxa * dxa + dya * dya, delta2, c1, c2, lo)
            aua += dxa * ia
            ava += dya * ia
        su[k] += aua
        sv[k] -= ava


