"""The fin's mean surface as a lattice of vortex rings, in the fin's own frame.

Body frame (docs/conventions.md, extended to 3-D): x forward along the chord, y the mean
surface's normal (lateral), z spanwise from mid-span; origin at the pivot, which lies at the
fraction ``b*`` of every local chord behind its leading edge (as the lifting line's strips).
Chordwise panels are uniform; spanwise panel edges are cosine-spaced across the whole span,
``z_j = -(b/2) cos(pi j / n_s)``, so that the panels shrink towards both tips where the load
falls to zero. Each ring lies a quarter panel aft of its panel (its front leg on the panel's
quarter line, the last row's back leg a quarter panel behind the trailing edge, or
``wake_start`` behind it, where the unsteady march starts its wake) and its collocation point
is on the panel's three-quarter line (Katz and Plotkin, sec. 12.3).

Across the span the collocation point sits by default at the panel's *angular* midpoint,
``z = -(b/2) cos(pi (j + 1/2) / n_s)`` (the rule that goes with cosine spacing, as Multhopp's
stations do), on the panel's three-quarter line interpolated linearly between its two edges.
The panel's span midpoint (``collocation="midpoint"``, PteraSoftware's rule) puts the thin
tip panels' points too far inboard: the lift slope then carries an error of order
``1 / n_s`` (+4.6 % at AR 1 on 12 x 24 panels, +1.2 % on 12 x 96), where the angular rule is
within 0.03 % of the same limit from 12 spanwise panels on (docs/theory.md, section 11).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from caudal.flow.lattice.kernels import ring_velocities
from caudal.flow.planform import Planform

__all__ = ["COLLOCATION_RULES", "Lattice", "build_lattice", "with_wake_start"]

COLLOCATION_RULES = ("angular", "midpoint")
"""Where across a panel's span its collocation point lies (module notes)."""

FloatArray = NDArray[np.float64]
IntArray = NDArray[np.int64]


@dataclass(frozen=True)
class Lattice:
    """A rigid fin's ring lattice in its own frame (module notes); rings numbered row-major,
    chordwise row ``i`` (0 at the leading edge), spanwise column ``j``.

    Attributes
    ----------
    planform : Planform
    pivot : float
        b* [-], the pivot's fraction of each chord behind the leading edge.
    chordwise, spanwise : int
        Panels along the chord and the span.
    grid : ndarray (chordwise + 1, spanwise + 1, 3)
        Ring corners [m].
    collocation, normal, area, center : ndarray (rings, 3)
        Collocation points [m], unit normals, vector areas [m^2] and centres [m] of the rings.
    legs : ndarray (segments, 2, 3)
        Unique bound segments' end points [m]; ``leg_plus``/``leg_minus`` the rings whose
        circulation each carries with + and - (-1: none); ``leg_te`` the trailing-edge column
        of a segment shared with the newest wake ring (-1: none).
    collocation_rule : str
        The rule of :data:`COLLOCATION_RULES` the points follow.
    wake_start : float or None
        How far [m] behind the trailing edge the trailing-edge rings' back legs lie (where
        the wake starts); None: a quarter of the local panel (the steady lattice's rule).
    """

    planform: Planform
    pivot: float
    chordwise: int
    spanwise: int
    grid: FloatArray
    collocation: FloatArray
    normal: FloatArray
    area: FloatArray
    center: FloatArray
    legs: FloatArray
    leg_plus: IntArray
    leg_minus: IntArray
    leg_te: IntArray
    collocation_rule: str = "angular"
    wake_start: float | None = None

    @property
    def rings(self) -> int:
        return self.chordwise * self.spanwise

    @property
    def shed(self) -> FloatArray:
        """The trailing-edge rings' back corners [m] (where the wake starts)."""
        return np.ascontiguousarray(self.grid[-1])

    def influence(self) -> FloatArray:
        """Normal velocity at each collocation point of each ring at unit circulation [1/m]."""
        v = ring_velocities(self.collocation, self.grid)
        return np.einsum("prk,pk->pr", v, self.normal)

    def leg_velocities(self) -> FloatArray:
        """Velocity [1/m] at each bound segment's midpoint of each ring at unit circulation."""
        mids = np.ascontiguousarray(0.5 * (self.legs[:, 0] + self.legs[:, 1]))
        return ring_velocities(mids, self.grid)


def _surface(planform: Planform, pivot: float, xi: FloatArray, z: FloatArray) -> FloatArray:
    """Points [m] at chord fractions ``xi`` (rows) behind the leading edge and spans ``z``."""
    chord = planform.chord(z)
    x = pivot * chord[None, :] - xi[:, None] * chord[None, :]
    out = np.zeros((xi.size, z.size, 3))
    out[:, :, 0] = x
    out[:, :, 2] = z[None, :]
    return out


