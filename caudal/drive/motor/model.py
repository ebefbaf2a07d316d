"""The DC motor and gearbox of one joint, and what they draw at each instant.

:class:`Motor` (its datasheet, gearbox and the fin's span), the actuator's motion on the cycle
grid (:func:`joint_motion`), the motor's torques and the battery power at each node
(:func:`battery_power`, :func:`battery_energies`) and along a record (:func:`motor_signals`).
The model and its equations are written down in :mod:`caudal.drive.motor`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import ArrayLike, NDArray

from caudal.drive.compliance import spectral_derivative

__all__ = ["LIMITS", "Motor", "carrying", "JointMotion", "joint_motion", "battery_power",
           "battery_energies", "MotorSignals", "motor_signals"]

FloatArray = NDArray[np.float64]
LIMITS = ("nominal_torque", "max_speed", "supply_voltage", "max_current")
"""The datasheet limits a :class:`Motor` may carry, in the order they are reported."""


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
    min_saving : float
        Least saving [-] for which a more complex spring mechanism is recommended over a
        simpler one, in [0, 1) (:func:`caudal.drive.schemes.recommend`).
    nominal_torque, max_speed, supply_voltage, max_current : float or None
        Datasheet limits (None: not given): the continuous (thermal) torque [N m], compared
        with the RMS torque; the largest speed [rad/s], supply voltage [V] and current [A],
        compared with the peaks. An exceeded limit is flagged, it does not change the pricing.
    back_drive_efficiency : float or None
        Gearbox efficiency in (0, 1] when power flows from the load to the motor; None: the
        ``gear_efficiency``.

    Examples
    --------
    A datasheet motor with its limits, at the gear ratio caudal chooses::

        from caudal.drive import Motor

        motor = Motor(torque_constant=0.0234, resistance=2.18, span=0.6,  # N m/A, ohm, m
                      rotor_inertia=1.08e-6, friction_torque=1.6e-3,       # kg m^2, N m
                      gear_efficiency=0.7, nominal_torque=0.0286,          # -, N m
                      max_speed=1100.0, supply_voltage=24.0)              # rad/s, V
        assert motor.gear_ratio is None and motor.max_current is None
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
    min_saving: float = 0.01
    nominal_torque: float | None = None
    max_speed: float | None = None
    supply_voltage: float | None = None
    max_current: float | None = None
    back_drive_efficiency: float | None = None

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
            "min_saving": 0 <= self.min_saving < 1,
            **{name: getattr(self, name) is None or getattr(self, name) > 0 for name in LIMITS},
            "back_drive_efficiency": (self.back_drive_efficiency is None
                                      or 0 < self.back_drive_efficiency <= 1),
        }
        for name, ok in checks.items():
            if not ok:
                raise ValueError(f"{name} out of range (got {getattr(self, name)!r})")


def carrying(motor: Motor, whole_fin: bool) -> Motor:
    """The motor as it prices a load: ``motor`` itself for caudal's load per metre of span,
    which its span s multiplies; for a load that is already the whole fin's [N or N m] (a fin's
    run, ``whole_fin``), the same motor with s = 1 m, so that the load is carried as it is."""
    return dataclasses.replace(motor, span=1.0) if whole_fin else motor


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
    back = eta if motor.back_drive_efficiency is None else motor.back_drive_efficiency
    tau_g = np.where(out_power >= 0.0, out_force / (ratio * eta), out_force * back / ratio)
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
    return _battery_terms(velocity, acceleration, load, motor, ratio)[0]


def _battery_terms(velocity: ArrayLike, acceleration: ArrayLike, load: ArrayLike,
                   motor: Motor, ratio: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """:func:`battery_power` and the magnitudes ``|tau omega| + R i^2`` [W] it is summed from
    (the scale of its round-off, :func:`_resolved`), from one evaluation of the torques."""
    v, a, g, n = (np.asarray(q, float) for q in (velocity, acceleration, load, ratio))
    omega, _, tau, _ = _torques(v, a, g, motor, n)
    copper = motor.resistance * (tau / motor.torque_constant) ** 2
    power = tau * omega + copper
    battery = np.maximum(power, 0.0) + motor.regeneration * np.minimum(power, 0.0)
    return battery, np.abs(tau * omega) + copper


def battery_energies(jm: JointMotion, motor: Motor, ratios: ArrayLike) -> FloatArray:
    """Battery energy per cycle [J] for each gear ratio (vectorised; for the ratio search)."""
    ratio = np.atleast_1d(np.asarray(ratios, float))[:, None]
    return _cycle_energy(jm, motor, battery_power(jm.velocity, jm.acceleration, jm.load, motor,
                                                  ratio))


def _cycle_energy(jm: JointMotion, motor: Motor, power: FloatArray) -> FloatArray:
    """Battery energy per cycle [J] of battery powers [W] at the cycle's nodes, per row, the
    tuner's work included."""
    return np.asarray(power.sum(axis=1) * jm.dt + motor.span * jm.tuning_work, dtype=float)


@dataclass(frozen=True, eq=False)
class MotorSignals:
    """The motor's current [A], terminal voltage [V] and battery power [W] at each sample."""

    current: FloatArray
    voltage: FloatArray
    battery_power: FloatArray


def motor_signals(velocity: ArrayLike, acceleration: ArrayLike, load: ArrayLike, motor: Motor,
                  gear_ratio: float) -> MotorSignals:
    """Current, voltage and battery power of the motor along a record (for time series).

    Parameters
    ----------
    velocity, acceleration : array_like, shape (n,)
        Actuator velocity x_a' [m/s or rad/s] and acceleration [m/s^2 or rad/s^2].
    load : array_like, shape (n,)
        Actuator load G [N/m or N m/m].
    motor : Motor
    gear_ratio : float
        n [-] or [rad/m].

    Returns
    -------
    MotorSignals
        ``battery_power = max(V i, 0) + regeneration * min(V i, 0)``.
    """
    v, a, g = (np.asarray(q, float) for q in (velocity, acceleration, load))
    omega, _, tau, _ = _torques(v, a, g, motor, np.asarray(float(gear_ratio)))
    current = tau / motor.torque_constant
    voltage = motor.resistance * current + motor.torque_constant * omega
    power = voltage * current
    battery = np.maximum(power, 0.0) + motor.regeneration * np.minimum(power, 0.0)
    return MotorSignals(current, voltage, battery)
