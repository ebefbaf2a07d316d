"""Tree code (two-dimensional fast multipole method) for the wake sums of large wakes.

The sums of :mod:`caudal.flow.kernels` are ``S_k = sum_j q_j K(zeta_k - w_j)`` over the sources
``w_j`` (the vortices, ``q = gamma``, and their images ``a^2 / conj(zeta_j)``, ``q = -gamma``), at
the vortices ``zeta_k``.  The blob kernel ``K`` is exactly ``1/d`` beyond the core radius
``delta``, so the field of a group of sources seen from farther than ``delta`` is the field of
point vortices, which a multipole series represents to its truncation error alone.  The self term
vanishes because ``K(0) = 0``.

Method (Greengard and Rokhlin 1987, with the dual tree traversal of Dehnen 2002):

1. An adaptive quadtree over all points (vortices and images), leaves of at most ``leaf_size``
   points.  A cell is cut at the centre of its points' bounding box, across its long side only
   when the other is less than half as long, so that the cells of a long thin wake become square.
   Each cell has an expansion centre (that bounding-box centre) and a radius ``r`` (the farthest
   of its points from it).
2. Upward pass: multipole coefficients ``A_m = sum_j q_j ((w_j - c)/r)^m``, ``m < order``
   (particle to multipole at the leaves, multipole to multipole up the tree), so that outside the
   cell ``sum_j q_j/(z - w_j) = sum_m A_m r^m / (z - c)^(m+1)``.
3. Dual traversal from (root, root): a target cell A and a source cell B interact through a local
   expansion about A's centre (multipole to local) when they are well separated,
   ``r_A + r_B <= theta |c_A - c_B|`` and ``|c_A - c_B| - r_A - r_B >= delta`` (no pair closer than
   the core, so the point-vortex series is exact up to truncation); two leaves that are not
   well separated interact directly with the blob kernel (the sources of all the near leaves of a
   target leaf are gathered into one array and swept once); otherwise the larger cell is split.
4. Downward pass: local to local down the tree, local to particle at the leaves.

The truncation error of one multipole-to-local interaction is of order ``theta^order``; the
defaults (``order = 24``, ``theta = 0.5``, ``leaf_size = 96``) give a maximum error of about 1e-10
of the largest ``|S_k|`` on 2e4 vortices, 12 to 20 times faster than the compiled direct sum
(``docs/performance.md``; tested against the numpy reference in ``tests/test_kernels_fast.py``).

All expansions are scaled by their cell radius so that no power over- or underflows however small
or far apart the cells are (images of far vortices crowd near the centre of the circle).

References: Greengard, L. and Rokhlin, V. (1987) A fast algorithm for particle simulations.
J. Comput. Phys. 73, 325-348. Dehnen, W. (2002) A hierarchical O(N) force calculation algorithm.
J. Comput. Phys. 179, 27-42.

The quadtree is built in :mod:`caudal.flow.tree_build`, the passes of step 2-4 are in
:mod:`caudal.flow.tree_passes`; this module holds the settings and the drivers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from numpy.typing import NDArray

from caudal.flow.tree_build import _build
from caudal.flow.tree_passes import _binomials, _downward, _traverse, _upward

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class TreeSettings:
    """Accuracy and granularity of the tree code.

    Parameters
    ----------
    order : int
        Number of multipole and local terms p [-] (>= 1).  The error decreases like
        ``theta^order``.
    theta : float
        Opening criterion [-], in (0, 1): cells interact through expansions when the sum of their
        radii is at most ``theta`` times the distance between their centres.
    leaf_size : int
        Largest number of points in a leaf cell [-] (>= 1).
    """

    order: int = 24
    theta: float = 0.5
    leaf_size: int = 96

    def __post_init__(self) -> None:
        if self.order < 1 or not 0.0 < self.theta < 1.0 or self.leaf_size < 1:
            raise ValueError("TreeSettings: order >= 1, 0 < theta < 1, leaf_size >= 1 required")


@numba.njit(cache=True, error_model="numpy")
def _fmm(x: FloatArray, y: FloatArray, q: FloatArray, n_targets: int, delta: float, order: int,
         theta: float, leaf_size: int) -> tuple[FloatArray, FloatArray]:  # pragma: no cover
    """Sums at the first ``n_targets`` points of all points' kernel fields (see module doc)."""
    m_all = x.size
    xs, ys, qs, perm, start, end, n_tgt, children, centre, radius, scale = _build(
        x, y, q, n_targets, leaf_size)
    count = start.size
    is_leaf = np.empty(count, dtype=np.bool_)
    for nd in range(count):
        is_leaf[nd] = children[nd, 0] < 0 and children[nd, 1] < 0 and children[nd, 2] < 0 \
            and children[nd, 3] < 0
    binom = _binomials(2 * order)
    mp = _upward(xs, ys, qs, start, end, children, centre, scale, order, binom, leaf_size)
    su = np.zeros(m_all)
    sv = np.zeros(m_all)
    loc, _, _ = _traverse(xs, ys, qs, start, end, n_tgt, children, is_leaf, centre, radius,
                          scale, mp, order, binom, theta, delta, su, sv)
    _downward(xs, ys, start, n_tgt, children, is_leaf, centre, scale, loc, order, binom, su, sv)
    out_u = np.zeros(n_targets)
    out_v = np.zeros(n_targets)
    for i in range(m_all):
        p = perm[i]
        if p < n_targets:
            out_u[p] = su[i]
            out_v[p] = sv[i]
    return out_u, out_v