def build_lattice(planform: Planform, pivot: float, chordwise: int, spanwise: int,
                  collocation: str = "angular", wake_start: float | None = None) -> Lattice:
    """The ring lattice of a fin (module notes).

    Parameters
    ----------
    planform : Planform
    pivot : float
        b* [-] in [0, 1].
    chordwise, spanwise : int
        Panels along the chord (>= 1) and the span (>= 2).
    collocation : {"angular", "midpoint"}
        Where across each panel's span its collocation point lies (module notes).
    wake_start : float or None
        Distance [m] (>= 0) behind the trailing edge of the trailing-edge rings' back legs,
        along the chord; None: a quarter of the local panel (module notes).
    """
    if chordwise < 1 or spanwise < 2:
        raise ValueError("a lattice needs at least 1 chordwise and 2 spanwise panels")
    if collocation not in COLLOCATION_RULES:
        raise ValueError(f"collocation must be one of {COLLOCATION_RULES}, not {collocation!r}")
    if wake_start is not None and not wake_start >= 0:
        raise ValueError(f"wake_start must be >= 0 [m], not {wake_start!r}")
    nc, ns = chordwise, spanwise
    z = -0.5 * planform.span * np.cos(np.pi * np.arange(ns + 1) / ns)
    grid = _surface(planform, pivot, (np.arange(nc + 1) + 0.25) / nc, z)
    if wake_start is not None:
        grid[-1] = _surface(planform, pivot, np.ones(1), z)[0]
        grid[-1, :, 0] -= wake_start
    panels = _surface(planform, pivot, np.arange(nc + 1) / nc, z)
    three_quarter = _surface(planform, pivot, (np.arange(nc) + 0.75) / nc, z)
    if collocation == "angular":
        across = -0.5 * planform.span * np.cos(np.pi * (np.arange(ns) + 0.5) / ns)
        t = ((across - z[:-1]) / np.diff(z))[None, :, None]
    else:
        t = np.full((1, ns, 1), 0.5)
    points = (1.0 - t) * three_quarter[:, :-1] + t * three_quarter[:, 1:]
    f0, f1, b0, b1 = grid[:-1, :-1], grid[:-1, 1:], grid[1:, :-1], grid[1:, 1:]
    area = 0.5 * np.cross(b1 - f0, f1 - b0)
    center = 0.25 * (panels[:-1, :-1] + panels[:-1, 1:] + panels[1:, :-1] + panels[1:, 1:])
    normal = np.zeros((nc * ns, 3))
    normal[:, 1] = 1.0
    legs, plus, minus, te = _segments(grid, wake_start is None)
    return Lattice(planform, pivot, nc, ns, grid, points.reshape(-1, 3), normal,
                   area.reshape(-1, 3), center.reshape(-1, 3), legs, plus, minus, te,
                   collocation, None if wake_start is None else float(wake_start))


def with_wake_start(lattice: Lattice, wake_start: float | None) -> Lattice:
    """The same fin with its trailing-edge rings' back legs ``wake_start`` [m] behind the
    trailing edge (:func:`build_lattice`)."""
    return build_lattice(lattice.planform, lattice.pivot, lattice.chordwise, lattice.spanwise,
                         lattice.collocation_rule, wake_start)


def _segments(grid: FloatArray, back_legs: bool = True
              ) -> tuple[FloatArray, IntArray, IntArray, IntArray]:
    """The unique segments of a ring grid and the rings whose circulations they carry (the
    traversal of :mod:`caudal.flow.lattice.kernels`); ``back_legs``: with the trailing-edge
    rings' back legs (which the newest wake ring shares)."""
    nc, ns = grid.shape[0] - 1, grid.shape[1] - 1
    legs, plus, minus, te = [], [], [], []
    # spanwise, +z: the back leg of ring (i-1, j), the front of (i, j)
    for i in range(nc + 1 if back_legs else nc):
        for j in range(ns):
            legs.append((grid[i, j], grid[i, j + 1]))
            plus.append((i - 1) * ns + j if i > 0 else -1)
            minus.append(i * ns + j if i < nc else -1)
            te.append(j if i == nc else -1)
    for i in range(nc):  # chordwise, aft: ring (i, j) with +, ring (i, j-1) with -
        for j in range(ns + 1):
            legs.append((grid[i, j], grid[i + 1, j]))
            plus.append(i * ns + j if j < ns else -1)
            minus.append(i * ns + j - 1 if j > 0 else -1)
            te.append(-1)
    return (np.array(legs, dtype=float), np.array(plus, dtype=np.int64),
            np.array(minus, dtype=np.int64), np.array(te, dtype=np.int64))
