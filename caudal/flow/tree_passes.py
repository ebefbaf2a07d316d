"""The passes of the tree code's fast multipole method (:mod:`caudal.flow.tree`, steps 2-4).

The upward pass (particle to multipole, multipole to multipole), the dual traversal (multipole
to local for well-separated cells, the blob kernel between near leaves) and the downward pass
(local to local, local to particle), on the quadtree of :mod:`caudal.flow.tree_build`.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from caudal.flow.blob import FAST, source_rows
from caudal.flow.tree_build import _grow

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_FAST = FAST


@numba.njit(cache=True)
def _binomials(n: int) -> FloatArray:  # pragma: no cover - compiled
    c = np.zeros((n, n))
    for i in range(n):
        c[i, 0] = 1.0
        for k in range(1, i + 1):
            c[i, k] = c[i - 1, k - 1] + c[i - 1, k]
    return c


@numba.njit(cache=True)
def _m2l_table(order: int, binom: FloatArray) -> FloatArray:  # pragma: no cover - compiled
    t = np.empty((order, order))
    for ll in range(order):
        for m in range(order):
            t[ll, m] = binom[m + ll, ll]
    return t


# ------------------------------------------------------------------------------------------------
# the fast multipole method
# ------------------------------------------------------------------------------------------------


@numba.njit(cache=True, fastmath=_FAST, error_model="numpy")
def _upward(xs: FloatArray, ys: FloatArray, qs: FloatArray, start: IntArray, end: IntArray,
            children: IntArray, centre: ComplexArray, scale: FloatArray, order: int,
            binom: FloatArray, leaf_size: int) -> ComplexArray:  # pragma: no cover - compiled
    """Multipole coefficients of every cell (P2M at the leaves, M2M up the tree)."""
    count = start.size
    mp = np.zeros((count, order), dtype=np.complex128)
    pw = np.empty(order, dtype=np.complex128)
    nbuf = max(leaf_size, 1)
    wr = np.empty(nbuf)
    wi = np.empty(nbuf)
    tr = np.empty(nbuf)
    ti = np.empty(nbuf)
    for nd in range(count - 1, -1, -1):
        leaf = True
        for k in range(4):
            if children[nd, k] >= 0:
                leaf = False
        c0 = centre[nd]
        s0 = scale[nd]
        if leaf:
            s = start[nd]
            n = end[nd] - s
            if n > wr.size:  # a leaf at the depth limit can be larger
                wr = np.empty(n)
                wi = np.empty(n)
                tr = np.empty(n)
                ti = np.empty(n)
            inv = 1.0 / s0
            for i in range(n):
                wr[i] = (xs[s + i] - c0.real) * inv
                wi[i] = (ys[s + i] - c0.imag) * inv
                tr[i] = qs[s + i]
                ti[i] = 0.0
            for m in range(order):  # A_m = sum_i q_i w_i^m, vectorised over the points
                ar = 0.0
                ai = 0.0
                for i in range(n):
                    a = tr[i]
                    b = ti[i]
                    ar += a
                    ai += b
                    tr[i] = a * wr[i] - b * wi[i]
                    ti[i] = a * wi[i] + b * wr[i]
                mp[nd, m] = complex(ar, ai)
            continue
        for k in range(4):
            c = children[nd, k]
            if c < 0:
                continue
            # M2M: A0_m = sum_k C(m, k) A1_k rho^k e^(m-k), rho = s1/s0, e = (c1 - c0)/s0
            e = (centre[c] - c0) / s0
            rho = scale[c] / s0
            t = complex(1.0, 0.0)
            for j in range(order):
                pw[j] = mp[c, j] * t
                t *= rho
            for m in range(order):
                acc = complex(0.0, 0.0)
                for j in range(m + 1):  # Horner in e: the term j is multiplied by e^(m-j)
                    acc = acc * e + binom[m, j] * pw[j]
                mp[nd, m] += acc
    return mp


@numba.njit(cache=True, fastmath=_FAST, error_model="numpy", boundscheck=False)
def _m2l(mp: ComplexArray, loc: ComplexArray, a: int, b: int, centre: ComplexArray,
         scale: FloatArray, order: int, table: FloatArray, alr: FloatArray,
         ali: FloatArray) -> None:  # pragma: no cover - compiled
    """Multipole of cell b to local expansion of cell a.

    ``B_l += (1/t) (-s_a/t)^l sum_m C(m+l, l) A_m (s_b/t)^m``, ``t = c_a - c_b``.
    """
    t = centre[a] - centre[b]
    it = 1.0 / t
    rb = scale[b] * it
    ra = -scale[a] * it
    pw = complex(1.0, 0.0)
    for m in range(order):
        v = mp[b, m] * pw
        alr[m] = v.real
        ali[m] = v.imag
        pw *= rb
    pw = it
    for ll in range(order):
        acc_re = 0.0
        acc_im = 0.0
        for m in range(order):
            c = table[ll, m]
            acc_re += c * alr[m]
            acc_im += c * ali[m]
        loc[a, ll] += complex(acc_re, acc_im) * pw
        pw *= ra


@numba.njit(cache=True, error_model="numpy")
def _traverse(xs: FloatArray, ys: FloatArray, qs: FloatArray, start: IntArray, end: IntArray,
              n_tgt: IntArray, children: IntArray, is_leaf: NDArray[np.bool_],
              centre: ComplexArray, radius: FloatArray, scale: FloatArray, mp: ComplexArray,
              order: int, binom: FloatArray, theta: float, delta: float, su: FloatArray,
              sv: FloatArray) -> tuple[ComplexArray, int, int]:  # pragma: no cover - compiled
    """Dual traversal from (root, root); returns the local expansions and the numbers of
    multipole-to-local interactions and of direct pair evaluations."""
    count = start.size
    loc = np.zeros((count, order), dtype=np.complex128)
    table = _m2l_table(order, binom)
    alr = np.empty(order)
    ali = np.empty(order)
    delta2 = delta * delta
    n_m2l = 0
    n_pairs = 0
    head = np.full(count, -1, dtype=np.int64)  # near-field source leaves of each target leaf
    near = np.empty(1024, dtype=np.int64)
    link = np.empty(1024, dtype=np.int64)
    n_near = 0
    cap = 1024
    sa = np.empty(cap, dtype=np.int64)
    sb = np.empty(cap, dtype=np.int64)
    sa[0] = 0
    sb[0] = 0
    top = 1
    while top > 0:
        top -= 1
        a = sa[top]
        b = sb[top]
        if n_tgt[a] == 0:
            continue
        d = abs(centre[a] - centre[b])
        rsum = radius[a] + radius[b]
        if a != b and rsum <= theta * d and d - rsum >= delta:
            _m2l(mp, loc, a, b, centre, scale, order, table, alr, ali)
            n_m2l += 1
            continue
        la = is_leaf[a]
        lb = is_leaf[b]
        if la and lb:
            if n_near == near.size:
                near = _grow(near, 2 * n_near)
                link = _grow(link, 2 * n_near)
            near[n_near] = b
            link[n_near] = head[a]
            head[a] = n_near
            n_near += 1
            n_pairs += n_tgt[a] * (end[b] - start[b])
            continue
        if top + 4 >= cap:
            cap *= 2
            sa = _grow(sa, cap)
            sb = _grow(sb, cap)
        if lb or (not la and radius[a] >= radius[b]):
            for k in range(4):
                c = children[a, k]
                if c >= 0:
                    sa[top] = c
                    sb[top] = b
                    top += 1
        else:
            for k in range(4):
                c = children[b, k]
                if c >= 0:
                    sa[top] = a
                    sb[top] = c
                    top += 1
    # near field: the sources of all near leaves of a target leaf gathered into one long sweep
    gx = np.empty(1024)
    gy = np.empty(1024)
    gq = np.empty(1024)
    for a in range(count):
        if head[a] < 0:
            continue
        total = 0
        i = head[a]
        while i >= 0:
            total += end[near[i]] - start[near[i]]
            i = link[i]
        if total > gx.size:
            gx = np.empty(2 * total)
            gy = np.empty(2 * total)
            gq = np.empty(2 * total)
        n = 0
        i = head[a]
        while i >= 0:
            b = near[i]
            for j in range(start[b], end[b]):
                gx[n] = xs[j]
                gy[n] = ys[j]
                gq[n] = qs[j]
                n += 1
            i = link[i]
        source_rows(xs, ys, start[a], start[a] + n_tgt[a], gx, gy, gq, n, delta2, su, sv)
    return loc, n_m2l, n_pairs


@numba.njit(cache=True, fastmath=_FAST, error_model="numpy")
def _downward(xs: FloatArray, ys: FloatArray, start: IntArray, n_tgt: IntArray,
              children: IntArray, is_leaf: NDArray[np.bool_], centre: ComplexArray,
              scale: FloatArray, loc: ComplexArray, order: int, binom: FloatArray,
              su: FloatArray, sv: FloatArray) -> None:  # pragma: no cover - compiled
    """Local to local down the tree, local to particle at the leaves."""
    nbuf = 64
    wr = np.empty(nbuf)
    wi = np.empty(nbuf)
    ar = np.empty(nbuf)
    ai = np.empty(nbuf)
    for nd in range(start.size):
        if n_tgt[nd] == 0:
            continue
        cp = centre[nd]
        sp = scale[nd]
        if not is_leaf[nd]:
            for k in range(4):
                c = children[nd, k]
                if c < 0 or n_tgt[c] == 0:
                    continue
                # B_c,k = sum_{l>=k} C(l, k) B_l e^(l-k) rho^k,  e = (c_c - c_p)/s_p,
                # rho = s_c/s_p
                e = (centre[c] - cp) / sp
                rho = scale[c] / sp
                pw = complex(1.0, 0.0)
                for kk in range(order):
                    acc = complex(0.0, 0.0)
                    for ll in range(order - 1, kk - 1, -1):
                        acc = acc * e + binom[ll, kk] * loc[nd, ll]
                    loc[c, kk] += acc * pw
                    pw *= rho
            continue
        s = start[nd]
        n = n_tgt[nd]
        if n > wr.size:
            wr = np.empty(n)
            wi = np.empty(n)
            ar = np.empty(n)
            ai = np.empty(n)
        inv = 1.0 / sp
        for i in range(n):
            wr[i] = (xs[s + i] - cp.real) * inv
            wi[i] = (ys[s + i] - cp.imag) * inv
            ar[i] = 0.0
            ai[i] = 0.0
        for ll in range(order - 1, -1, -1):  # Horner, vectorised over the targets
            br = loc[nd, ll].real
            bi = loc[nd, ll].imag
            for i in range(n):
                a = ar[i]
                b = ai[i]
                ar[i] = a * wr[i] - b * wi[i] + br
                ai[i] = a * wi[i] + b * wr[i] + bi
        for i in range(n):
            su[s + i] += ar[i]
            sv[s + i] += ai[i]
