"""Construction of the tree code's adaptive quadtree (:mod:`caudal.flow.tree`, step 1).

A cell is cut at the centre of its points' bounding box, across its long side only when the
other is less than half as long; each cell has an expansion centre (that bounding-box centre)
and a radius (the farthest of its points from it), and its expansions are scaled by that radius.
"""

from __future__ import annotations

import numba
import numpy as np
from numpy.typing import NDArray

from caudal.flow.blob import FAST

ComplexArray = NDArray[np.complex128]
FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]

_MAX_DEPTH = 60
_TINY = 1e-300
_FAST = FAST


@numba.njit(cache=True)
def _grow(a: IntArray, cap: int) -> IntArray:  # pragma: no cover - compiled
    out = np.empty((cap,) + a.shape[1:], dtype=a.dtype)
    out[: a.shape[0]] = a
    return out


@numba.njit(cache=True, fastmath=_FAST, error_model="numpy")
def _bounds(xs: FloatArray, ys: FloatArray, s: int, e: int,
            out: FloatArray) -> None:  # pragma: no cover - compiled
    x0 = np.inf
    x1 = -np.inf
    y0 = np.inf
    y1 = -np.inf
    for i in range(s, e):
        x0 = min(x0, xs[i])
        x1 = max(x1, xs[i])
        y0 = min(y0, ys[i])
        y1 = max(y1, ys[i])
    out[0] = x0
    out[1] = x1
    out[2] = y0
    out[3] = y1


@numba.njit(cache=True, fastmath=_FAST, error_model="numpy")
def _build(x: FloatArray, y: FloatArray, q: FloatArray, n_targets: int, leaf_size: int
           ) -> tuple[FloatArray, FloatArray, FloatArray, IntArray, IntArray, IntArray, IntArray,
                      IntArray, ComplexArray, FloatArray, FloatArray]:  # pragma: no cover
    """Adaptive quadtree.

    Every cell is split at the centre of its points' bounding box (so that empty levels are
    skipped at once) into up to four non-empty children; a side shorter than half the longer one
    is not cut, so that the cells of a long thin wake become square after a few levels.

    Returns the points in tree order ``xs, ys, qs`` and ``perm`` (``xs = x[perm]``; the points of
    every cell are contiguous, targets first within each leaf), and per cell ``start``, ``end``,
    ``n_tgt`` (targets in the cell), ``children`` (shape (cells, 4), -1 where absent; a cell
    without children is a leaf), the expansion ``centre`` (bounding-box centre), ``radius``
    (distance of the farthest point from it) and ``scale`` (the radius, or a tiny number when all
    points coincide).  Children always have larger indices than their parent.
    """
    m = x.size
    xs = x.copy()
    ys = y.copy()
    qs = q.copy()
    perm = np.arange(m)
    bx = np.empty(m)
    by = np.empty(m)
    bq = np.empty(m)
    bp = np.empty(m, dtype=np.int64)
    quad = np.empty(m, dtype=np.int64)
    cap = 64
    start = np.empty(cap, dtype=np.int64)
    end = np.empty(cap, dtype=np.int64)
    n_tgt = np.zeros(cap, dtype=np.int64)
    children = np.full((cap, 4), -1, dtype=np.int64)
    depth = np.zeros(cap, dtype=np.int64)
    box = np.empty((cap, 4))  # x0, x1, y0, y1 of the cell's points
    start[0] = 0
    end[0] = m
    _bounds(xs, ys, 0, m, box[0])
    count = 1
    stack = np.empty(4 * _MAX_DEPTH + 8, dtype=np.int64)
    cnt = np.zeros(4, dtype=np.int64)
    pos = np.zeros(4, dtype=np.int64)
    stack[0] = 0
    top = 1
    while top > 0:
        top -= 1
        nd = stack[top]
        s = start[nd]
        e = end[nd]
        x0 = box[nd, 0]
        x1 = box[nd, 1]
        y0 = box[nd, 2]
        y1 = box[nd, 3]
        ext = max(x1 - x0, y1 - y0)
        if e - s <= leaf_size or depth[nd] >= _MAX_DEPTH or ext == 0.0:
            lo = s  # leaf: targets first
            for i in range(s, e):
                if perm[i] < n_targets:
                    if i != lo:
                        xs[lo], xs[i] = xs[i], xs[lo]
                        ys[lo], ys[i] = ys[i], ys[lo]
                        qs[lo], qs[i] = qs[i], qs[lo]
                        perm[lo], perm[i] = perm[i], perm[lo]
                    lo += 1
            n_tgt[nd] = lo - s
            continue
        mx = 0.5 * (x0 + x1)
        my = 0.5 * (y0 + y1)
        cut_x = 2.0 * (x1 - x0) >= ext  # never cut a side shorter than half the longer one
        cut_y = 2.0 * (y1 - y0) >= ext
        cnt[:] = 0
        for i in range(s, e):
            k = (1 if cut_x and xs[i] >= mx else 0) + (2 if cut_y and ys[i] >= my else 0)
            quad[i] = k
            cnt[k] += 1
        acc = s
        for k in range(4):
            pos[k] = acc
            acc += cnt[k]
        for i in range(s, e):
            k = quad[i]
            j = pos[k]
            pos[k] = j + 1
            bx[j] = xs[i]
            by[j] = ys[i]
            bq[j] = qs[i]
            bp[j] = perm[i]
        xs[s:e] = bx[s:e]
        ys[s:e] = by[s:e]
        qs[s:e] = bq[s:e]
        perm[s:e] = bp[s:e]
        for k in range(4):
            if cnt[k] == 0:
                continue
            if count == cap:
                cap *= 2
                start = _grow(start, cap)
                end = _grow(end, cap)
                n_tgt = _grow(n_tgt, cap)
                children = _grow(children, cap)
                children[count:] = -1
                depth = _grow(depth, cap)
                nb = np.empty((cap, 4))
                nb[:count] = box[:count]
                box = nb
            c = count
            count += 1
            end[c] = pos[k]
            start[c] = pos[k] - cnt[k]
            n_tgt[c] = 0
            depth[c] = depth[nd] + 1
            _bounds(xs, ys, pos[k] - cnt[k], pos[k], box[c])
            children[nd, k] = c
            stack[top] = c
            top += 1
    # target counts of internal cells (children have larger indices), centres and radii
    centre = np.empty(count, dtype=np.complex128)
    radius = np.empty(count)
    scale = np.empty(count)
    for nd in range(count - 1, -1, -1):
        t = 0
        internal = False
        for k in range(4):
            c = children[nd, k]
            if c >= 0:
                internal = True
                t += n_tgt[c]
        if internal:
            n_tgt[nd] = t
        mx = 0.5 * (box[nd, 0] + box[nd, 1])
        my = 0.5 * (box[nd, 2] + box[nd, 3])
        r2 = 0.0
        for i in range(start[nd], end[nd]):
            r2 = max(r2, (xs[i] - mx) ** 2 + (ys[i] - my) ** 2)
        centre[nd] = complex(mx, my)
        radius[nd] = np.sqrt(r2)
        scale[nd] = radius[nd] if r2 > 0.0 else _TINY
    return (xs, ys, qs, perm, start[:count].copy(), end[:count].copy(), n_tgt[:count].copy(),
            children[:count].copy(), centre, radius, scale)
