"""Far-wake management: amalgamation of neighbouring vortices far downstream.

Two vortices of the same sign, ``Gamma_j`` at ``z_j`` and ``Gamma_k`` at ``z_k``, are replaced by
one of circulation ``Gamma_j + Gamma_k`` at their circulation centroid.  This conserves the total
circulation and the first moment ``sum Gamma z`` (hence the wake's linear impulse) exactly; the
first error is quadrupolar.  Its velocity at the body, distance ``d`` away, is about

    e = |Gamma_j Gamma_k / (Gamma_j + Gamma_k)| |z_j - z_k|^2 / (2 pi d^3),

and a pair is merged when ``e < tolerance * U`` and both vortices are at least ``min_distance``
chords from the pivot (after Spalart 1988, "Vortex methods for separated flows", NASA TM 100068).
Only vortices adjacent in shedding order are candidates, so a pass costs O(N).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numba
import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from caudal.flow.kinematics import Pose


@dataclass(frozen=True)
class MergeSettings:
    """Amalgamation parameters.

    Parameters
    ----------
    min_distance : float
        Vortices nearer the pivot than this many chords are never merged [-].
    tolerance : float
        Allowed velocity error at the body as a fraction of the forward speed [-].
    speed : float
        Forward speed U [m/s] that scales the tolerance.
    """

    min_distance: float = 3.0
    tolerance: float = 1e-4
    speed: float = 1.0


@numba.njit(cache=True)
def _merge_pass(x: NDArray[np.float64], y: NDArray[np.float64], g: NDArray[np.float64],
                px: float, py: float, dmin: float, limit: float
                ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], int]:
    ox, oy, og, merged, _ = merge_pass_marked(x, y, g, px, py, dmin, limit)
    return ox, oy, og, merged


@numba.njit(cache=True)
def merge_pass_marked(x: NDArray[np.float64], y: NDArray[np.float64], g: NDArray[np.float64],
                      px: float, py: float, dmin: float, limit: float
                      ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64],
                                 int, NDArray[np.int64]]:  # pragma: no cover - compiled
    """One amalgamation pass over positions ``x``, ``y`` [m] and circulations ``g``
    [m^2/s] (shedding order) about the pivot ``px``, ``py`` [m]: the merged wake, how many
    were absorbed and, for each vortex of the merged wake, the index of the first of the pair it
    replaces (-1 for a vortex kept as it was)."""
    n = x.size
    ox = np.empty(n)
    oy = np.empty(n)
    og = np.empty(n)
    starts = np.empty(n, np.int64)
    m = 0
    j = 0
    merged = 0
    while j < n:
        if j + 1 < n and g[j] * g[j + 1] > 0.0:
            dj = np.hypot(x[j] - px, y[j] - py)
            dk = np.hypot(x[j + 1] - px, y[j + 1] - py)
            d = min(dj, dk)
            if d > dmin:
                gs = g[j] + g[j + 1]
                sep2 = (x[j] - x[j + 1]) ** 2 + (y[j] - y[j + 1]) ** 2
                err = abs(g[j] * g[j + 1] / gs) * sep2 / (2.0 * np.pi * d**3)
                if err < limit:
                    ox[m] = (g[j] * x[j] + g[j + 1] * x[j + 1]) / gs
                    oy[m] = (g[j] * y[j] + g[j + 1] * y[j + 1]) / gs
                    og[m] = gs
                    starts[m] = j
                    m += 1
                    j += 2
                    merged += 1
                    continue
        ox[m] = x[j]
        oy[m] = y[j]
        og[m] = g[j]
        starts[m] = -1
        m += 1
        j += 1
    return ox[:m], oy[:m], og[:m], merged, starts[:m]


def merge_wake(z: NDArray[np.complex128], gamma: NDArray[np.float64], pose: Pose, chord: float,
               settings: MergeSettings
               ) -> tuple[NDArray[np.complex128], NDArray[np.float64], int]:
    """One amalgamation pass over the wake (shedding order).

    Parameters
    ----------
    z : ndarray of complex
        Inertial vortex positions [m], oldest first.
    gamma : ndarray
        Circulations [m^2/s].
    pose : Pose
        Current body pose (its pivot is the distance reference).
    chord : float
        Chord [m].
    settings : MergeSettings

    Returns
    -------
    z, gamma : ndarray
        The merged wake.
    merged : int
        Number of vortices absorbed in this pass.
    """
    if z.size < 2:
        return z, gamma, 0
    x, y, g, k = _merge_pass(np.ascontiguousarray(z.real), np.ascontiguousarray(z.imag),
                             np.ascontiguousarray(gamma), pose.pivot.real, pose.pivot.imag,
                             settings.min_distance * chord, settings.tolerance * settings.speed)
    return x + 1j * y, g, int(k)
