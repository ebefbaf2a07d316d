"""The unsteady vortex lattice: a rigid fin swaying and yawing about its pivot axis, a ring of
wake shed behind every trailing-edge ring at every step (Katz and Plotkin, sec. 13.12).

The fin's mean surface is the lattice of :mod:`caudal.flow.lattice.mesh`; it moves as the 2-D
foil does (:mod:`caudal.flow.kinematics`, docs/conventions.md): the pivot advances at ``U`` in
+X and sways by ``h(t)`` in Y, the fin yaws by ``theta(t)`` about the spanwise axis through the
pivot, the fluid at rest at infinity. The wake's corners stay where they are shed (convected
with the free stream, no roll-up); each wake ring keeps the circulation its trailing-edge ring
had when it was shed. The wake starts :data:`SHED_FRACTION` of the step's travel ``U dt``
behind the trailing edge (the trailing-edge rings' back legs, rebuilt for the time step by
:func:`caudal.flow.lattice.mesh.with_wake_start`); those legs belong to the wake, so they carry
no force, and the newest ring's ``-rho dGamma/dt A`` is taken over its whole area (the rate of
its impulse). The influence matrix is the same at every step (the fin is rigid in its
own frame), so it is inverted once; each step solves only its right-hand side, all inside
:func:`caudal.flow.lattice.kernels.march`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from caudal.flow.kinematics import Motion
from caudal.flow.lattice.kernels import march
from caudal.flow.lattice.mesh import Lattice, with_wake_start

__all__ = ["LatticeRun", "SHED_FRACTION", "simulate_lattice"]

FloatArray = NDArray[np.float64]

SHED_FRACTION = 0.35
"""Where the wake starts: the trailing-edge rings' back legs lie this fraction of the distance
``U dt`` travelled in a step behind the trailing edge (Katz and Plotkin, sec. 13.12, advise 0.2
to 0.3). It sets the error in the time step: on the paper's motion at 6-12 chordwise panels
0.25 approaches the limit from below, 0.45 from above, and 0.35 is within 1 % of it from 40 to
320 steps per cycle (docs/theory.md, section 11)."""


@dataclass(frozen=True)
class LatticeRun:
    """The histories of a lattice run (whole fin, SI units).

    ``time`` [s]; ``heave``, ``heave_velocity``, ``heave_acceleration`` [m, m/s, m/s^2];
    ``pitch``, ``pitch_velocity``, ``pitch_acceleration`` [rad, rad/s, rad/s^2]; ``force_x`` X
    (thrust) and ``force_y`` Y (side force) [N], inertial axes; ``moment`` M [N m] about the
    pivot, counter-clockwise; ``impulse`` [N s] the fluid's linear impulse (X + iY) over the
    bound and wake rings; ``gamma`` [m^2/s] the rings' circulations ``(steps, rings)``.
    """

    lattice: Lattice
    time: FloatArray
    heave: FloatArray
    heave_velocity: FloatArray
    heave_acceleration: FloatArray
    pitch: FloatArray
    pitch_velocity: FloatArray
    pitch_acceleration: FloatArray
    force_x: FloatArray
    force_y: FloatArray
    moment: FloatArray
    impulse: NDArray[np.complex128]
    gamma: FloatArray

    @property
    def power(self) -> FloatArray:
        """Input power P = -(Y dh/dt + M dtheta/dt) [W] (Eq. 4, the whole fin)."""
        return -(self.force_y * self.heave_velocity + self.moment * self.pitch_velocity)


def simulate_lattice(lattice: Lattice, motion: Motion, speed: float, density: float,
                     time_step: float, steps: int,
                     shed_fraction: float | None = SHED_FRACTION) -> LatticeRun:
    """March the fin of ``lattice`` through ``motion`` (module notes).

    Parameters
    ----------
    lattice : Lattice
    motion : Motion
        Sway and yaw of the pivot (exact derivatives).
    speed, density : float
        U [m/s] (> 0), rho [kg/m^3] (> 0).
    time_step : float
        dt [s] (> 0); the instants are ``0, dt, ..., (steps - 1) dt``.
    steps : int
        Number of instants (>= 2).
    shed_fraction : float or None
        Where the wake starts behind the trailing edge, as a fraction of ``U dt``
        (:data:`SHED_FRACTION`); None keeps ``lattice`` as built (the trailing-edge rings a
        quarter panel long behind the trailing edge, the earlier rule, whose answer depends
        on ``U dt`` over the panel's length).
    """
    if not (speed > 0 and density > 0 and time_step > 0 and steps >= 2):
        raise ValueError("speed, density and time step must be > 0 and steps >= 2")
    if shed_fraction is not None and not 0 < shed_fraction <= 1:
        raise ValueError(f"shed_fraction must be in (0, 1], not {shed_fraction!r}")
    if shed_fraction is not None:
        lattice = with_wake_start(lattice, shed_fraction * speed * time_step)
    t = np.arange(steps, dtype=np.float64) * float(time_step)
    state = motion.state(t)
    matrix = lattice.influence()
    inverse = np.asarray(np.linalg.inv(matrix), dtype=np.float64)
    gamma, force, moment, impulse = march(
        lattice.collocation, lattice.normal, lattice.area, lattice.center, lattice.shed,
        lattice.legs, lattice.leg_plus, lattice.leg_minus, lattice.leg_te,
        lattice.leg_velocities(), inverse, t, state.heave, state.heave_velocity, state.pitch,
        state.pitch_velocity, float(speed), float(density))
    return LatticeRun(lattice, t, state.heave, state.heave_velocity, state.heave_acceleration,
                      state.pitch, state.pitch_velocity, state.pitch_acceleration,
                      force[:, 0], force[:, 1], moment, impulse[:, 0] + 1j * impulse[:, 1],
                      gamma)
