"""The steady vortex lattice: a fin at a fixed angle of attack with a flat wake along the
stream, the wake's circulation that of the trailing-edge rings (the steady Kutta condition);
the lift from the Kutta-Joukowski force on the bound segments (Katz and Plotkin, sec. 12.3).

It shares the fin's lattice and kernels with the unsteady march
(:func:`caudal.flow.lattice.unsteady.simulate_lattice`), whose long-time limit after an
impulsive start it is: a second route to the same number.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from caudal.flow.lattice.kernels import grid_velocity, ring_velocities
from caudal.flow.lattice.mesh import Lattice

__all__ = ["SteadyLattice", "steady_lattice"]

WAKE_CHORDS = 1e4
"""Length of the steady wake [root chords]: its end's influence on the fin is ~1e-8 of the
trailing legs'."""


@dataclass(frozen=True)
class SteadyLattice:
    """The steady lattice at angle of attack ``alpha`` [rad]: ``lift_coefficient`` C_L on the
    planform area, ``drag_coefficient`` C_Di (induced), ``gamma`` [m^2/s] the rings'
    circulations at unit speed."""

    alpha: float
    lift_coefficient: float
    drag_coefficient: float
    gamma: np.ndarray

    @property
    def lift_slope(self) -> float:
        """C_L / alpha [1/rad]."""
        return self.lift_coefficient / self.alpha


def steady_lattice(lattice: Lattice, alpha: float) -> SteadyLattice:
    """Solve the fin of ``lattice`` at the angle of attack ``alpha`` [rad] (!= 0) in a unit
    stream of unit density (coefficients do not depend on either)."""
    if alpha == 0.0:
        raise ValueError("alpha must be non-zero (the lift slope is C_L / alpha)")
    onset = np.array([-math.cos(alpha), math.sin(alpha), 0.0])  # fluid relative to the fin
    shed = lattice.shed
    wake = np.stack([shed, shed + WAKE_CHORDS * lattice.planform.root_chord * onset])
    ns = lattice.spanwise
    te = slice(lattice.rings - ns, lattice.rings)
    matrix = lattice.influence()
    wake_unit = ring_velocities(lattice.collocation, wake)  # (points, ns, 3)
    matrix[:, te] += np.einsum("prk,pk->pr", wake_unit, lattice.normal)
    gamma = np.linalg.solve(matrix, -lattice.normal @ onset)
    mids = np.ascontiguousarray(0.5 * (lattice.legs[:, 0] + lattice.legs[:, 1]))
    velocity = (onset + np.einsum("lrk,r->lk", lattice.leg_velocities(), gamma)
                + grid_velocity(mids, wake, gamma[te][None, :], 1))
    strength = (np.where(lattice.leg_plus >= 0, gamma[lattice.leg_plus], 0.0)
                - np.where(lattice.leg_minus >= 0, gamma[lattice.leg_minus], 0.0)
                - np.where(lattice.leg_te >= 0, gamma[te][lattice.leg_te], 0.0))
    force = np.sum(strength[:, None] * np.cross(velocity,
                                                lattice.legs[:, 1] - lattice.legs[:, 0]), axis=0)
    q_s = 0.5 * lattice.planform.area
    lift = force @ np.array([math.sin(alpha), math.cos(alpha), 0.0])
    drag = force @ onset
    return SteadyLattice(alpha, float(lift / q_s), float(drag / q_s), gamma)
