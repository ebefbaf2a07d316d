"""What the battery pays: a DC motor and gearbox driving one joint, and the best gear ratio.

The joint's actuator moves with position ``x_a`` [m or rad] and applies the load ``G`` [N/m or
N m/m] (per metre of span, as caudal's 2-D loads; the fin's span s [m] turns them into a force
[N] or torque [N m]; a fin's run, whose loads are already the whole fin's, is priced with
s = 1 m: :func:`carrying`). A gearbox of ratio n (motor angle per joint angle [-], or per metre
of sway [rad/m]) and efficiency eta joins it to a DC motor (torque constant K_t [N m/A], winding
resistance R [ohm], rotor inertia J [kg m^2], Coulomb friction tau_c [N m], viscous friction
b [N m s/rad]). At each instant

    omega_m = n x_a'                                         motor speed [rad/s]
    tau_g   = s G / (n eta)   if s G x_a' >= 0  (driving)
            = s G eta_b / n   otherwise         (back-driven; eta_b = eta unless given)
    tau     = tau_g + J n x_a'' + tau_c sign(omega_m) + b omega_m
    i = tau / K_t,   V = R i + K_t omega_m,   P_e = V i       (inductance neglected)

and the battery delivers ``max(P_e, 0)`` and takes back ``regeneration * max(-P_e, 0)``. Over a
cycle ``P_e = tau omega_m + R i^2`` splits exactly into

    mechanical (s G x_a') + gear loss (tau_g omega_m - s G x_a') + friction (tau_c |omega_m|
    + b omega_m^2) + copper (R i^2) + rotor (J n^2 x_a'' x_a', zero over a cycle),

so ``battery = mechanical + copper + friction + gear + braking + tuning`` where
``braking = (1 - regeneration) * (negative electrical energy)`` is what a drive that cannot
regenerate dumps, and ``tuning`` what a spring-tuning mechanism draws (given by the caller:
:mod:`caudal.drive.search` divides its positive work by the rigid drive's efficiency). The
motor torque is evaluated at the nodes of the periodic cycle grid with spectral derivatives
(exact for a band-limited motion, and skew-symmetric, so the rotor term sums to zero to
round-off) and integrated by the rectangle rule, which is the trapezoid rule for a periodic
signal. A schedule with kinks (the linear
programmes' optima) has its rotor torque resolved only to the grid.

For a pure inertia load ``s G = M x''`` with ideal gear and no friction the copper loss is least
at ``n* = sqrt(M / J)`` (Pasch and Seering 1984, "On the drive systems for high-performance
machines", J. Mech. Trans. Autom. Des. 106).

The motor model is in :mod:`caudal.drive.motor.model`, the accounting of a scheme's battery
energy in :mod:`caudal.drive.motor.battery` and the gear-ratio search in
:mod:`caudal.drive.motor.gearbox`; their public names are re-exported here.
"""

from __future__ import annotations

from caudal.drive.motor.battery import (
    LIMIT_MEASURES,
    ElectricalEnergy,
    electrical_energy,
    exceeded_text,
    limit_flags,
)
from caudal.drive.motor.gearbox import (
    FLAT,
    GEAR_RATIO_LIMITS,
    RESOLVED,
    optimal_gear_ratio,
    ratio_scale,
)
from caudal.drive.motor.model import (
    LIMITS,
    JointMotion,
    Motor,
    MotorSignals,
    battery_energies,
    battery_power,
    carrying,
    joint_motion,
    motor_signals,
)

__all__ = [
    "LIMITS",
    "Motor",
    "carrying",
    "ElectricalEnergy",
    "JointMotion",
    "joint_motion",
    "battery_power",
    "battery_energies",
    "electrical_energy",
    "LIMIT_MEASURES",
    "limit_flags",
    "exceeded_text",
    "MotorSignals",
    "motor_signals",
    "ratio_scale",
    "GEAR_RATIO_LIMITS",
    "FLAT",
    "RESOLVED",
    "optimal_gear_ratio",
]