def tree_sums(targets_and_sources: ComplexArray, charges: FloatArray, n_targets: int,
              delta: float, settings: TreeSettings | None = None) -> ComplexArray:
    """Blob-kernel sums at the first ``n_targets`` points of the fields of all points.

    Parameters
    ----------
    targets_and_sources : ndarray of complex, shape (M,)
        Point positions [m]; the first ``n_targets`` are also the targets.
    charges : ndarray, shape (M,)
        Circulations q_j [m^2/s] of the points.
    n_targets : int
        Number of targets (0 <= n_targets <= M).
    delta : float
        Blob core radius [m] (>= 0).
    settings : TreeSettings, optional
        Order, opening criterion and leaf size.

    Returns
    -------
    ndarray of complex, shape (n_targets,)
        ``sum_j q_j K(z_k - z_j)`` [m/s] (the self term is zero).
    """
    st = settings or TreeSettings()
    z = np.asarray(targets_and_sources, dtype=np.complex128)
    if z.size == 0 or n_targets == 0:
        return np.zeros(n_targets, dtype=np.complex128)
    u, v = _fmm(np.ascontiguousarray(z.real), np.ascontiguousarray(z.imag),
                np.ascontiguousarray(charges, dtype=np.float64), int(n_targets), float(delta),
                int(st.order), float(st.theta), int(st.leaf_size))
    return u + 1j * v


def tree_wake_sums(zeta: ComplexArray, gamma: FloatArray, radius: float, delta: float,
                   settings: TreeSettings | None = None) -> ComplexArray:
    """The wake sums ``S_k`` of :func:`caudal.flow.kernels.wake_sums` by the tree code.

    Parameters
    ----------
    zeta : ndarray of complex, shape (N,)
        Circle-plane vortex positions [m], all outside the circle.
    gamma : ndarray, shape (N,)
        Circulations [m^2/s], counter-clockwise positive.
    radius : float
        Circle radius a [m].
    delta : float
        Blob core radius in the circle plane [m].
    settings : TreeSettings, optional
        Order, opening criterion and leaf size.

    Returns
    -------
    ndarray of complex, shape (N,)
        ``S_k`` [m/s]; ``S_k / (2 pi i)`` is the wake's ``dW/dzeta`` at vortex k.
    """
    zeta = np.asarray(zeta, dtype=np.complex128)
    g = np.asarray(gamma, dtype=np.float64)
    img = radius**2 / np.conj(zeta)
    return tree_sums(np.concatenate((zeta, img)), np.concatenate((g, -g)), zeta.size, delta,
                     settings)
