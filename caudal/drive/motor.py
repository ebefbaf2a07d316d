"""What the battery pays: a DC motor and gearbox driving one joint, and the best gear ratio.

The joint's actuator moves with position ``x_a`` [m or rad] and applies the load ``G`` [N/m or
N m/m] (per metre of span, as caudal's 2-D loads; the fin's span s [m] turns them into a force
[N] or torque [N m]). A gearbox of ratio n (motor angle per joint angle [-], or per metre of sway
[rad/m]) and efficiency eta joins it to a DC motor (torque constant K_t [N m/A], winding
resistance R [ohm], rotor inertia J [kg m^2], Coulomb friction tau_c [N m], viscous friction
b [N m s/rad]). At each instant

    omega_m = n x_a'                                         motor speed [rad/s]
    tau_g   = s G / (n eta)   if s G x_a' >= 0  (driving)
            = s G eta / n     otherwise         (back-driven)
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
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize_scalar

from caudal.drive.compliance import spectral_derivative

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Motor:
    """DC motor, gearbox and fin span of one joint.

    Attributes
    ----------
    torque_constant : float
        K_t [N m/A] (> 0).
    resistance : float
        Winding resistance R [ohm] (>= 0).
    span : float
        Fin span s [m] (> 0): the joint carries s times caudal's per-metre load.
    gear_ratio : float or None
        n [-] for the yaw joint, [rad/m] for the sway joint (> 0); None for the optimal ratio.
    rotor_inertia : float
        J [kg m^2] (>= 0), reflected as J n^2.
    friction_torque : float
        Coulomb friction at the motor tau_c [N m] (>= 0).
    viscous_friction : float
        Viscous friction at the motor b [N m s/rad] (>= 0).
    gear_efficiency : float
        eta in (0, 1], applied in both directions of power flow.
    regeneration : float
        Fraction of negative electrical power the battery takes back, in [0, 1] (0: the
        founding paper's drive, which cannot regenerate).
    """

    torque_constant: float
    resistance: float
    span: float
    gear_ratio: float | None = None
    rotor_inertia: float = 0.0
    friction_torque: float = 0.0
    viscous_friction: float = 0.0
    gear_efficiency: float = 1.0
    regeneration: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if value is not None and not np.isfinite(value):
                raise ValueError(f"{f.name} must be finite (got {value!r})")
        checks = {
            "torque_constant": self.torque_constant > 0,
            "resistance": self.resistance >= 0,
            "span": self.span > 0,
            "gear_ratio": self.gear_ratio is None or self.gear_ratio > 0,
            "rotor_inertia": self.rotor_inertia >= 0,
            "friction_torque": self.friction_torque >= 0,
            "viscous_friction": self.viscous_friction >= 0,
            "gear_efficiency": 0 < self.gear_efficiency <= 1,
            "regeneration": 0 <= self.regeneration <= 1,
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"{name} out of range (got {getattr(self, name)!r})")


@dataclass(frozen=True)
class ElectricalEnergy:
    """Battery energy of one drive scheme over one cycle, and what sizes its motor.

    Attributes
    ----------
    energy : float
        Battery energy per cycle [J] = drawn - recovered.
    drawn, recovered : float
        Energy the battery delivers, and takes back, per cycle [J].
    mechanical : float
        Net work of the actuator on its joint per cycle, ``s integral G x_a' dt`` [J].
    copper_loss, friction_loss, gear_loss, braking_loss : float
        Losses per cycle [J]: ``R i^2``; Coulomb and viscous friction; gearbox; negative
        electrical energy that is not regenerated.
    tuning : float
        Battery energy drawn by a spring-tuning mechanism per cycle [J].
    gear_ratio : float
        Ratio used [-] or [rad/m].
    rms_torque, peak_torque : float
        Root mean square and peak motor torque [N m].
    peak_speed : float
        Peak motor speed [rad/s].
    energy_per_metre : float
        Battery energy per metre travelled [J/m] (nan when the forward speed is unknown).
    saved_fraction : float
        ``1 - energy / energy of the rigid drive`` [-] (nan until compared).
    """

    energy: float
    drawn: float
    recovered: float
    mechanical: float
    copper_loss: float
    friction_loss: float
    gear_loss: float
    braking_loss: float
    tuning: float
    gear_ratio: float
    rms_torque: float
    peak_torque: float
    peak_speed: float
    energy_per_metre: float = float("nan")
    saved_fraction: float = float("nan")

    @property
    def balance_residual(self) -> float:
        """``energy - (mechanical + losses + tuning)`` [J]; zero to round-off."""
        parts = (self.mechanical + self.copper_loss + self.friction_loss + self.gear_loss
                 + self.braking_loss + self.tuning)
        return self.energy - parts

    def to_dict(self) -> dict[str, float | None]:
        """JSON-able dict of every attribute (None for nan)."""
        out: dict[str, float | None] = {}
        for f in fields(self):
            value = float(getattr(self, f.name))
            out[f.name] = value if np.isfinite(value) else None
        return out


@dataclass(frozen=True, eq=False)
class JointMotion:
    """Actuator motion and load of one scheme at the periodic nodes of a cycle grid.

    Attributes
    ----------
    dt : float
        Node spacing [s].
    velocity, acceleration : ndarray, shape (n,)
        x_a' [m/s or rad/s] and x_a'' [m/s^2 or rad/s^2], spectral derivatives.
    load : ndarray, shape (n,)
        Actuator load G [N/m or N m/m].
    tuning_work : float
        Battery energy of the tuning mechanism per cycle per metre of span [J/m].
    """

    dt: float
    velocity: FloatArray
    acceleration: FloatArray
    load: FloatArray
    tuning_work: float = 0.0


def joint_motion(
    time: ArrayLike, position: ArrayLike, load: ArrayLike, tuning_work: float = 0.0
) -> JointMotion:
    """Velocity and acceleration of the actuator on a closed uniform cycle grid.

    Parameters
    ----------
    time : array_like, shape (n+1,)
        Uniform closed cycle nodes [s].
    position : array_like, shape (n+1,)
        Actuator position x_a [m or rad], last = first.
    load : array_like, shape (n+1,)
        Actuator load G [N/m or N m/m], last = first.
    tuning_work : float, optional
        Charged positive tuning work per cycle [J/m].

    Returns
    -------
    JointMotion
    """
    t, x, g = (np.asarray(v, float) for v in (time, position, load))
    period = float(t[-1] - t[0])
    dt = period / (t.size - 1)
    velocity = spectral_derivative(x[:-1], period)
    acceleration = spectral_derivative(velocity, period)
    return JointMotion(dt, velocity, acceleration, g[:-1].copy(), float(tuning_work))


def _torques(
    velocity: FloatArray, acceleration: FloatArray, load: FloatArray, motor: Motor,
    ratio: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """(motor speed, gear-side torque, total torque, output power), broadcast over rows."""
    out_force = motor.span * load
    out_power = out_force * velocity
    eta = motor.gear_efficiency
    tau_g = np.where(out_power >= 0.0, out_force / (ratio * eta), out_force * eta / ratio)
    omega = ratio * velocity
    friction = motor.friction_torque * np.sign(omega) + motor.viscous_friction * omega
    tau = tau_g + motor.rotor_inertia * ratio * acceleration + friction
    return omega, tau_g, tau, out_power


def battery_power(
    velocity: ArrayLike, acceleration: ArrayLike, load: ArrayLike, motor: Motor,
    ratio: ArrayLike
) -> FloatArray:
    """Battery power [W] at each node, broadcast over leading axes (for searches).

    Parameters
    ----------
    velocity, acceleration : array_like, shape (..., n)
        Actuator velocity and acceleration at the nodes.
    load : array_like, shape (..., n)
        Actuator load G [N/m or N m/m].
    motor : Motor
    ratio : array_like, shape (..., 1) or scalar
        Gear ratios [-] or [rad/m].

    Returns
    -------
    ndarray
        ``max(P_e, 0) + regeneration * min(P_e, 0)`` [W].
    """
    v, a, g, n = (np.asarray(q, float) for q in (velocity, acceleration, load, ratio))
    omega, _, tau, _ = _torques(v, a, g, motor, n)
    power = tau * omega + motor.resistance * (tau / motor.torque_constant) ** 2
    return np.maximum(power, 0.0) + motor.regeneration * np.minimum(power, 0.0)


def battery_energies(jm: JointMotion, motor: Motor, ratios: ArrayLike) -> FloatArray:
    """Battery energy per cycle [J] for each gear ratio (vectorised; for the ratio search)."""
    ratio = np.atleast_1d(np.asarray(ratios, float))[:, None]
    power = battery_power(jm.velocity, jm.acceleration, jm.load, motor, ratio)
    return np.asarray(power.sum(axis=1) * jm.dt + motor.span * jm.tuning_work, dtype=float)


def electrical_energy(
    jm: JointMotion, motor: Motor, gear_ratio: float, travel: float | None = None
) -> ElectricalEnergy:
    """Full accounting of one scheme at one gear ratio.

    Parameters
    ----------
    jm : JointMotion
        From :func:`joint_motion`.
    motor : Motor
    gear_ratio : float
        n [-] or [rad/m].
    travel : float, optional
        Distance travelled per cycle [m] (forward speed times period), for energy per metre.

    Returns
    -------
    ElectricalEnergy
    """
    ratio = float(gear_ratio)
    omega, tau_g, tau, out_power = _torques(jm.velocity, jm.acceleration, jm.load, motor,
                                            np.asarray(ratio))
    current = tau / motor.torque_constant
    voltage = motor.resistance * current + motor.torque_constant * omega
    power = voltage * current
    dt, r = jm.dt, motor.regeneration
    negative = float(np.sum(np.maximum(-power, 0.0))) * dt
    drawn = float(np.sum(np.maximum(power, 0.0))) * dt + motor.span * jm.tuning_work
    friction = motor.friction_torque * np.abs(omega) + motor.viscous_friction * omega**2
    energy = drawn - r * negative
    return ElectricalEnergy(
        energy=energy,
        drawn=drawn,
        recovered=r * negative,
        mechanical=float(np.sum(out_power)) * dt,
        copper_loss=float(np.sum(motor.resistance * current**2)) * dt,
        friction_loss=float(np.sum(friction)) * dt,
        gear_loss=float(np.sum(tau_g * omega - out_power)) * dt,
        braking_loss=(1.0 - r) * negative,
        tuning=motor.span * jm.tuning_work,
        gear_ratio=ratio,
        rms_torque=float(np.sqrt(np.mean(tau**2))),
        peak_torque=float(np.max(np.abs(tau))),
        peak_speed=float(np.max(np.abs(omega))),
        energy_per_metre=energy / travel if travel else float("nan"),
    )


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


def optimal_gear_ratio(
    jm: JointMotion, motor: Motor, *, decades: float = 3.0, points: int = 49
) -> tuple[float, bool]:
    """Gear ratio minimising the battery energy, and whether it lies on the search's edge.

    Parameters
    ----------
    jm : JointMotion
    motor : Motor
        Its ``gear_ratio`` is ignored.
    decades : float, optional
        The search spans ``ratio_scale * 10**[-decades, decades]``.
    points : int, optional
        Log-spaced grid points before the local (Brent) refinement.

    Returns
    -------
    ratio : float
        [-] or [rad/m].
    at_edge : bool
        True when the best grid point is the first or last (e.g. no rotor inertia and no
        friction: the copper loss falls for ever with n, and the ratio is then a bound).
    """
    centre = np.log(ratio_scale(jm, motor))
    logs = centre + np.linspace(-decades, decades, points) * np.log(10.0)
    energies = battery_energies(jm, motor, np.exp(logs))
    i = int(np.argmin(energies))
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
