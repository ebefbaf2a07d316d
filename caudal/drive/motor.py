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
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize_scalar

from caudal.drive.compliance import spectral_derivative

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
    rms_current, peak_current : float
        Root mean square and peak winding current [A].
    peak_voltage : float
        Peak terminal voltage [V].
    energy_per_metre : float
        Battery energy per metre travelled [J/m] (nan when the forward speed is unknown).
    saved_fraction : float
        ``1 - energy / energy of the rigid drive`` [-] (nan until compared).
    limits : tuple of (str, bool)
        For each limit the motor gives (:data:`LIMITS`), whether this scheme exceeds it.

    Examples
    --------
    ``str()`` gives the accounting with units; each part is an attribute::

        import numpy as np
        from caudal.config.motors import example_motor
        from caudal.drive import design_joint

        t = np.linspace(0.0, 1.0, 257)
        x = 0.075 * np.cos(2 * np.pi * t)                        # sway [m]
        design = design_joint(t, x, 60.0 * x + 8.0 * np.sin(2 * np.pi * t),
                              motor=example_motor("sway"), speed=0.4)
        rigid = design.electrical["rigid"].energy
        print(rigid)                       # battery J per cycle = mechanical + losses, ...
        print(rigid.energy / design.period, "W;", rigid.energy_per_metre, "J per metre")
        assert abs(rigid.balance_residual) < 1e-9 * rigid.drawn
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
    rms_current: float
    peak_current: float
    peak_voltage: float
    energy_per_metre: float = float("nan")
    saved_fraction: float = float("nan")
    limits: tuple[tuple[str, bool], ...] = ()

    @property
    def exceeded(self) -> tuple[str, ...]:
        """Names of the motor's limits this scheme exceeds."""
        return tuple(name for name, over in self.limits if over)

    @property
    def balance_residual(self) -> float:
        """``energy - (mechanical + losses + tuning)`` [J]; zero to round-off."""
        parts = (self.mechanical + self.copper_loss + self.friction_loss + self.gear_loss
                 + self.braking_loss + self.tuning)
        return self.energy - parts

    def to_dict(self) -> dict[str, float | bool | None]:
        """JSON-able dict of every number (None for nan), and ``over_<limit>`` for each limit
        the motor gives."""
        out: dict[str, float | bool | None] = {}
        for f in fields(self):
            if f.name == "limits":
                continue
            value = float(getattr(self, f.name))
            out[f.name] = value if np.isfinite(value) else None
        out.update({f"over_{name}": over for name, over in self.limits})
        return out

    def __str__(self) -> str:
        """The accounting in words, with units."""
        text = (f"battery {self.energy:.4g} J per cycle (drawn {self.drawn:.4g} J, recovered "
                f"{self.recovered:.4g} J) = mechanical {self.mechanical:.4g} J + copper "
                f"{self.copper_loss:.4g} J + friction {self.friction_loss:.4g} J + gear "
                f"{self.gear_loss:.4g} J + braking {self.braking_loss:.4g} J + tuning "
                f"{self.tuning:.4g} J; gear ratio {self.gear_ratio:.4g}; torque RMS "
                f"{self.rms_torque:.4g} N m, peak {self.peak_torque:.4g} N m; peak speed "
                f"{self.peak_speed:.4g} rad/s; current RMS {self.rms_current:.4g} A, peak "
                f"{self.peak_current:.4g} A; peak voltage {self.peak_voltage:.4g} V")
        if np.isfinite(self.energy_per_metre):
            text += f"; {self.energy_per_metre:.4g} J per metre travelled"
        if self.exceeded:
            text += f"; exceeds {', '.join(self.exceeded)}"
        return text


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
    sizing = {"rms_torque": float(np.sqrt(np.mean(tau**2))),
              "peak_torque": float(np.max(np.abs(tau))),
              "peak_speed": float(np.max(np.abs(omega))),
              "rms_current": float(np.sqrt(np.mean(current**2))),
              "peak_current": float(np.max(np.abs(current))),
              "peak_voltage": float(np.max(np.abs(voltage)))}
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
        energy_per_metre=energy / travel if travel else float("nan"),
        limits=limit_flags(motor, sizing),
        **sizing,
    )


LIMIT_MEASURES = {"nominal_torque": "rms_torque", "max_speed": "peak_speed",
                  "supply_voltage": "peak_voltage", "max_current": "peak_current"}
"""Motor limit -> the measure of a scheme compared with it: the continuous (thermal) torque
with the RMS torque, the others with peaks."""


def limit_flags(motor: Motor, sizing: dict[str, float]) -> tuple[tuple[str, bool], ...]:
    """``(limit, exceeded)`` for each limit the motor gives (:data:`LIMIT_MEASURES`)."""
    out = []
    for name, measure in LIMIT_MEASURES.items():
        limit = getattr(motor, name)
        if limit is not None:
            out.append((name, bool(sizing[measure] > limit)))
    return tuple(out)


_MEASURE_TEXT = {"rms_torque": ("RMS torque", "N m"), "peak_speed": ("peak speed", "rad/s"),
                 "peak_voltage": ("peak voltage", "V"), "peak_current": ("peak current", "A")}


def exceeded_text(energy: ElectricalEnergy, motor: Motor) -> str:
    """'RMS torque 0.02 N m exceeds nominal_torque 0.01 N m; ...' ('' when none is exceeded)."""
    parts = []
    for name in energy.exceeded:
        measure = LIMIT_MEASURES[name]
        words, unit = _MEASURE_TEXT[measure]
        parts.append(f"{words} {getattr(energy, measure):.4g} {unit} exceeds {name} "
                     f"{getattr(motor, name):.4g} {unit}")
    return "; ".join(parts)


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
