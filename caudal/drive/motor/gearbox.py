"""The gear ratio of one drive scheme: the search for the ratio with the least battery energy.

:func:`optimal_gear_ratio` searches log-spaced windows of ratios around :func:`ratio_scale`
within :data:`GEAR_RATIO_LIMITS`, drops the ratios whose energy round-off cannot resolve, and
refines the least one (Brent), on the battery energies of :mod:`caudal.drive.motor.model`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize_scalar

from caudal.drive.motor.model import (
    JointMotion,
    Motor,
    _battery_terms,
    _cycle_energy,
    battery_energies,
)

FloatArray = NDArray[np.float64]

__all__ = ["ratio_scale", "GEAR_RATIO_LIMITS", "FLAT", "RESOLVED", "optimal_gear_ratio"]


def ratio_scale(jm: JointMotion, motor: Motor) -> float:
    """A natural gear ratio to centre the search on [-] or [rad/m].

    ``sqrt(M / J)`` with the effective load mass ``M = s rms(G) / rms(x_a'')``; without rotor
    inertia, the ratio that balances copper loss against viscous friction, else 1.
    """
    load = motor.span * float(np.sqrt(np.mean(jm.load**2)))
    acc = float(np.sqrt(np.mean(jm.acceleration**2)))
    vel = float(np.sqrt(np.mean(jm.velocity**2)))
    if motor.rotor_inertia > 0 and acc > 0 and load > 0:
        return float(np.sqrt(load / acc / motor.rotor_inertia))
    if motor.viscous_friction > 0 and vel > 0 and load > 0 and motor.resistance > 0:
        k = motor.torque_constant
        return float((motor.resistance * load**2 / (k**2 * motor.viscous_friction
                                                      * vel**2)) ** 0.25)
    return 1.0


GEAR_RATIO_LIMITS = (1e-6, 1e9)
"""Least and largest gear ratio any search tries [-] or [rad/m]; the largest is the
``gear_ratio`` key's own bound. A search that ends on one of them has found no optimum: nothing
in the motor model (rotor inertia, friction) stops the battery energy falling further."""


def _grid(centre: float, decades: float, points: int) -> FloatArray:
    """Natural logs of a window of ratios, ``centre +- decades`` clipped to the limits."""
    ln10 = np.log(10.0)
    lo, hi = (float(np.log(v)) for v in GEAR_RATIO_LIMITS)
    logs = centre + np.linspace(-decades, decades, points) * ln10
    if logs[0] < lo or logs[-1] > hi:
        logs = np.linspace(max(lo, float(logs[0])), min(hi, float(logs[-1])), points)
    return np.asarray(logs, dtype=float)


FLAT = 1e-9
"""Relative difference of battery energies below which a search cannot tell them apart."""


def _least(energies: FloatArray) -> int:
    """Index of the least energy; an edge of the grid if it is within :data:`FLAT` of it (an
    energy still falling, or flat, towards that edge has no optimum inside the window)."""
    i = int(np.argmin(energies))
    near = energies <= energies[i] + FLAT * abs(energies[i])
    if near[-1]:
        return energies.size - 1
    return 0 if near[0] else i


RESOLVED = 1e3
"""How many rounding errors of the summed power magnitudes a battery energy may carry before a
ratio search no longer trusts it (:func:`_resolved`)."""


def _resolved(jm: JointMotion, motor: Motor, ratios: FloatArray) -> FloatArray:
    """:func:`battery_energies` at ``ratios``, +inf where round-off cannot resolve them.

    The energy is a sum over the cycle of powers whose magnitudes ``|tau omega| + R i^2`` can
    dwarf it: the rotor's inertial power grows as n^2 and cancels over a cycle only in exact
    arithmetic. Where :data:`RESOLVED` rounding errors of the magnitudes' sum exceed
    :data:`FLAT` of the least such sum on the grid (the best-conditioned ratio's, about the
    energy itself) the comparison of energies is noise (an ideal, fully
    regenerating drive is indifferent to n, and its search would walk to a ratio of 1e8 where
    the energy is a rounding error of 1e15 J), so those ratios are not candidates."""
    ratio = np.atleast_1d(np.asarray(ratios, float))[:, None]
    power, magnitude = _battery_terms(jm.velocity, jm.acceleration, jm.load, motor, ratio)
    energies = _cycle_energy(jm, motor, power)
    total = magnitude.sum(axis=1) * jm.dt
    noise = RESOLVED * np.finfo(float).eps * total
    return np.where(noise <= FLAT * float(np.min(total)), energies, np.inf)


def optimal_gear_ratio(
    jm: JointMotion, motor: Motor, *, decades: float = 3.0, points: int = 49
) -> tuple[float, bool]:
    """Gear ratio minimising the battery energy, and whether it lies on a limit of the search.

    Parameters
    ----------
    jm : JointMotion
    motor : Motor
        Its ``gear_ratio`` is ignored.
    decades : float, optional
        The search starts on ``ratio_scale * 10**[-decades, decades]``; while the least grid
        point is on an edge of the window that is not a limit of :data:`GEAR_RATIO_LIMITS`,
        the window moves that way (overlapping the last by half a decade).
    points : int, optional
        Log-spaced grid points of a window before the local (Brent) refinement.

    Returns
    -------
    ratio : float
        [-] or [rad/m].
    at_bound : bool
        True when the best ratio is a limit of :data:`GEAR_RATIO_LIMITS` (e.g. no rotor inertia
        and no friction: the copper loss falls for ever with n).

    Notes
    -----
    Every scheme of a joint is priced by this one search, so that a spring's saving is never
    an artefact of a search that stopped earlier for the rigid drive.
    """
    lo, hi = (float(np.log(v)) for v in GEAR_RATIO_LIMITS)
    shift = (2.0 * decades - 1.0) * np.log(10.0)
    centre = float(np.clip(np.log(ratio_scale(jm, motor)), lo, hi))
    for _ in range(int(np.ceil((hi - lo) / shift)) + 2):
        logs = _grid(centre, decades, points)
        energies = _resolved(jm, motor, np.exp(logs))
        i = _least(energies)
        if not np.isfinite(energies[i]) or any(
                0 <= k < points and not np.isfinite(energies[k]) for k in (i - 1, i + 1)):
            return float(np.exp(logs[i])), True  # at the edge of what round-off resolves
        if i == 0 and logs[0] > lo:
            centre = float(logs[0]) - shift / 2
        elif i == points - 1 and logs[-1] < hi:
            centre = float(logs[-1]) + shift / 2
        else:
            break
    if i in (0, points - 1):
        return float(np.exp(logs[i])), True
    result = minimize_scalar(
        lambda s: float(battery_energies(jm, motor, [np.exp(s)])[0]),
        bounds=(logs[i - 1], logs[i + 1]),
        method="bounded",
        options={"xatol": 1e-10},
    )
    best = float(np.exp(result.x)) if result.fun <= energies[i] else float(np.exp(logs[i]))
    return best, False
